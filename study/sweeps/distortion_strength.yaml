# Stress test: how the RFU methods degrade as one plate beside the thigh gets stronger and closer.
# 5 moments x 3 positions x 2 replicates = 30 jobs (about 1 s each on one core).
#   rfulab sweep study/sweeps/distortion_strength.yaml --out results/sweep_distortion
name: distortion_strength
base: base_one_plate.yaml
seeds: 2
seed_mode: common        # the same subjects and devices at every grid point: only the distortion changes
filter: complementary
axes:
  - key: field.dipoles[0].moment_Am2
    name: moment_Am2     # |m| of the plate's moment
    values: [[0, 0, 0], [0.05, 0.2, 0.125], [0.1, 0.4, 0.25], [0.2, 0.8, 0.5], [0.4, 1.6, 1.0]]
    labels: [0, 0.24, 0.48, 0.97, 1.93]
  - key: field.dipoles[0].p_m
    name: plate_y_m      # the plate's lateral position (the right thigh is near y = -0.08 m)
    values: [[0.0, -0.3, 0.5], [0.0, -0.45, 0.5], [0.0, -0.7, 0.5]]
    labels: [-0.3, -0.45, -0.7]
