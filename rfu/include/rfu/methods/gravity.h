#pragma once
// gravity (Fasel et al. 2017): the shortest arc taking IMU 2's specific force seen in E2 onto IMU
// 1's seen in E1, low-passed (smoothing_time_s); blind to heading. By default on the specific
// forces moved to the joint centre (acc_source "joint_centre": rfu::AtJointCentre, the centre from
// the whole series); "raw" compares the sensors' own (as rfulab did before December 2026). The
// stream takes accelerations as given (already at the centre, or raw); a sample without an arc
// (zero, non-finite or antiparallel) holds the last one and gives kDegenerate.

#include <string>

#include "rfu/rfu_method.h"

namespace rfu {

struct GravityParams {
  double smoothing_time_s = 1.0;  // low-pass of the pointwise correction [s]
  // "joint_centre" (Fasel et al. 2017: both specific forces moved to the joint centre) or "raw"
  // (the sensors' own).
  std::string acc_source = "joint_centre";
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

struct GravityState {
  bool first = true;
  double t_prev_s = 0.0;
  Quat last_acc = Quat::Identity();  // the last observable arc
  Quat q_E1E2 = Quat::Identity();
  RfuStatus status = RfuStatus::kOk;
};

class GravityMethod final : public RfuMethod {
 public:
  explicit GravityMethod(GravityParams params = {});
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return state_.status; }
  const GravityState& state() const { return state_; }

 private:
  GravityParams p_;
  GravityState state_;
};

RfuMethodInfo GravityMethodInfo();

}  // namespace rfu
