# A right arm as a rig (docs/scenarios.md, "Rig"): models/arm.xml driven by arm_motion.csv
# (scripts/make_arm_motion.py): 3 s static, 3 s of elbow flexion, 24 s of mixed reaching and turning.
name: arm_rig
kind: rig
model: ../../models/arm.xml
seed: 5
trials: 2
imus:
  - {name: thorax, site: imu_thorax}
  - {name: upper, site: imu_upper}
  - {name: fore, site: imu_fore}
  - {name: hand, site: imu_hand}
motion:
  file: arm_motion.csv
pairs:
  # q_thorax,upper = Rz(flexion) Rx(-abduction) Ry(internal rotation): ZXY with the middle angle negated.
  - {joint: shoulder, proximal: thorax, distal: upper, sequence: ZXY,
     axis_names: [flexion, abduction, rotation], signs: [1, -1, 1]}
  # One hinge about Z (the forearm IMU is on the ulna side: no pronation).
  - {joint: elbow, proximal: upper, distal: fore, sequence: ZXY,
     axis_names: [flexion, adduction, rotation]}
  # The model's own order below the elbow: pronation about Y, then wrist flexion about Z, deviation about X.
  - {joint: wrist, proximal: fore, distal: hand, sequence: YZX,
     axis_names: [pronation, flexion, deviation]}
phases:
  - {phase: static_pre, t_start_s: 0, t_end_s: 3}
  - {phase: elbow_calibration, t_start_s: 3, t_end_s: 6}
  - {phase: activities, t_start_s: 6, t_end_s: 30}
score_phases: [activities]
imu: {preset: xsens_mtw, sample_period_ms: 10}
field: {preset: lab}
analysis: {filter: complementary}
