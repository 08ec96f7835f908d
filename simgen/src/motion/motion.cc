#include "simgen/motion/motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rfu/units.h"
#include "simgen/core/rng.h"

namespace simgen {

ActivityEnvelope::ActivityEnvelope(std::vector<Knot> knots, double ramp_s)
    : knots_(std::move(knots)), ramp_s_(ramp_s) {
  ordered_ = ramp_s_ >= 0.0;
  for (std::size_t i = 1; i < knots_.size(); ++i) {
    if (!(knots_[i].t_s >= knots_[i - 1].t_s + ramp_s_)) ordered_ = false;
  }
}

Kin1 ActivityEnvelope::Eval(double t) const {
  const double level = knots_.empty() ? 0.0 : knots_.front().from;
  if (!ordered_ || knots_.size() < 2) return EvalFrom(0, level, t);
  // The knots before the last one that has started have finished their transitions (ordered_), so
  // the walk below would only have set the level to each one's `to` in turn: start it at that last
  // knot.
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t,
                                   [](double v, const Knot& k) { return v < k.t_s; });
  if (it == knots_.begin()) return {level, 0.0, 0.0};
  const auto last = static_cast<std::size_t>(it - knots_.begin()) - 1;
  return EvalFrom(last, last == 0 ? level : knots_[last - 1].to, t);
}

Kin1 ActivityEnvelope::EvalFrom(std::size_t first, double level, double t) const {
  for (std::size_t i = first; i < knots_.size(); ++i) {
    const Knot& k = knots_[i];
    if (t < k.t_s) break;
    if (t >= k.t_s + ramp_s_) {
      level = k.to;
      continue;
    }
    // Quintic smootherstep s(u) = 6u^5 - 15u^4 + 10u^3: s, s', s'' vanish appropriately at u =
    // 0, 1.
    const double u = (t - k.t_s) / ramp_s_;
    const double s = u * u * u * (u * (6.0 * u - 15.0) + 10.0);
    const double ds = 30.0 * u * u * (u - 1.0) * (u - 1.0);
    const double dds = 60.0 * u * (2.0 * u * u - 3.0 * u + 1.0);
    const double d = k.to - k.from;
    return {k.from + d * s, d * ds / ramp_s_, d * dds / (ramp_s_ * ramp_s_)};
  }
  return {level, 0.0, 0.0};
}

void ManualMotionParams::Validate(const char* where) const {
  auto bad = [where](const char* field, double v, const char* what) {
    throw std::invalid_argument(std::string(where) + "." + field + " = " + std::to_string(v) +
                                ": " + what);
  };
  if (!(amplitude_deg >= 0.0 && amplitude_deg <= 170.0))
    bad("amplitude_deg", amplitude_deg, "must be in [0, 170]");
  if (!(f_min_hz > 0.0)) bad("f_min_hz", f_min_hz, "must be > 0");
  if (!(f_max_hz >= f_min_hz && f_max_hz <= 20.0))
    bad("f_max_hz", f_max_hz, "must be in [f_min_hz, 20]");
  if (components < 1 || components > 100) bad("components", components, "must be in [1, 100]");
  if (!(rest_start_s >= 0.0)) bad("rest_start_s", rest_start_s, "must be >= 0");
  if (!(active_min_s > 0.0)) bad("active_min_s", active_min_s, "must be > 0");
  if (!(active_max_s >= active_min_s)) bad("active_max_s", active_max_s, "must be >= active_min_s");
  if (!(pause_min_s >= 0.0)) bad("pause_min_s", pause_min_s, "must be >= 0");
  if (!(pause_max_s >= pause_min_s)) bad("pause_max_s", pause_max_s, "must be >= pause_min_s");
  if (!(ramp_s > 0.0)) bad("ramp_s", ramp_s, "must be > 0");
}

ManualMotion::ManualMotion(const ManualMotionParams& p, double duration_s, std::uint64_t seed)
    : envelope_({}, p.ramp_s) {
  p.Validate("motion");
  Rng rng(seed);
  // Component amplitudes: random positive weights normalised so that sum(a_i^2) = A^2, which gives
  // the signal an RMS of A / sqrt(2), like a sinusoid of amplitude A.
  std::vector<double> w(static_cast<std::size_t>(p.components));
  double sum2 = 0.0;
  for (auto& wi : w) {
    wi = rng.Uniform(0.5, 1.0);
    sum2 += wi * wi;
  }
  const double amp = rfu::DegToRad(p.amplitude_deg);
  for (const double wi : w) {
    const double f = rng.Uniform(p.f_min_hz, p.f_max_hz);
    components_.push_back(
        {amp * wi / std::sqrt(sum2), 2.0 * rfu::kPi * f, rng.Uniform(0.0, 2.0 * rfu::kPi)});
  }
  // Envelope: rest, then alternating activity and pauses until the end of the trial.
  std::vector<ActivityEnvelope::Knot> knots;
  double t = p.rest_start_s;
  while (t < duration_s) {
    knots.push_back({t, 0.0, 1.0});
    t += p.ramp_s + rng.Uniform(p.active_min_s, p.active_max_s);
    if (t >= duration_s) break;
    knots.push_back({t, 1.0, 0.0});
    t += p.ramp_s + rng.Uniform(p.pause_min_s, p.pause_max_s);
  }
  envelope_ = ActivityEnvelope(std::move(knots), p.ramp_s);
}

Kin1 ManualMotion::Eval(double t) const {
  double s = 0.0, ds = 0.0, dds = 0.0;
  for (const auto& c : components_) {
    const double a = c.omega_rad_s * t + c.phase_rad;
    s += c.amplitude_rad * std::sin(a);
    ds += c.amplitude_rad * c.omega_rad_s * std::cos(a);
    dds -= c.amplitude_rad * c.omega_rad_s * c.omega_rad_s * std::sin(a);
  }
  const Kin1 e = envelope_.Eval(t);
  return {e.q * s, e.qd * s + e.q * ds, e.qdd * s + 2.0 * e.qd * ds + e.q * dds};
}

double ManualMotion::Position(double t) const {
  double s = 0.0;
  for (const auto& c : components_)
    s += c.amplitude_rad * std::sin(c.omega_rad_s * t + c.phase_rad);
  return envelope_.Eval(t).q * s;
}

}  // namespace simgen
