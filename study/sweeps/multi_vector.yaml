# rfulab's own method (#14; docs/rfu.md): multi_vector (causal) and multi_vector_smooth (offline) beside the
# methods that need no calibration movement, one plate beside the right thigh (base_one_plate.yaml), over the
# random walk of the heading correction (the default, 0.0175 rad/sqrt(s) = 1 deg/sqrt(s), was chosen on the
# development set of docs/rfu.md, not on this sweep; 2 x 4 = 8 jobs of 2 subjects).
#   rfulab sweep study/sweeps/multi_vector.yaml --out results/sweep_multi_vector
# The paper-protocol figures of docs/rfu.md: the same methods on ../../simgen/scenarios/paper_walking_rigid.yaml.
name: multi_vector
base: base_one_plate.yaml
seeds: 2
methods: [none, gravity, fixed_fusion, heading, yi2021, yi2021_jc, multi_vector, multi_vector_smooth]
axes:
  - key: rfu.multi_vector_heading_walk_rad_sqrt_s
    values: [0.005, 0.0175, 0.05, 0.15]
