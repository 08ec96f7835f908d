# Ablation: the fixed fusion weight of q_mag against q_acc (Eq. 8 with constant coefficients, after Seel & Ruppin
# 2017), from pure gravity (0) to pure magnetometer (1) — where yi2021's fitted weight should land.
#   rfulab sweep study/sweeps/fusion_weight.yaml --out results/sweep_weight
name: fusion_weight
base: ../../simgen/scenarios/quick_walking.yaml
seeds: 2
filter: complementary
methods: [fixed_fusion, yi2021]
axes:
  - key: rfu.fixed_weight
    name: weight
    values: [0, 0.25, 0.5, 0.75, 1]
