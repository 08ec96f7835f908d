# dataset: format v1 on disk (writer helpers and a validating reader). Depends on rfu's data types only.
add_library(dataset src/error.cc src/csv.cc src/imu_csv.cc src/dataset.cc src/interrupt.cc src/output_lock.cc
            src/export.cc src/storage.cc src/hdf5.cc src/table_store.cc
            src/json_values.cc)
target_include_directories(dataset PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
target_link_libraries(dataset PUBLIC rfu nlohmann_json::nlohmann_json fmt::fmt PRIVATE rfulab_warnings)
find_package(Threads REQUIRED)
target_link_libraries(dataset PRIVATE Threads::Threads)  # the interrupt cleanup's thread
# HDF5 storage (dataset/hdf5.h): Debian's libhdf5-dev, the serial thread-safe build, through its
# pkg-config file (CMake's FindHDF5 needs the C language enabled).
find_package(PkgConfig REQUIRED)
pkg_check_modules(RFULAB_HDF5 REQUIRED IMPORTED_TARGET GLOBAL hdf5-serial)
target_link_libraries(dataset PRIVATE PkgConfig::RFULAB_HDF5)
