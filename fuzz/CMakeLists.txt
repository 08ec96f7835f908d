# libFuzzer targets, one per parser (docs/robustness.md). Configured by the "fuzz" preset (clang++, the
# libraries instrumented with -fsanitize=fuzzer-no-link,address,undefined); built by `scripts/fuzz`.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RFULAB_FUZZ needs clang's libFuzzer: configure with `cmake --preset fuzz`")
endif()

# rfulab_fuzzer(<name> <source> <libraries...>): an executable with libFuzzer's main.
set(RFULAB_FUZZERS "")
function(rfulab_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} rfulab_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(RFULAB_FUZZERS ${RFULAB_FUZZERS} ${name} PARENT_SCOPE)
endfunction()

rfulab_fuzzer(fuzz_csv fuzz_csv.cc dataset)
rfulab_fuzzer(fuzz_imu_csv fuzz_imu_csv.cc dataset)
rfulab_fuzzer(fuzz_manifest fuzz_manifest.cc dataset)
rfulab_fuzzer(fuzz_phases fuzz_phases.cc dataset)
rfulab_fuzzer(fuzz_scenario fuzz_scenario.cc simgen)
rfulab_fuzzer(fuzz_hdf5 fuzz_hdf5.cc dataset)

# `cmake --build --preset fuzz` builds these only (not the CLI, eval or the tests).
add_custom_target(fuzzers DEPENDS ${RFULAB_FUZZERS})
