rfulab_test(csv_test csv_test.cc dataset)
rfulab_test(imu_csv_test imu_csv_test.cc dataset)
rfulab_test(dataset_test dataset_test.cc dataset)
rfulab_test(interrupt_cleanup_test interrupt_test.cc dataset)
rfulab_test(hdf5_test hdf5_test.cc dataset)
target_link_libraries(hdf5_test PRIVATE PkgConfig::RFULAB_HDF5)  # malformed files by the C API
