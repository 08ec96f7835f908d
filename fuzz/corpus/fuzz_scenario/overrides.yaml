seed: 3
imu:
  preset: mpu9250
  gyr: {noise_density_dps_rthz: 0.02, range_dps: .inf}
  acc: {bias_sigma_mg: [1, 2, 3], scale_sigma_pct: 0.5}
  mag: {noise_rms_uT: 0.7}
  attached: {imu3: {moment_Am2: [0, 0, 0.01], offset_m: [0, 0, 0.05]}}
field:
  preset: lab
  dipoles:
    - {p_m: [1, 0, 0], moment_Am2: [0, 0, 2]}
  gradient_uT_per_m: [[0, 1, 0], [0, 0, 0], [0, 0, 0]]
  heading_zones: [{center_m: [0, 0, 0], radius_m: 0.4, rotation_deg: 10}]
encoders: {rate_hz: 250, resolution_bits: 12, noise_deg: 0.01}
analysis: {filter: truth, subset_s: 20, complementary: {acc_time_constant_s: 2}}
