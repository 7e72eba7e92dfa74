# The interactive viewer (a folder per concern: docs/viewer.md, "Code map"), in two libraries:
#  paprsek_viewer_core  the viewer's logic without a window (orbit camera, restart and display
#                       policy, keys, views, colour maps, reference metrics, snapshots, scripts):
#                       unit-tested in tests/viewer without a display;
#  paprsek_viewer       GLFW window, OpenGL 3.3 display, ImGui panels, the parts ViewerApp
#                       composes and the `view` command.
add_library(paprsek_viewer_core STATIC
  ab/ab_split.cpp
  display/display_policy.cpp
  display/shown_image.cpp
  input/keymap.cpp
  input/orbit_camera.cpp
  presets/presets.cpp
  presets/reference.cpp
  presets/reference_cache.cpp
  restart_logic.cpp
  script.cpp
  snapshot_writer.cpp
  ui/colormap.cpp
  ui/pixel_inspector.cpp
  ui/setting_choices.cpp
  ui/views.cpp
)
target_include_directories(paprsek_viewer_core PUBLIC ${PROJECT_SOURCE_DIR}/app)
target_compile_options(paprsek_viewer_core PRIVATE ${PAPRSEK_WARNINGS})
target_link_libraries(paprsek_viewer_core PUBLIC paprsek_renderer)

# --- The windowed part -------------------------------------------------------------------------
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_program(GLAD_EXECUTABLE glad REQUIRED)

# An OpenGL 3.3 core loader, generated from the Khronos registry bundled with glad (offline).
set(GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
  COMMAND ${GLAD_EXECUTABLE} --api gl:core=3.3 --reproducible --quiet --out-path ${GLAD_DIR} c
  COMMENT "Generating the OpenGL 3.3 core loader (glad)")
add_library(paprsek_glad STATIC ${GLAD_DIR}/src/gl.c)
target_include_directories(paprsek_glad SYSTEM PUBLIC ${GLAD_DIR}/include)
target_link_libraries(paprsek_glad PUBLIC ${CMAKE_DL_LIBS})

# The display shaders, compiled into the binary.
set(SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
set(SHADERS_CPP ${CMAKE_CURRENT_BINARY_DIR}/display_shaders.cpp)
add_custom_command(
  OUTPUT ${SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} -DVERTEX=${SHADER_DIR}/display.vert
          -DFRAGMENT=${SHADER_DIR}/display.frag -DOUTPUT=${SHADERS_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${SHADER_DIR}/display.vert ${SHADER_DIR}/display.frag
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding the display shaders")

add_library(paprsek_viewer STATIC
  ab/ab_compare.cpp
  ab/ab_panel.cpp
  display/display.cpp
  display/screen.cpp
  display/window.cpp
  input/input.cpp
  presets/preset_state.cpp
  presets/reference_state.cpp
  ui/convergence_plot.cpp
  ui/overlays.cpp
  ui/panels.cpp
  ui/settings_panel.cpp
  feedback.cpp
  snapshots.cpp
  target.cpp
  view_command.cpp
  viewer_app.cpp
  viewer_commands.cpp
  ${SHADERS_CPP}
)
target_compile_options(paprsek_viewer PRIVATE ${PAPRSEK_WARNINGS})
target_link_libraries(paprsek_viewer
  PUBLIC paprsek_viewer_core paprsek_cli
  PRIVATE paprsek_glad glfw PkgConfig::IMGUI)
