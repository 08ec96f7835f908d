#pragma once
// linear (Brennan et al. 2011): static's correction at the first and at the last calibration
// movement, slerp (linear in time) between the end of the first and the start of the last, held
// outside. A movement that could not be solved does not pull the interpolation (the other one is
// used; kDegenerate); one movement: static's constant, kOneCalibration; none: identity,
// kNoCalibration. Stream (the interpolation needs the future): static until the last movement has
// ended, then that movement's constant.

#include "rfu/rfu_method.h"

namespace rfu {

struct LinearState {
  RfuStatus status = RfuStatus::kOk;
  Quat q_E1E2 = Quat::Identity();
  std::size_t next_interval = 0;  // the movement being collected (together.size(): done)
};

class LinearMethod final : public RfuMethod {
 public:
  explicit LinearMethod(const RfuContext& context);
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return state_.status; }
  const LinearState& state() const { return state_; }

 private:
  std::vector<Interval> together_;
  LinearState state_;
  std::vector<PairSample> calibration_;  // the samples of the current movement so far
};

RfuMethodInfo LinearMethodInfo();

}  // namespace rfu
