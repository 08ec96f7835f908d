# A short walking scenario for tests and demos: two subjects, one 20-s walking trial each (with the protocol's
# calibration phases before and after), plates beside the treadmill.
name: quick_walking
kind: walking
model: lower_limb
seed: 11
subjects: 2
trials: 1
duration_s: 20
imu:
  preset: trigno_avanti
field:
  preset: plates_treadmill
walking:
  mode: treadmill
  static_s: 3
  functional_s: 8
  hip_abduction_s: 6
  transition_s: 1
