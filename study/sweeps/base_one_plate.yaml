# Base scenario of the distortion sweeps: the quick walking protocol (two subjects, one trial, 20 s of walking
# between the calibrations) in the Earth field plus ONE ferromagnetic plate beside the right thigh, whose moment
# and position the sweep varies (field.dipoles[0]). The walker treads in place facing +x; their right is -y.
name: base_one_plate
kind: walking
model: lower_limb
seed: 101
subjects: 2
trials: 1
duration_s: 20
imu:
  preset: trigno_avanti
field:
  preset: earth
  dipoles:
    - p_m: [0.0, -0.35, 0.5]
      moment_Am2: [0.2, 0.8, 0.5]
walking:
  mode: treadmill
  static_s: 3
  functional_s: 8
  hip_abduction_s: 6
  transition_s: 1
