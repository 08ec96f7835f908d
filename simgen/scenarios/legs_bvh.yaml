# Both legs walking, as a rig built from a BVH file (docs/scenarios.md, "Rig from a BVH file"): legs_walk.bvh
# (written by scripts/make_legs_bvh.py: 2 s standing, 10 s walking in place at 0.9 strides/s) gives the model
# (a free Hips root, a ball joint per hip, knee and ankle) and the motion. The BVH frame is Y up, the subject
# faces +Z, +X is the subject's left; each joint turns Z, then X', then Y'' (the file's channel order), so the
# pairs decompose ZXY and the signs turn the channel angles into clinical ones (scripts/make_legs_bvh.py:
# flexion is -X at the hip and ankle, +X at the knee; adduction and internal rotation are -Z / -Y on the left
# leg, +Z / +Y on the right).
name: legs_bvh
kind: rig
seed: 9
trials: 2
motion:
  bvh: legs_walk.bvh
  bvh_length_unit_m: 0.01      # the file is in centimetres
imus:                          # sites made on BVH segments: offset in the segment frame [m], mounting q_SB
  - {name: pelvis, segment: Hips, offset_m: [0, 0, -0.09], q_SB: [0.5, -0.5, -0.5, -0.5]}
  - {name: l_thigh, segment: LeftUpLeg, offset_m: [0.07, -0.2, 0], q_SB: [0.7071068, 0, -0.7071068, 0]}
  - {name: l_shank, segment: LeftLeg, offset_m: [0.01, -0.15, 0.05], q_SB: [0.9238795, 0, 0, 0.3826834]}
  - {name: l_foot, segment: LeftFoot, offset_m: [0, -0.04, 0.06], q_SB: [0.7071068, 0.7071068, 0, 0]}
  - {name: r_thigh, segment: RightUpLeg, offset_m: [-0.07, -0.2, 0], q_SB: [0.7071068, 0, 0.7071068, 0]}
  - {name: r_shank, segment: RightLeg, offset_m: [-0.01, -0.15, 0.05], q_SB: [0.9238795, 0, 0, -0.3826834]}
  - {name: r_foot, segment: RightFoot, offset_m: [0, -0.04, 0.06], q_SB: [0.7071068, 0.7071068, 0, 0]}
pairs:
  - {joint: l_hip, proximal: pelvis, distal: l_thigh, sequence: ZXY,
     axis_names: [adduction, flexion, rotation], signs: [-1, -1, -1]}
  # The BVH knee is a ball joint moving +-2 deg in ab/adduction and +-3 deg in rotation: declared hinge-like, so
  # the methods that rest on the hinge constraint run on it (the model alone would say "not a hinge").
  - {joint: l_knee, proximal: l_thigh, distal: l_shank, sequence: ZXY,
     axis_names: [adduction, flexion, rotation], signs: [-1, 1, -1], hinge: true}
  - {joint: l_ankle, proximal: l_shank, distal: l_foot, sequence: ZXY,
     axis_names: [inversion, dorsiflexion, rotation], signs: [-1, -1, -1]}
  - {joint: r_hip, proximal: pelvis, distal: r_thigh, sequence: ZXY,
     axis_names: [adduction, flexion, rotation], signs: [1, -1, 1]}
  - {joint: r_knee, proximal: r_thigh, distal: r_shank, sequence: ZXY,
     axis_names: [adduction, flexion, rotation], signs: [1, 1, 1], hinge: true}
  - {joint: r_ankle, proximal: r_shank, distal: r_foot, sequence: ZXY,
     axis_names: [inversion, dorsiflexion, rotation], signs: [1, -1, 1]}
phases:
  - {phase: static_pre, t_start_s: 0, t_end_s: 2}
  - {phase: walking, t_start_s: 3, t_end_s: 12}
score_phases: [walking]
imu: {preset: xsens_mtw, sample_period_ms: 10}
field: {preset: lab}
