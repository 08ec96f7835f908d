# simgen: the simulator. The only part of rfulab that links MuJoCo.
add_library(simgen
  src/core/damped_oscillation.cc
  src/core/mujoco_model.cc
  src/core/realism.cc
  src/core/rng.cc
  src/kinds/gimbal.cc
  src/kinds/rig.cc
  src/kinds/rig_model.cc
  src/kinds/trial_setup.cc
  src/kinds/walking.cc
  src/motion/bvh.cc
  src/motion/gait_cycle.cc
  src/motion/gait_cycle_coefficients.cc
  src/motion/mot_file.cc
  src/motion/motion.cc
  src/motion/rig_motion.cc
  src/motion/rig_protocol.cc
  src/motion/sampled_motion.cc
  src/motion/subject_model.cc
  src/motion/walking_motion.cc
  src/motion/walking_population.cc
  src/output/async_tables.cc
  src/output/hdf5_tables.cc
  src/output/omc.cc
  src/output/table_sink.cc
  src/output/trial_writer.cc
  src/scenario/read_helpers.cc
  src/scenario/rig_read.cc
  src/scenario/scenario.cc
  src/scenario/scenario_json.cc
  src/scenario/scenario_fields.cc
  src/sensors/imu_error_model.cc
  src/sensors/magnetic_field.cc
  src/sensors/soft_tissue.cc
  src/generate.cc
)
target_include_directories(simgen PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # private headers: "motion/subject_model.h"
target_link_libraries(simgen PUBLIC rfu dataset mujoco::mujoco yaml-cpp fmt::fmt PRIVATE Boost::headers rfulab_warnings)
