#include "rfu/methods/heading.h"

#include <cmath>

#include "common.h"
#include "heading_terms.h"
#include "rfu/rfu_params.h"
#include "rfu/units.h"

namespace rfu {

void HeadingParams::Validate() const {
  methods::RequirePositive("RfuParams.heading.window_s", window_s);
  methods::RequirePositive("RfuParams.heading.time_constant_s", time_constant_s);
}

HeadingMethod::HeadingMethod(const RfuContext& context, HeadingParams params)
    : p_(params), j1_S1_(context.j1_S1.normalized()), j2_S2_(context.j2_S2.normalized()) {
  p_.Validate();
}

Quat HeadingMethod::Update(const PairSample& s) {
  const double dt = state_.first ? 0.0 : s.t_s - state_.t_prev_s;
  state_.first = false;
  state_.t_prev_s = s.t_s;
  const Vec3 a1_E1 = s.q_E1S1 * j1_S1_, a2_E2 = s.q_E2S2 * j2_S2_;
  HeadingState::Terms entry;
  entry.t_s = s.t_s;
  methods::HeadingTerms(a1_E1, a2_E2, &entry.s, &entry.c, &entry.w);
  std::deque<HeadingState::Terms>& window = state_.window;
  window.push_back(entry);
  while (!window.empty() && window.front().t_s < s.t_s - p_.window_s) window.pop_front();
  double hs = 0.0, hc = 0.0, wsum = 0.0;
  for (const HeadingState::Terms& w : window) {
    hs += w.s;
    hc += w.c;
    wsum += w.w;
  }
  const double delta = std::atan2(hs, hc);
  const double rating = wsum > 1e-12 ? std::hypot(hs, hc) / wsum : 0.0;
  if (rating > 0.1) {
    if (!state_.have_delta) {
      state_.delta_f_rad = delta;
      state_.have_delta = true;
    } else {
      state_.delta_f_rad +=
          rating * (1.0 - std::exp(-dt / p_.time_constant_s)) * WrapPi(delta - state_.delta_f_rad);
    }
  } else {
    methods::MarkDegenerate(&state_.status);  // a (nearly) vertical joint axis: the offset is held
  }
  return QuatFromAxisAngle(Vec3::UnitZ(), state_.delta_f_rad);
}

RfuMethodInfo HeadingMethodInfo() {
  RfuMethodInfo m;
  m.name = "heading";
  m.summary =
      "Laidig, Schauer, Seel 2017: heading offset from the horizontal joint axes, windowed, "
      "rated, filtered";
  m.param_keys = {"heading_window_s", "heading_time_constant_s"};
  m.make = [](const RfuContext& c, const RfuParams& p) -> std::unique_ptr<RfuMethod> {
    return std::make_unique<HeadingMethod>(c, p.heading);
  };
  m.needs_hinge = true;
  return m;
}

}  // namespace rfu
