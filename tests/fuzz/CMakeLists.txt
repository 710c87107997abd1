# libFuzzer targets for every reader of user files (docs/RELIABILITY.md):
# configs, samples CSVs, joint logs and frame timestamps, results, URDFs,
# plans' configurations CSVs and ROS 2 bags. Built with
# clang when AUTOCAL_FUZZ is on (the sanitizer build of dev.sh); each has a
# 15-second smoke run in CTest (label fuzz). Longer runs: bench/fuzz.sh.
set(AUTOCAL_FUZZ_SECONDS 15 CACHE STRING "seconds of each CTest fuzz smoke run")

function(autocal_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  # The corpus the smoke run grows, seeded from tests/fuzz/seeds/<name> (and,
  # for configs, samples/).
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
  if(name STREQUAL "config")
    list(APPEND seeds ${PROJECT_SOURCE_DIR}/samples)
  endif()
  string(REPLACE ";" " " seed_dirs "${seeds}")
  add_test(NAME fuzz/${name}
           COMMAND sh -c "mkdir -p '${corpus}' && exec '$<TARGET_FILE:fuzz_${name}>' -max_total_time=${AUTOCAL_FUZZ_SECONDS} -timeout=25 -rss_limit_mb=4096 -print_final_stats=1 '${corpus}' ${seed_dirs}")
  set_tests_properties(fuzz/${name} PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT
                       "ASAN_OPTIONS=detect_leaks=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endfunction()

autocal_fuzz_target(config autocal::config)
autocal_fuzz_target(samples_csv autocal::config)
autocal_fuzz_target(joint_log autocal::tracker)
autocal_fuzz_target(result autocal::config)
autocal_fuzz_target(urdf autocal::robot)
autocal_fuzz_target(configurations autocal::config)
autocal_fuzz_target(bag autocal::bag autocal::tracker)
