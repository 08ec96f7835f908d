#pragma once
// fixed_fusion (after Seel & Ruppin 2017): normalize(weight q_mag + (1 - weight) q_acc) of the
// pointwise shortest arcs between the specific forces (q_acc) and the fields (q_mag, in q_acc's
// hemisphere), with a fixed weight. Without the magnetometer (RfuParams::use_magnetometer false)
// the field is never read: q_acc alone, kNoMagnetometer. An unobservable sample holds the last arc
// (kDegenerate); a magnetometer without a new sample (NaN) holds its last arc, not degenerate.

#include "rfu/rfu_method.h"

namespace rfu {

struct FixedFusionParams {
  double weight = 0.5;    // weight of q_mag (1 - weight on q_acc) [-], in [0, 1]
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

struct FixedFusionState {
  Quat last_acc = Quat::Identity(), last_mag = Quat::Identity();  // the last observable arcs
  Quat q_E1E2 = Quat::Identity();
  RfuStatus status = RfuStatus::kOk;
};

class FixedFusionMethod final : public RfuMethod {
 public:
  explicit FixedFusionMethod(FixedFusionParams params = {}, bool use_magnetometer = true);
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return state_.status; }
  const FixedFusionState& state() const { return state_; }

 private:
  FixedFusionParams p_;
  bool use_magnetometer_;
  FixedFusionState state_;
};

RfuMethodInfo FixedFusionMethodInfo();

}  // namespace rfu
