# libFuzzer targets (ARCHDEM_FUZZ=ON, clang). The ctests fuzz.* run each target for a short, fixed
# number of seconds from the corpora in fuzz/corpus (label fuzz); longer runs: docs/robustness.md.
set(ARCHDEM_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz ctest runs its target")
foreach(target fuzz_case_file fuzz_description)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE archdem)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PRIVATE archdem_hdf5)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# libFuzzer writes new inputs into the first corpus directory: give it a copy in the build tree so
# the source corpus stays as committed. Crashes go to fuzz/artifacts/ in the build tree.
# Structured case-file inputs are lists of 12-byte edits (at most 8 are used): full length at once.
foreach(name case_file description)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  set(seed ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(len -max_len=65536)
  if(name STREQUAL "case_file")
    set(seed ${CMAKE_CURRENT_SOURCE_DIR}/corpus/case)
    set(len -max_len=96 -len_control=0)
  endif()
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
                   $<TARGET_FILE:fuzz_${name}> -max_total_time=${ARCHDEM_FUZZ_SECONDS} -rss_limit_mb=2048
                   ${len} -timeout=20 -print_final_stats=1
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/ ${work} ${seed})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600 FIXTURES_REQUIRED fuzz_dirs)
endforeach()
add_test(NAME fuzz.setup COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/artifacts
         ${CMAKE_CURRENT_BINARY_DIR}/corpus_case_file ${CMAKE_CURRENT_BINARY_DIR}/corpus_description)
set_tests_properties(fuzz.setup PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_dirs)
