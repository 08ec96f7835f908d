# Ablation of the seed paper's method (Yi et al. 2021, Fig. 9): the cost window N and the refit interval I_n,
# with the pointwise correction as published (yi_smoothing_time_s 0) and low-passed (1 s, beyond the paper).
# 4 x 3 x 2 = 24 grid points x 1 replicate; gravity and fixed_fusion run alongside as references.
#   rfulab sweep study/sweeps/yi2021_window.yaml --out results/sweep_yi2021
name: yi2021_window
base: ../../simgen/scenarios/quick_walking.yaml
seeds: 1
filter: complementary
methods: [gravity, fixed_fusion, yi2021]
axes:
  - key: rfu.yi_window
    name: window_n
    values: [50, 100, 200, 400]
  - key: rfu.yi_interval
    name: interval_n
    values: [25, 100, 400]
  - key: rfu.yi_smoothing_time_s
    name: smoothing_s
    values: [0, 1]
