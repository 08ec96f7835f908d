#pragma once
// static (Favre et al. 2008): the constant correction solved (Wahba, SVD) from the first
// calibration movement, in which both segments rotate together: the two rates in E1/E2 and the two
// accelerometers (gravity). Batch: that constant throughout. Stream: identity until the first
// movement has ended, then that constant. No calibration movement: identity, kNoCalibration; a
// movement in which a segment stays still (the heading unobservable): the gravity-only arc,
// kDegenerate.

#include "rfu/rfu_method.h"

namespace rfu {

struct StaticState {
  RfuStatus status = RfuStatus::kOk;
  Quat q_E1E2 = Quat::Identity();
  bool solved = false;  // the first movement has ended
};

class StaticMethod final : public RfuMethod {
 public:
  explicit StaticMethod(const RfuContext& context);
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return state_.status; }
  const StaticState& state() const { return state_; }

 private:
  std::vector<Interval> together_;
  StaticState state_;
  std::vector<PairSample> calibration_;  // the samples of the first movement so far
};

RfuMethodInfo StaticMethodInfo();

}  // namespace rfu
