#include "rfu/methods/fixed_fusion.h"

#include "common.h"
#include "rfu/rfu_methods.h"

namespace rfu {

void FixedFusionParams::Validate() const {
  methods::RequireIn("RfuParams.fixed_fusion.weight", weight, 0.0, 1.0);
}

FixedFusionMethod::FixedFusionMethod(FixedFusionParams params, bool use_magnetometer)
    : p_(params), use_magnetometer_(use_magnetometer) {
  p_.Validate();
  if (!use_magnetometer_) state_.status = RfuStatus::kNoMagnetometer;
}

Quat FixedFusionMethod::Update(const PairSample& s) {
  methods::VectorArcs arcs{state_.last_acc, state_.last_mag};
  const methods::VectorArcs::Arcs a = arcs.Update(s, use_magnetometer_);
  state_.last_acc = arcs.last_acc;
  state_.last_mag = arcs.last_mag;
  if (a.degenerate) methods::MarkDegenerate(&state_.status);
  state_.q_E1E2 = use_magnetometer_ ? FuseCorrections(a.q_acc, a.q_mag, p_.weight) : a.q_acc;
  return state_.q_E1E2;
}

RfuMethodInfo FixedFusionMethodInfo() {
  RfuMethodInfo m;
  m.name = "fixed_fusion";
  m.summary =
      "after Seel & Ruppin 2017: gravity and field arcs fused with a fixed weight, pointwise";
  m.param_keys = {"fixed_weight"};
  m.make = [](const RfuContext&, const RfuParams& p) -> std::unique_ptr<RfuMethod> {
    return std::make_unique<FixedFusionMethod>(p.fixed_fusion, p.use_magnetometer);
  };
  return m;
}

}  // namespace rfu
