# End-to-end robustness of the rfulab binary: the bad-input catalogue and interrupted runs
# (docs/robustness.md).
rfulab_test(bad_input_test bad_input_test.cc dataset)
add_dependencies(bad_input_test rfulab)
rfulab_test(interrupt_test interrupt_test.cc dataset)
add_dependencies(interrupt_test rfulab)
