# GoogleTest suites, one binary per area, registered with CTest. Statistical tests use fixed
# seeds and bounds from the estimator's own variance (see tests/stats.h).
find_package(GTest REQUIRED)
include(GoogleTest)

# paprsek_add_test(NAME source...): a gtest binary linked against the renderer.
function(paprsek_add_test name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${PAPRSEK_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE paprsek_renderer GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PAPRSEK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PAPRSEK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

# Suites (one line each; keep sorted).
paprsek_add_test(film_test film/film_generation_test.cpp)
paprsek_add_test(session_test session/session_preview_test.cpp session/session_restart_test.cpp)

if(PAPRSEK_BUILD_VIEWER)
  # The viewer's logic without a window (no display needed).
  paprsek_add_test(viewer_logic_test
    viewer/keymap_test.cpp
    viewer/orbit_camera_test.cpp
    viewer/reference_test.cpp
    viewer/restart_logic_test.cpp
    viewer/script_test.cpp
    viewer/setting_choices_test.cpp
    viewer/snapshot_writer_test.cpp
    viewer/views_test.cpp)
  target_link_libraries(viewer_logic_test PRIVATE paprsek_viewer_core)
  target_compile_definitions(viewer_logic_test PRIVATE
    PAPRSEK_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/viewer-out")
endif()

if(PAPRSEK_BUILD_VIEWER)
  # The viewer under Xvfb + Mesa (skipped only when Xvfb is not installed).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TEST_STB REQUIRED IMPORTED_TARGET stb)
  paprsek_add_test(viewer_smoke_test viewer/viewer_smoke_test.cpp)
  target_link_libraries(viewer_smoke_test PRIVATE PkgConfig::TEST_STB)
  add_dependencies(viewer_smoke_test paprsek)
  target_compile_definitions(viewer_smoke_test PRIVATE PAPRSEK_EXE="$<TARGET_FILE:paprsek>"
    PAPRSEK_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/viewer-out")
endif()
