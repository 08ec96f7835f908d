#include "simgen/gait_cycle.h"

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

CurveValue EvalCurve(const GaitCurve& curve, double phase) {
  CurveValue v;
  v.f = curve.coef_deg[0];
  for (std::size_t k = 1; k <= kGaitHarmonics; ++k) {
    const double a = curve.coef_deg[2 * k - 1], b = curve.coef_deg[2 * k];
    const double kd = static_cast<double>(k);
    const double c = std::cos(kd * phase), s = std::sin(kd * phase);
    v.f += a * c + b * s;
    v.df += kd * (-a * s + b * c);
    v.ddf += -kd * kd * (a * c + b * s);
  }
  return v;
}

}  // namespace simgen
