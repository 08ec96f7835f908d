#pragma once
// joint_axis (after Vitali et al. 2017): the joint axis seen from both estimates must coincide,
// j1_E1 = q_E1E2 j2_E2. Pointwise shortest arc taking q_E2S2 j2 onto q_E1S1 j1 where the hinge
// holds (the joint rotates: the hinge rate |gyr2.j2 - gyr1.j1| at least min_rate_rad_s,
// frame-free), low-passed (smoothing_time_s); blind to rotation about the axis. Batch:
// slerp-interpolated between those samples (held at the ends), then low-passed; no such sample:
// identity, kDegenerate. Stream: the last valid arc held instead of interpolating across gaps.

#include "rfu/rfu_method.h"

namespace rfu {

struct JointAxisMethodParams {
  double min_rate_rad_s = 0.5;    // the hinge "holds" where |gyr2.j2 - gyr1.j1| is at least this
  double smoothing_time_s = 1.0;  // low-pass of the pointwise correction [s]
  void Validate() const;          // throws std::invalid_argument naming the field and value
};

struct JointAxisMethodState {
  bool first = true;
  double t_prev_s = 0.0;
  bool have_arc = false;  // a sample where the hinge held has been seen
  Quat q_E1E2 = Quat::Identity();
};

class JointAxisMethod final : public RfuMethod {
 public:
  JointAxisMethod(const RfuContext& context, JointAxisMethodParams params = {});
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return RfuStatus::kOk; }
  const JointAxisMethodState& state() const { return state_; }

 private:
  JointAxisMethodParams p_;
  Vec3 j1_S1_, j2_S2_;  // unit
  JointAxisMethodState state_;
};

RfuMethodInfo JointAxisMethodInfo();

}  // namespace rfu
