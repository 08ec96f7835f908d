// The registry of RFU methods: one line per method, in the order they are run (docs/rfu.md, "How to
// add a method").

#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "methods/common.h"
#include "rfu/methods/fixed_fusion.h"
#include "rfu/methods/gravity.h"
#include "rfu/methods/heading.h"
#include "rfu/methods/joint_axis.h"
#include "rfu/methods/linear.h"
#include "rfu/methods/multi_vector.h"
#include "rfu/methods/none.h"
#include "rfu/methods/static.h"
#include "rfu/methods/yi2021.h"
#include "rfu/rfu_params.h"

namespace rfu {

const std::vector<RfuMethodInfo>& RfuMethods() {
  static const std::vector<RfuMethodInfo> kMethods = [] {
    std::vector<RfuMethodInfo> v;
    v.push_back(NoneMethodInfo());
    v.push_back(StaticMethodInfo());
    v.push_back(LinearMethodInfo());
    v.push_back(JointAxisMethodInfo());
    v.push_back(GravityMethodInfo());
    v.push_back(FixedFusionMethodInfo());
    v.push_back(HeadingMethodInfo());
    v.push_back(Yi2021MethodInfo());
    v.push_back(Yi2021JcMethodInfo());
    v.push_back(MultiVectorMethodInfo());
    v.push_back(MultiVectorSmoothMethodInfo());
    return v;
  }();
  return kMethods;
}

const RfuMethodInfo& FindRfuMethod(std::string_view name) {
  for (const RfuMethodInfo& m : RfuMethods()) {
    if (m.name == name) return m;
  }
  std::string known;
  for (const RfuMethodInfo& m : RfuMethods()) known += (known.empty() ? "" : ", ") + m.name;
  throw std::invalid_argument("unknown RFU method '" + std::string(name) + "' (known: " + known +
                              ")");
}

std::string_view ToString(RfuStatus s) {
  switch (s) {
    case RfuStatus::kOk:
      return "ok";
    case RfuStatus::kNoCalibration:
      return "no_calibration";
    case RfuStatus::kOneCalibration:
      return "one_calibration";
    case RfuStatus::kDegenerate:
      return "degenerate";
    case RfuStatus::kNoMagnetometer:
      return "no_magnetometer";
  }
  return "unknown";
}

double RfuMethod::weight() const { return std::numeric_limits<double>::quiet_NaN(); }

void RfuParams::Validate() const {
  joint_axis.Validate();
  gravity.Validate();
  fixed_fusion.Validate();
  heading.Validate();
  yi.Validate();
  multi_vector.Validate();
}

namespace methods {

void RequirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) +
                                ": must be > 0");
}

void RequireIn(const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream range;
    range << "[" << lo << ", " << hi << "]";
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) +
                                ": must be in " + range.str());
  }
}

}  // namespace methods
}  // namespace rfu
