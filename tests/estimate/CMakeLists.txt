rfulab_test(estimate_test estimate_test.cc estimate eval simgen)
rfulab_test(rig_estimate_test rig_estimate_test.cc estimate eval simgen)
rfulab_test(estimates_files_test estimates_files_test.cc estimate eval simgen)
