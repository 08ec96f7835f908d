#pragma once
// The parameters of every RFU method in one aggregate (one member per method's Params, each with
// its defaults written once, in its own header), as the estimation pipeline and the sweeps pass
// them. Sweep keys (rfu.<key>, docs/sweeps.md) name the members flat: yi_window = yi.window,
// gravity_smoothing_time_s = gravity.smoothing_time_s, fixed_weight = fixed_fusion.weight, ...;
// each method's RfuMethodInfo::param_keys lists those it reads.

#include "rfu/methods/fixed_fusion.h"
#include "rfu/methods/gravity.h"
#include "rfu/methods/heading.h"
#include "rfu/methods/joint_axis.h"
#include "rfu/methods/multi_vector.h"
#include "rfu/methods/yi2021.h"

namespace rfu {

struct RfuParams {
  JointAxisMethodParams joint_axis;
  GravityParams gravity;
  FixedFusionParams fixed_fusion;
  HeadingParams heading;
  YiParams yi;                     // yi2021 and yi2021_jc
  MultiVectorParams multi_vector;  // multi_vector and multi_vector_smooth
  // false for 6D orientations (a filter run without the magnetometer, "<filter>_6d"): the field is
  // never read; fixed_fusion and yi2021 then use gravity alone (q_acc) and report kNoMagnetometer.
  // Set by the estimation pipeline from the filter's name (estimate/estimate.h).
  bool use_magnetometer = true;
  void Validate() const;  // every method's Validate(): std::invalid_argument naming field and value
};

}  // namespace rfu
