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

GaitHarmonics::GaitHarmonics(double phase) {
  for (std::size_t k = 1; k <= kGaitHarmonics; ++k) {
    const double kd = static_cast<double>(k);
    cos_k[k - 1] = std::cos(kd * phase);
    sin_k[k - 1] = std::sin(kd * phase);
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
