# End-to-end robustness of the rfulab binary: the bad-input catalogue, interrupted runs and two writers
# (docs/robustness.md).
rfulab_test(bad_input_test bad_input_test.cc dataset)
add_dependencies(bad_input_test rfulab)
rfulab_test(interrupt_test interrupt_test.cc dataset)
add_dependencies(interrupt_test rfulab)
rfulab_test(two_writers_test two_writers_test.cc dataset)
add_dependencies(two_writers_test rfulab)

# Each libFuzzer target (fuzz/) built with an ordinary main (fuzz/replay_main.cc) and run once over its seed
# corpus: the targets' invariants on every build, under the sanitizers too (scripts/test-sanitizers).
foreach(target_and_lib csv:dataset imu_csv:dataset manifest:dataset phases:dataset scenario:simgen hdf5:dataset)
  string(REPLACE ":" ";" parts ${target_and_lib})
  list(GET parts 0 t)
  list(GET parts 1 lib)
  add_executable(fuzz_replay_${t} ${PROJECT_SOURCE_DIR}/fuzz/fuzz_${t}.cc ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cc)
  target_link_libraries(fuzz_replay_${t} PRIVATE ${lib} rfulab_warnings)
  add_test(NAME fuzz_replay.${t} COMMAND fuzz_replay_${t} ${PROJECT_SOURCE_DIR}/fuzz/corpus/fuzz_${t})
  set_tests_properties(fuzz_replay.${t} PROPERTIES TIMEOUT 300)
endforeach()
