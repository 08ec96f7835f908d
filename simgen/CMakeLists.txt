# simgen: the simulator. The only part of rfulab that links MuJoCo.
add_library(simgen
  src/rng.cc
  src/magnetic_field.cc
  src/imu_error_model.cc
  src/motion.cc
  src/sampled_motion.cc
  src/rig_motion.cc
  src/rig.cc
  src/bvh.cc
  src/mujoco_model.cc
  src/scenario.cc
  src/scenario_fields.cc
  src/table_sink.cc
  src/hdf5_tables.cc
  src/trial_writer.cc
  src/gimbal.cc
  src/gait_cycle.cc
  src/walking_population.cc
  src/walking_motion.cc
  src/mot_file.cc
  src/subject_model.cc
  src/walking.cc
  src/generate.cc
  src/realism.cc
  src/soft_tissue.cc
  src/damped_oscillation.cc
  src/gait_cycle_coefficients.cc
  src/omc.cc
  src/zero_lag_filter.cc
)
target_include_directories(simgen PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(simgen PUBLIC rfu dataset mujoco::mujoco yaml-cpp fmt::fmt PRIVATE rfulab_warnings)
