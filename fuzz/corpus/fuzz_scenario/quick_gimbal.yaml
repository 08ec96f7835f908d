# A short gimbal scenario for tests and demos: two 30-s trials, analysed in 10-s subsets.
name: quick_gimbal
kind: gimbal
model: gimbal
seed: 7
trials: 2
duration_s: 30
imu:
  preset: mpu9250
  sample_period_ms: 13.5
analysis:
  filter: complementary
  subset_s: 10
motion:
  j1: {rest_start_s: 2, active_min_s: 4, active_max_s: 8, pause_min_s: 1, pause_max_s: 3}
  j2: {rest_start_s: 2, active_min_s: 4, active_max_s: 8, pause_min_s: 1, pause_max_s: 3}
  j3: {rest_start_s: 2, active_min_s: 4, active_max_s: 8, pause_min_s: 1, pause_max_s: 3}
