#pragma once
// yi2021 (Yi et al. 2021, as restated in docs/rfu.md): the pointwise shortest arcs q_acc (specific
// forces) and q_mag (fields, in q_acc's hemisphere), fused as q_corr = normalize(lambda q_mag +
// (1 - lambda) q_acc) with one weight lambda in [0, 1], fitted (Ceres LM, bounded) on
// sum |j1_E1 - q_corr j2_E2|^2 over the last `window` samples at the end of every `interval`
// samples and used for the next interval; initial_weight before the first fit; optionally
// low-passed (smoothing_time_s; 0 = pointwise, as published). yi2021_jc (beyond the paper) is the
// same class on accelerations moved to the joint centre. Without the magnetometer: q_acc alone,
// lambda 0, kNoMagnetometer.

#include <deque>

#include "rfu/rfu_method.h"

namespace rfu {

struct YiParams {
  int window = 200;               // N, samples of the cost window
  int interval = 100;             // I_n, samples between refits
  double initial_weight = 0.5;    // the fusion weight before the first fit [-]
  double smoothing_time_s = 0.0;  // (beyond the paper) low-pass of q_corr [s]; 0 = pointwise
  void Validate() const;          // throws std::invalid_argument naming the field and value
};

struct YiState {
  struct Sample {
    double t_s = 0.0;
    Quat q_acc, q_mag;
    Vec3 a1_E1, a2_E2;  // the joint axes seen in each estimate's frame
  };
  bool first = true;
  double t_prev_s = 0.0;
  Quat last_acc = Quat::Identity(), last_mag = Quat::Identity();  // the last observable arcs
  std::deque<Sample> window;  // the last `window` observable samples
  std::size_t count = 0;      // samples seen
  double lambda = 0.5;        // the fusion weight in effect
  Quat q_E1E2 = Quat::Identity();
  RfuStatus status = RfuStatus::kOk;
};

class Yi2021Method final : public RfuMethod {
 public:
  Yi2021Method(const RfuContext& context, YiParams params = {}, bool use_magnetometer = true);
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return state_.status; }
  double weight() const override { return state_.lambda; }
  const YiState& state() const { return state_; }

 private:
  void Refit();  // lambda from the window
  YiParams p_;
  bool use_magnetometer_;
  Vec3 j1_S1_, j2_S2_;  // unit
  YiState state_;
};

RfuMethodInfo Yi2021MethodInfo();
RfuMethodInfo Yi2021JcMethodInfo();  // yi2021 on joint-centre accelerations

}  // namespace rfu
