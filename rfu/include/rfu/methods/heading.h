#pragma once
// heading (Laidig, Schauer, Seel 2017): the heading offset about E1's vertical that turns the
// horizontal part of IMU 2's joint axis (in E2) onto IMU 1's (in E1), weighted least squares over
// a causal window (window_s), rated by its consistency (the resultant length in [0, 1]) and
// filtered (time_constant_s, scaled by the rating). A rating of 0.1 or less (a nearly vertical
// joint axis) holds the offset: kDegenerate. Corrects heading only.

#include <deque>

#include "rfu/rfu_method.h"

namespace rfu {

struct HeadingParams {
  double window_s = 4.0;         // window of the least-squares heading offset [s]
  double time_constant_s = 4.0;  // filter of the windowed estimates, scaled by their rating [s]
  void Validate() const;         // throws std::invalid_argument naming the field and value
};

struct HeadingState {
  struct Terms {
    double t_s = 0.0;
    double s = 0.0, c = 0.0,
           w = 0.0;  // the sample's heading terms (rfu/src/methods/heading_terms.h)
  };
  bool first = true;
  double t_prev_s = 0.0;
  std::deque<Terms> window;  // the samples of the last window_s (the oldest leaves in O(1))
  bool have_delta = false;
  double delta_f_rad = 0.0;  // the filtered heading offset
  RfuStatus status = RfuStatus::kOk;
};

class HeadingMethod final : public RfuMethod {
 public:
  HeadingMethod(const RfuContext& context, HeadingParams params = {});
  Quat Update(const PairSample& s) override;
  RfuStatus status() const override { return state_.status; }
  const HeadingState& state() const { return state_; }

 private:
  HeadingParams p_;
  Vec3 j1_S1_, j2_S2_;  // unit
  HeadingState state_;
};

RfuMethodInfo HeadingMethodInfo();

}  // namespace rfu
