rfulab_test(csv_test csv_test.cc dataset)
rfulab_test(imu_csv_test imu_csv_test.cc dataset)
rfulab_test(dataset_test dataset_test.cc dataset)
rfulab_test(interrupt_cleanup_test interrupt_test.cc dataset)
rfulab_test(hdf5_test hdf5_test.cc dataset)
target_link_libraries(hdf5_test PRIVATE PkgConfig::RFULAB_HDF5)  # malformed files by the C API
# h5py (Debian python3-h5py) reads dataset.h5 without rfulab: the same numbers as the CSV files.
add_test(NAME dataset.h5py_reads_hdf5
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_h5py.py $<TARGET_FILE:rfulab>)
