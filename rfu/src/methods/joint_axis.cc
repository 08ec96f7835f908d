#include "rfu/methods/joint_axis.h"

#include <cmath>

#include "common.h"
#include "rfu/rfu_params.h"

namespace rfu {

void JointAxisMethodParams::Validate() const {
  methods::RequirePositive("RfuParams.joint_axis.min_rate_rad_s", min_rate_rad_s);
  methods::RequirePositive("RfuParams.joint_axis.smoothing_time_s", smoothing_time_s);
}

JointAxisMethod::JointAxisMethod(const RfuContext& context, JointAxisMethodParams params)
    : p_(params), j1_S1_(context.j1_S1.normalized()), j2_S2_(context.j2_S2.normalized()) {
  p_.Validate();
}

Quat JointAxisMethod::Update(const PairSample& s) {
  const double dt = state_.first ? 0.0 : s.t_s - state_.t_prev_s;
  const bool was_first = state_.first;
  state_.first = false;
  state_.t_prev_s = s.t_s;
  const Vec3 a1_E1 = s.q_E1S1 * j1_S1_, a2_E2 = s.q_E2S2 * j2_S2_;
  const double hinge_rate = s.gyr2.dot(j2_S2_) - s.gyr1.dot(j1_S1_);
  ArcStatus st;
  const Quat arc = ShortestArc(a2_E2, a1_E1, &st);
  if (std::isfinite(hinge_rate) && std::abs(hinge_rate) >= p_.min_rate_rad_s &&
      st == ArcStatus::kOk) {
    state_.q_E1E2 = was_first || !state_.have_arc
                        ? arc
                        : methods::LowPassStep(state_.q_E1E2, arc, dt, p_.smoothing_time_s);
    state_.have_arc = true;
  }
  return state_.q_E1E2;
}

namespace {

RfuResult JointAxisBatch(const PairData& d, const RfuParams& params) {
  const JointAxisMethodParams& p = params.joint_axis;
  const std::size_t n = d.t_s.size();
  RfuResult r;
  r.q_E1E2.assign(n, Quat::Identity());
  std::vector<std::size_t> good;
  std::vector<Quat> arc;
  for (std::size_t i = 0; i < n; ++i) {
    // The hinge rate, frame-free: the difference of the two rates' components along each sensor's
    // axis.
    const double hinge_rate =
        d.gyr2[i].dot(d.j2_S2.normalized()) - d.gyr1[i].dot(d.j1_S1.normalized());
    if (!std::isfinite(hinge_rate) || !(std::abs(hinge_rate) >= p.min_rate_rad_s)) continue;
    const Vec3 a1_E1 = d.q_E1S1[i] * d.j1_S1.normalized();
    const Vec3 a2_E2 = d.q_E2S2[i] * d.j2_S2.normalized();
    ArcStatus st;
    const Quat q = ShortestArc(a2_E2, a1_E1, &st);
    if (st != ArcStatus::kOk) continue;
    good.push_back(i);
    arc.push_back(arc.empty() ? q : methods::SameHemisphere(q, arc.back()));
  }
  if (good.empty()) {
    r.status = RfuStatus::kDegenerate;
    return r;
  }
  std::vector<Quat> filled(n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (k + 1 < good.size() && good[k + 1] <= i) ++k;
    if (i <= good.front())
      filled[i] = arc.front();
    else if (k + 1 >= good.size())
      filled[i] = arc.back();
    else {
      const double u = (d.t_s[i] - d.t_s[good[k]]) / (d.t_s[good[k + 1]] - d.t_s[good[k]]);
      filled[i] = arc[k].slerp(u, arc[k + 1]).normalized();
    }
  }
  r.q_E1E2 = methods::Smooth(filled, d.t_s, p.smoothing_time_s);
  return r;
}

}  // namespace

RfuMethodInfo JointAxisMethodInfo() {
  RfuMethodInfo m;
  m.name = "joint_axis";
  m.summary =
      "after Vitali et al. 2017: shortest arc between the joint axes where the hinge holds, "
      "interpolated, low-passed";
  m.causal = false;  // the batch interpolates between the samples where the hinge holds
  m.param_keys = {"joint_axis_min_rate_rad_s", "joint_axis_smoothing_time_s"};
  m.make = [](const RfuContext& c, const RfuParams& p) -> std::unique_ptr<RfuMethod> {
    return std::make_unique<JointAxisMethod>(c, p.joint_axis);
  };
  m.batch = JointAxisBatch;
  m.needs_hinge = true;
  return m;
}

}  // namespace rfu
