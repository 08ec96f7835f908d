#include "rfu/methods/gravity.h"

#include <stdexcept>

#include "common.h"
#include "rfu/rfu_params.h"

namespace rfu {

void GravityParams::Validate() const {
  methods::RequirePositive("RfuParams.gravity.smoothing_time_s", smoothing_time_s);
  if (acc_source != "joint_centre" && acc_source != "raw") {
    throw std::invalid_argument("RfuParams.gravity.acc_source = '" + acc_source +
                                "': must be joint_centre or raw");
  }
}

GravityMethod::GravityMethod(GravityParams params) : p_(std::move(params)) { p_.Validate(); }

Quat GravityMethod::Update(const PairSample& s) {
  const double dt = state_.first ? 0.0 : s.t_s - state_.t_prev_s;
  const bool was_first = state_.first;
  state_.first = false;
  state_.t_prev_s = s.t_s;
  ArcStatus st;
  const Quat arc = ShortestArc(s.q_E2S2 * s.acc2, s.q_E1S1 * s.acc1, &st);
  if (st == ArcStatus::kOk) {
    state_.last_acc = arc;
  } else {
    methods::MarkDegenerate(&state_.status);
  }
  state_.q_E1E2 =
      was_first ? state_.last_acc
                : methods::LowPassStep(state_.q_E1E2, state_.last_acc, dt, p_.smoothing_time_s);
  return state_.q_E1E2;
}

RfuMethodInfo GravityMethodInfo() {
  RfuMethodInfo m;
  m.name = "gravity";
  m.summary =
      "Fasel et al. 2017: shortest arc between the specific forces at the joint centre, low-passed";
  m.param_keys = {"gravity_smoothing_time_s", "gravity_acc_source"};
  m.uses_joint_centre = [](const RfuParams& p) { return p.gravity.acc_source == "joint_centre"; };
  m.make = [](const RfuContext&, const RfuParams& p) -> std::unique_ptr<RfuMethod> {
    return std::make_unique<GravityMethod>(p.gravity);
  };
  return m;
}

}  // namespace rfu
