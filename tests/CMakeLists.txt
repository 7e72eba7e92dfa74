# GoogleTest suites, one binary per area, registered with CTest. Statistical tests use fixed
# seeds and bounds from the estimator's own variance (see tests/stats.h).
find_package(GTest REQUIRED)
include(GoogleTest)

# Sanitizer builds: default options and suppressions compiled into every test binary, so a
# test behaves the same under ctest, scripts/test.sh or run by hand.
if(PAPRSEK_SANITIZE)
  set(PAPRSEK_TEST_SANITIZER_DEFAULTS ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer_defaults.cpp)
endif()

# paprsek_add_test(NAME source... [LABELS label...] [ENVIRONMENT VAR=value...]): a gtest
# binary linked against the renderer. Label `concurrency` marks the suites that
# scripts/test.sh also runs under ThreadSanitizer; target `concurrency_tests` builds them.
function(paprsek_add_test name)
  cmake_parse_arguments(ARG "" "" "LABELS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS} ${PAPRSEK_TEST_SANITIZER_DEFAULTS})
  target_compile_options(${name} PRIVATE ${PAPRSEK_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE paprsek_renderer GTest::gtest GTest::gtest_main PkgConfig::STB)
  target_compile_definitions(${name} PRIVATE
    PAPRSEK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PAPRSEK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  set(props TIMEOUT 900)
  if(ARG_LABELS)
    list(APPEND props LABELS ${ARG_LABELS})
  endif()
  if(ARG_ENVIRONMENT)
    list(APPEND props ENVIRONMENT ${ARG_ENVIRONMENT})
  endif()
  if("concurrency" IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY PAPRSEK_CONCURRENCY_TESTS ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

# Suites (one line each; keep sorted).
paprsek_add_test(accumulation_test accumulation_test.cpp)
paprsek_add_test(bsdf_test bsdf_test.cpp)
paprsek_add_test(cli_test cli_test.cpp)
paprsek_add_test(compare_test compare_test.cpp)
paprsek_add_test(convergence_test convergence_test.cpp convergence_part_test.cpp LABELS concurrency)
paprsek_add_test(env_test env_test.cpp)
paprsek_add_test(film_test film/film_generation_test.cpp film/film_layers_test.cpp)
paprsek_add_test(gltf_test gltf_test.cpp gltf_bad_test.cpp)
paprsek_add_test(io_test io_test.cpp)
paprsek_add_test(light_test light_test.cpp)
paprsek_add_test(light_tree_test light_tree_test.cpp)
paprsek_add_test(merge_test merge_test.cpp)
paprsek_add_test(packet_test packet_test.cpp)
paprsek_add_test(pbr_bsdf_test pbr_bsdf_test.cpp)
paprsek_add_test(ray_offset_test ray_offset_test.cpp)
paprsek_add_test(regions_test regions_test.cpp)
paprsek_add_test(render_test render_test.cpp)
paprsek_add_test(gltf_render_test gltf_render_test.cpp)
paprsek_add_test(sampler_test sampler_test.cpp LABELS concurrency)
paprsek_add_test(sampling_test sampling_test.cpp)
paprsek_add_test(scene_hit_test scene_hit_test.cpp)
paprsek_add_test(scene_test scene_test.cpp)
paprsek_add_test(session_test session_test.cpp LABELS concurrency)
paprsek_add_test(session_restart_test session/session_preview_test.cpp session/session_restart_test.cpp
  session/session_cpu_time_test.cpp LABELS concurrency)
paprsek_add_test(spherical_triangle_test spherical_triangle_test.cpp)
paprsek_add_test(stats_test stats_test.cpp)
paprsek_add_test(technique_test technique_test.cpp)
paprsek_add_test(dtree_test dtree_test.cpp)
paprsek_add_test(guiding_test guiding_test.cpp)
paprsek_add_test(learned_survival_test learned_survival_test.cpp)
paprsek_add_test(learned_session_test learned_session_test.cpp LABELS concurrency)

# cli_test runs the paprsek binary.
target_compile_definitions(cli_test PRIVATE PAPRSEK_BINARY="$<TARGET_FILE:paprsek>")
add_dependencies(cli_test paprsek)
# Test-only dependency: nlohmann builds bad scenes.
target_link_libraries(scene_test PRIVATE nlohmann_json::nlohmann_json)
# gltf_test builds its files with nlohmann and its images with libpng and libjpeg.
target_link_libraries(gltf_test PRIVATE nlohmann_json::nlohmann_json PNG::PNG JPEG::JPEG)
add_subdirectory(fuzz)

if(PAPRSEK_BUILD_VIEWER)
  # The viewer's logic without a window (no display needed).
  paprsek_add_test(viewer_logic_test
    viewer/ab_split_test.cpp
    viewer/keymap_test.cpp
    viewer/orbit_camera_test.cpp
    viewer/presets_test.cpp
    viewer/reference_cache_test.cpp
    viewer/reference_test.cpp
    viewer/restart_logic_test.cpp
    viewer/script_test.cpp
    viewer/setting_choices_test.cpp
    viewer/snapshot_writer_test.cpp
    viewer/views_test.cpp
    LABELS concurrency)
  target_link_libraries(viewer_logic_test PRIVATE paprsek_viewer_core)
  target_compile_definitions(viewer_logic_test PRIVATE
    PAPRSEK_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/viewer-out")
endif()

if(PAPRSEK_BUILD_VIEWER)
  # The viewer under Xvfb + Mesa (skipped only when Xvfb is not installed).
  # Under AddressSanitizer, Mesa's software driver leaks a few hundred strdup'd strings and is
  # unloaded before LeakSanitizer runs, so its frames show as <unknown module> and cannot be
  # suppressed by name: leak checking is off for this test and the viewer it starts (the
  # memory-error checks stay on; the viewer's logic is leak-checked in viewer_logic_test).
  set(smoke_env)
  if(PAPRSEK_SANITIZE MATCHES "address")
    set(smoke_env ENVIRONMENT ASAN_OPTIONS=detect_leaks=0)
  endif()
  paprsek_add_test(viewer_smoke_test viewer/viewer_smoke_test.cpp ${smoke_env} LABELS viewer)
  add_dependencies(viewer_smoke_test paprsek)
  target_compile_definitions(viewer_smoke_test PRIVATE PAPRSEK_EXE="$<TARGET_FILE:paprsek>"
    PAPRSEK_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/viewer-out")
  # The A/B split at equal time, under Xvfb as the smoke test.
  paprsek_add_test(viewer_ab_test viewer/viewer_ab_test.cpp ${smoke_env} LABELS viewer)
  add_dependencies(viewer_ab_test paprsek)
  target_link_libraries(viewer_ab_test PRIVATE paprsek_viewer_core)  # the colour map
  target_compile_definitions(viewer_ab_test PRIVATE PAPRSEK_EXE="$<TARGET_FILE:paprsek>"
    PAPRSEK_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/viewer-out")
  # The lecture presets (app/viewer/presets/presets.h), each opened and rendered, under Xvfb.
  paprsek_add_test(viewer_presets_test viewer/viewer_presets_test.cpp ${smoke_env} LABELS viewer)
  add_dependencies(viewer_presets_test paprsek)
  target_link_libraries(viewer_presets_test PRIVATE paprsek_viewer_core)
  target_compile_definitions(viewer_presets_test PRIVATE PAPRSEK_EXE="$<TARGET_FILE:paprsek>"
    PAPRSEK_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/viewer-out")
endif()

get_property(concurrency_tests GLOBAL PROPERTY PAPRSEK_CONCURRENCY_TESTS)
add_custom_target(concurrency_tests DEPENDS ${concurrency_tests})

# The folders of renderer/ as layers: each includes only the folders below it, in the order
# scripts/check_layers.py states at its top.
add_test(NAME Layering.FoldersIncludeOnlyFoldersBelow
  COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR}/renderer)
# Every relative link of the Markdown files (README.md, docs/) names a file and a heading that
# exist.
add_test(NAME Docs.RelativeLinksResolve
  COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The command-line tools end to end (reference, merge, compare, converge).
add_test(NAME cli_tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tools_test.sh $<TARGET_FILE:paprsek>)

# cmake --install into a temporary prefix, moved elsewhere; the installed binary renders the
# installed scenes (with their environment maps) and compares with the installed regions.
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install PROPERTIES TIMEOUT 300)
# The Debian package CPack makes of the same tree: contents, dependencies, and a render from it.
add_test(NAME deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(deb PROPERTIES TIMEOUT 300)
if(PAPRSEK_SANITIZE MATCHES "address")
  # It opens the installed viewer under Xvfb: Mesa's leaks, as for viewer_smoke_test below.
  set_tests_properties(install PROPERTIES ENVIRONMENT ASAN_OPTIONS=detect_leaks=0)
endif()

# scripts/slurm/ on a private single-node Slurm cluster (root; munge + slurm-wlm). Label
# `slurm`: the release stage of scripts/test.sh runs it, the sanitizer stages do not (it tests
# the scripts and the scheduler; the binary's code is covered by cli_tools there).
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh
  $<TARGET_FILE:paprsek> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300)
