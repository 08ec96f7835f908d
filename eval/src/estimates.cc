#include "eval/estimates.h"

#include <algorithm>

namespace eval {

std::string MethodEstimate::StatusName() const {
  return not_hinge ? kNotHingeStatus : std::string(rfu::ToString(status));
}

bool EstimatesPair::Skipped(const std::string& method) const {
  return std::find(skipped.begin(), skipped.end(), method) != skipped.end();
}

rfu::Quat AsWritten(const rfu::Quat& q) {
  return rfu::QuatFromWxyz(rfu::QuatToWxyz(rfu::Canonical(q)));
}

const OrientationEstimate* TrialEstimates::Orientation(const std::string& imu) const {
  for (const auto& o : orientations) {
    if (o.imu == imu) return &o;
  }
  return nullptr;
}

}  // namespace eval
