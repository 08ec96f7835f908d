#include "simgen/core/damped_oscillation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rfu/units.h"

namespace simgen {

DampedOscillation::DampedOscillation(double natural_hz, double damping_ratio, Peak peak) {
  if (!(natural_hz > 0) || !(damping_ratio > 0 && damping_ratio < 1))
    throw std::invalid_argument("DampedOscillation: needs natural_hz > 0, damping in (0, 1)");
  const double omega_n = 2 * rfu::kPi * natural_hz;
  sigma_ = damping_ratio * omega_n;
  omega_d_ = omega_n * std::sqrt(1 - damping_ratio * damping_ratio);
  // The displacement's only maximum: tan(omega_d s) = omega_d / sigma.
  const double s_peak = std::atan2(omega_d_, sigma_) / omega_d_;
  const double h_peak = std::exp(-sigma_ * s_peak) * std::sin(omega_d_ * s_peak);
  if (peak == Peak::kDisplacement) {
    k_ = 1.0 / h_peak;
  } else {
    // |h''| = e^(-sigma s) |(sigma^2 - omega_d^2) sin - 2 sigma omega_d cos|: its largest value
    // lies within the first period; a fine scan then a golden-section refinement.
    auto acc = [&](double s) {
      return std::exp(-sigma_ * s) *
             std::abs((sigma_ * sigma_ - omega_d_ * omega_d_) * std::sin(omega_d_ * s) -
                      2 * sigma_ * omega_d_ * std::cos(omega_d_ * s));
    };
    const double period = 2 * rfu::kPi / omega_d_;
    double best = acc(0.0), best_s = 0.0;
    constexpr int kScan = 4000;
    for (int i = 1; i <= kScan; ++i) {
      const double s = period * i / kScan;
      if (acc(s) > best) best = acc(s), best_s = s;
    }
    double a = std::max(0.0, best_s - period / kScan), b = best_s + period / kScan;
    for (int i = 0; i < 100; ++i) {
      const double m1 = b - 0.618033988749895 * (b - a), m2 = a + 0.618033988749895 * (b - a);
      if (acc(m1) < acc(m2))
        a = m1;
      else
        b = m2;
    }
    k_ = 1.0 / std::max(best, acc(0.5 * (a + b)));
  }
  // e^(-sigma s) k max(1, omega_d, omega_n^2) < 1e-13 of the normalised peak.
  const double scale = k_ * std::max({1.0, omega_d_, omega_n * omega_n});
  support_s_ = std::log(scale / 1e-13) / sigma_;
}

DampedOscillation::Value DampedOscillation::Eval(double s) const {
  if (!(s >= 0.0) || s > support_s_) return {};
  const double e = k_ * std::exp(-sigma_ * s);
  const double sn = std::sin(omega_d_ * s), cs = std::cos(omega_d_ * s);
  return {e * sn, e * (omega_d_ * cs - sigma_ * sn),
          e * ((sigma_ * sigma_ - omega_d_ * omega_d_) * sn - 2 * sigma_ * omega_d_ * cs)};
}

}  // namespace simgen
