#include "simgen/motion/gait_cycle.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace simgen {

const GaitCurve& NormativeGaitCurve(std::string_view name) {
  for (const auto& c : NormativeGaitCurves()) {
    if (c.name == name) return c;
  }
  throw std::invalid_argument("no normative gait curve '" + std::string(name) + "'");
}

// One sincos, then angle addition: cos((k+1) p) = cos(k p) cos p - sin(k p) sin p, sin((k+1) p) =
// sin(k p) cos p + cos(k p) sin p. The rounding grows by about one unit in the last place per step
// (tests/simgen/streaming_test.cc, GaitCycle, bounds it against sin and cos of k p); generator
// version 2.
GaitHarmonics::GaitHarmonics(double phase) {
  const double c1 = std::cos(phase), s1 = std::sin(phase);
  cos_k[0] = c1;
  sin_k[0] = s1;
  for (std::size_t k = 1; k < kGaitHarmonics; ++k) {
    cos_k[k] = cos_k[k - 1] * c1 - sin_k[k - 1] * s1;
    sin_k[k] = sin_k[k - 1] * c1 + cos_k[k - 1] * s1;
  }
}

CurveValue EvalCurve(const GaitCurve& curve, double phase) {
  return EvalCurve(curve, GaitHarmonics(phase));
}

CurveValue EvalCurve(const GaitCurve& curve, const GaitHarmonics& h) {
  CurveValue v;
  v.f = curve.coef_deg[0];
  for (std::size_t k = 1; k <= kGaitHarmonics; ++k) {
    const double a = curve.coef_deg[2 * k - 1], b = curve.coef_deg[2 * k];
    const double kd = static_cast<double>(k);
    const double c = h.cos_k[k - 1], s = h.sin_k[k - 1];
    v.f += a * c + b * s;
    v.df += kd * (-a * s + b * c);
    v.ddf += -kd * kd * (a * c + b * s);
  }
  return v;
}

}  // namespace simgen
