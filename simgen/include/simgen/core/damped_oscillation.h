#pragma once
// The response of a damped oscillator to an impulse at s = 0, normalised to a chosen peak: the
// shape of an attachment's wobble after heel strike and of the limb's impact transient.
//   h(s) = k e^(-sigma s) sin(omega_d s) for s >= 0, 0 before,
//   sigma = zeta omega_n, omega_d = omega_n sqrt(1 - zeta^2), omega_n = 2 pi natural_hz.
// Its velocity jumps at s = 0 (an impulse), so its acceleration is discontinuous there, as a
// measured impact is between two samples.

namespace simgen {

struct DampedOscillation {
  enum class Peak { kDisplacement, kAcceleration };
  // `peak`: which of h and h'' reaches 1 at its largest |value| (for s >= 0).
  DampedOscillation(double natural_hz, double damping_ratio, Peak peak);
  struct Value {
    double h = 0.0, dh = 0.0, ddh = 0.0;  // h [1], dh/ds [1/s], d2h/ds2 [1/s^2]
  };
  Value Eval(double s) const;
  // Beyond this delay the response is below 1e-13 of its peak (Eval gives 0) [s].
  double support_s() const { return support_s_; }

 private:
  double sigma_ = 0.0, omega_d_ = 0.0, k_ = 1.0, support_s_ = 0.0;
};

}  // namespace simgen
