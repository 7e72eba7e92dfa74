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
paprsek_add_test(sampling_test sampling_test.cpp)
paprsek_add_test(bsdf_test bsdf_test.cpp)
paprsek_add_test(light_test light_test.cpp)
paprsek_add_test(render_test render_test.cpp)
paprsek_add_test(io_test io_test.cpp)
paprsek_add_test(scene_test scene_test.cpp)

# Test-only dependencies: nlohmann builds bad scenes, stb_image decodes written PNGs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(io_test PRIVATE PkgConfig::TEST_STB)
target_link_libraries(scene_test PRIVATE nlohmann_json::nlohmann_json)
