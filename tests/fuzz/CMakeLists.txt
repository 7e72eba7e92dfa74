# Fuzzing: the entry points (fuzz_targets.cpp) are replayed over the seeds and the saved crash
# inputs by fuzz_regression_test in every build; with PAPRSEK_FUZZ (clang) they also become
# libFuzzer programs, registered as CTest tests labelled `fuzz` that run a bounded number of
# executions each (PAPRSEK_FUZZ_RUNS) from the seeds in assets/, tests/data/ and seeds/.
paprsek_add_test(fuzz_regression_test fuzz_regression_test.cpp fuzz_targets.cpp)

if(NOT PAPRSEK_FUZZ)
  return()
endif()

# Executions per target (together well over 100000, sized for CI's time on two cores; the EXR
# target is the slowest per input). PAPRSEK_FUZZ_RUNS, when set, overrides them all.
set(PAPRSEK_FUZZ_RUNS "" CACHE STRING "Executions per fuzz target (empty: the defaults below)")
set(runs_scene 40000)
set(runs_obj 20000)
set(runs_exr 25000)
set(runs_hdr 25000)
set(runs_gltf 25000)
set(PAPRSEK_FUZZ_SECONDS 300 CACHE STRING "Time limit per fuzz target (seconds)")

set(seeds_scene ${PROJECT_SOURCE_DIR}/assets/scenes ${PROJECT_SOURCE_DIR}/tests/data/scenes
                ${CMAKE_CURRENT_SOURCE_DIR}/seeds/scene ${CMAKE_CURRENT_SOURCE_DIR}/regressions/scene)
set(seeds_obj ${PROJECT_SOURCE_DIR}/tests/data/meshes ${CMAKE_CURRENT_SOURCE_DIR}/seeds/obj
              ${CMAKE_CURRENT_SOURCE_DIR}/regressions/obj)
set(seeds_exr ${CMAKE_CURRENT_SOURCE_DIR}/seeds/exr ${CMAKE_CURRENT_SOURCE_DIR}/regressions/exr
              ${PROJECT_SOURCE_DIR}/assets/envmaps)
set(seeds_hdr ${CMAKE_CURRENT_SOURCE_DIR}/seeds/hdr ${CMAKE_CURRENT_SOURCE_DIR}/regressions/hdr)
# Our own small files, and where installed (scripts/install-deps.sh: assimp-testmodels) the
# Khronos sample models Debian ships, read from their folder (libFuzzer descends into it).
set(seeds_gltf ${CMAKE_CURRENT_SOURCE_DIR}/seeds/gltf ${CMAKE_CURRENT_SOURCE_DIR}/regressions/gltf
               /usr/share/assimp/models/glTF2)

foreach(target scene obj exr hdr gltf)
  add_executable(${target}_fuzz ${target}_fuzz.cpp fuzz_targets.cpp ${PAPRSEK_TEST_SANITIZER_DEFAULTS})
  target_compile_options(${target}_fuzz PRIVATE ${PAPRSEK_WARNINGS})
  target_link_libraries(${target}_fuzz PRIVATE paprsek_renderer PkgConfig::STB)
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)

  # New inputs go to a scratch corpus in the build tree, never into the sources.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/${target})
  file(MAKE_DIRECTORY ${work}/corpus)
  set(dict)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${target}.dict)
    set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/${target}.dict)
  endif()
  set(existing)
  foreach(dir ${seeds_${target}})
    if(EXISTS ${dir})
      list(APPEND existing ${dir})
    endif()
  endforeach()
  set(runs ${runs_${target}})
  if(PAPRSEK_FUZZ_RUNS)
    set(runs ${PAPRSEK_FUZZ_RUNS})
  endif()
  add_test(NAME fuzz.${target}
           COMMAND ${target}_fuzz -runs=${runs} -max_total_time=${PAPRSEK_FUZZ_SECONDS}
                   -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=32768 -print_final_stats=1
                   ${dict} -artifact_prefix=${work}/ ${work}/corpus ${existing})
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 900)
endforeach()
