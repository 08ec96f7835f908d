#include "eval/estimates.h"

namespace eval {

const char* ToString(MethodStatus status) {
  if (status == MethodStatus::kNotHinge) return "not_hinge";
  // The others are rfu's statuses (MethodStatusOf), named by rfu::ToString (views of literals).
  for (const rfu::RfuStatus s :
       {rfu::RfuStatus::kOk, rfu::RfuStatus::kNoCalibration, rfu::RfuStatus::kOneCalibration,
        rfu::RfuStatus::kDegenerate, rfu::RfuStatus::kNoMagnetometer}) {
    if (MethodStatusOf(s) == status) return rfu::ToString(s).data();
  }
  return "unknown";
}

MethodStatus MethodStatusOf(rfu::RfuStatus status) {
  switch (status) {
    case rfu::RfuStatus::kOk:
      return MethodStatus::kOk;
    case rfu::RfuStatus::kNoCalibration:
      return MethodStatus::kNoCalibration;
    case rfu::RfuStatus::kOneCalibration:
      return MethodStatus::kOneCalibration;
    case rfu::RfuStatus::kDegenerate:
      return MethodStatus::kDegenerate;
    case rfu::RfuStatus::kNoMagnetometer:
      return MethodStatus::kNoMagnetometer;
  }
  return MethodStatus::kOk;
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
