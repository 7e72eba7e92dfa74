# The interactive viewer, in two libraries:
#  paprsek_viewer_core  the viewer's logic without a window (orbit camera, restart and display
#                       policy, keys, views, colour maps, reference metrics, snapshots, scripts):
#                       unit-tested in tests/viewer without a display;
#  paprsek_viewer       GLFW window, OpenGL 3.3 display, ImGui panels and the `view` command.
add_library(paprsek_viewer_core STATIC
  colormap.cpp
  display_policy.cpp
  keymap.cpp
  orbit_camera.cpp
  pixel_inspector.cpp
  reference.cpp
  restart_logic.cpp
  script.cpp
  snapshot_writer.cpp
  views.cpp
)
target_include_directories(paprsek_viewer_core PUBLIC ${PROJECT_SOURCE_DIR}/app)
target_compile_options(paprsek_viewer_core PRIVATE ${PAPRSEK_WARNINGS})
target_link_libraries(paprsek_viewer_core PUBLIC paprsek_renderer)
