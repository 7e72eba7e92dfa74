# Google Benchmark programs for "Speed against error" (README): they print figures and never
# assert on time. With the tests on, each gets a CTest smoke run (`--smoke`: tiny inputs, one
# iteration) so the benchmarks keep building and running.
find_package(benchmark REQUIRED)

add_library(paprsek_bench_common STATIC bench_main.cpp bench_scenes.cpp ray_replay.cpp)
target_compile_options(paprsek_bench_common PRIVATE ${PAPRSEK_WARNINGS})
target_link_libraries(paprsek_bench_common PUBLIC paprsek_renderer benchmark::benchmark)
target_compile_definitions(paprsek_bench_common PRIVATE PAPRSEK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

function(paprsek_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${PAPRSEK_WARNINGS})
  target_link_libraries(${name} PRIVATE paprsek_bench_common)
  if(PAPRSEK_BUILD_TESTS)
    add_test(NAME ${name}_smoke COMMAND ${name} --smoke)
  endif()
endfunction()

paprsek_add_benchmark(bench_tracer_vs_embree tracer_vs_embree.cpp)
paprsek_add_benchmark(bench_stage_costs stage_costs.cpp)
paprsek_add_benchmark(bench_light_tree light_tree_build.cpp)
if(PAPRSEK_BUILD_VIEWER)
  # The viewer's A/B split (its GL-free time slicer) against a single render.
  paprsek_add_benchmark(bench_ab_split ab_split_throughput.cpp)
  target_link_libraries(bench_ab_split PRIVATE paprsek_viewer_core)
endif()

# scripts/bench-ab.sh alternates two builds' bench_tracer_vs_embree and tabulates medians: a smoke
# run against this build twice, checking that it parses the benchmark's table.
if(PAPRSEK_BUILD_TESTS)
  add_test(NAME bench_ab_smoke
           COMMAND ${CMAKE_COMMAND} -E env BENCH_ARGS=--smoke
                   ${PROJECT_SOURCE_DIR}/scripts/bench-ab.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR} 1)
  set_tests_properties(bench_ab_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "heavy +2 +[0-9.]+ +[0-9.]+ +[0-9.]+.*B's 2-thread scaling")
endif()
