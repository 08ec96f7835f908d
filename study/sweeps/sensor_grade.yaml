# Ablation: sensor grade and sample period, in the paper's treadmill field (quick protocol).
# 4 presets x 3 periods x 2 replicates = 24 jobs.
#   rfulab sweep study/sweeps/sensor_grade.yaml --out results/sweep_sensor
name: sensor_grade
base: ../../simgen/scenarios/quick_walking.yaml
seeds: 2
filter: complementary
axes:
  - key: imu.preset
    name: preset
    values: [ideal, xsens_mtw, trigno_avanti, mpu9250]
  - key: imu.sample_period_ms
    name: sample_period_ms
    values: [5, 13.5, 20]
