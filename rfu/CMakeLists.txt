# rfu: the algorithms library. Depends on Eigen and Ceres only; never on MuJoCo (it runs on real recordings).
add_library(rfu
  src/quat.cc
  src/euler.cc
  src/filter.cc
  src/filter_registry.cc
  src/yi2018_filter.cc
  src/complementary_filter.cc
  src/madgwick_filter.cc
  src/mahony_filter.cc
  src/robust_filter.cc
  src/magnetometer_free_filter.cc
  src/frame_conventions.cc
  src/joint_axis.cc
  src/joint_center.cc
  src/alignment.cc
  src/rfu_methods.cc
  src/rfu_registry.cc
  src/methods/calibration.cc
  src/methods/none.cc
  src/methods/static.cc
  src/methods/linear.cc
  src/methods/joint_axis.cc
  src/methods/gravity.cc
  src/methods/fixed_fusion.cc
  src/methods/heading.cc
  src/methods/yi2021.cc
  src/methods/multi_vector.cc
  src/parallel.cc
  src/zero_lag_filter.cc
)
target_include_directories(rfu PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)
target_link_libraries(rfu PUBLIC Eigen3::Eigen Ceres::ceres Threads::Threads PRIVATE rfulab_warnings)
