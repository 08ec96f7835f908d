# The paper's gimbal protocol (Yi et al. 2021, Sections 3.2-3.3): five trials of 120 s of "manually
# activated" rotation about j2 (the other axes moved too), IMUs sampled every 13.5 ms (Delsys Trigno),
# Hall encoders at 500 Hz, the deviation analysis in three 40-s subsets.
# Every field is documented in docs/scenarios.md; omitted fields take their defaults. The choices that bring
# the simulated deviations to the size the paper measured are explained in docs/calibration.md.
name: paper_gimbal
kind: gimbal
model: gimbal              # models/gimbal.xml
seed: 20210314
trials: 5
duration_s: 120
imu:
  sample_period_ms: 13.5   # Delsys Trigno Avanti
  preset: trigno_avanti    # the paper's IMU (docs/calibration.md)
encoders:
  rate_hz: 500
  resolution_bits: 14
  noise_deg: 0.0
field:
  preset: lab              # Earth field plus a lab bench's steel frame, a computer and the floor's gradient
  earth_strength_uT: 50
  earth_inclination_deg: 60
  earth_declination_deg: 0
motion:                    # turned by hand: band-limited (0.05-0.25 Hz) with pauses
  j1: {amplitude_deg: 15, f_max_hz: 0.25}
  j2: {amplitude_deg: 45, f_max_hz: 0.25}   # the main, manually activated axis
  j3: {amplitude_deg: 15, f_max_hz: 0.25}
analysis:
  filter: complementary
  subset_s: 40
  complementary: {acc_time_constant_s: 3, mag_time_constant_s: 8}
