rfulab_test(csv_test csv_test.cc dataset)
rfulab_test(imu_csv_test imu_csv_test.cc dataset)
rfulab_test(dataset_test dataset_test.cc dataset)
rfulab_test(interrupt_cleanup_test interrupt_test.cc dataset)
