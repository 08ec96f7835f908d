#include "eval/estimates.h"

#include <algorithm>

namespace eval {

std::string MethodEstimate::StatusName() const {
  return run() ? std::string(rfu::ToString(status)) : not_run;
}

const std::string* EstimatesPair::SkipStatus(const std::string& method) const {
  for (const Skip& k : skipped) {
    if (k.method == method) return &k.status;
  }
  return nullptr;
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
