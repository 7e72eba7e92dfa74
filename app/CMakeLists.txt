# The `paprsek` executable: command line tools and (optionally) the interactive viewer.
add_library(paprsek_cli STATIC
  cli/args.cpp
  cli/compare_command.cpp
  cli/converge_command.cpp
  cli/merge_command.cpp
  cli/output.cpp
  cli/reference_command.cpp
  cli/render_command.cpp
)
target_include_directories(paprsek_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(paprsek_cli PRIVATE ${PAPRSEK_WARNINGS})
target_link_libraries(paprsek_cli PUBLIC paprsek_renderer)

add_executable(paprsek main.cpp)
target_compile_options(paprsek PRIVATE ${PAPRSEK_WARNINGS})
target_link_libraries(paprsek PRIVATE paprsek_cli)

if(PAPRSEK_BUILD_VIEWER)
  add_subdirectory(viewer)
  target_link_libraries(paprsek PRIVATE paprsek_viewer)
  target_compile_definitions(paprsek PRIVATE PAPRSEK_HAVE_VIEWER)
endif()
