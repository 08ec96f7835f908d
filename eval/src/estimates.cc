#include "eval/estimates.h"

namespace eval {

const char* ToString(MethodStatus status) {
  switch (status) {
    case MethodStatus::kOk:
      return "ok";
    case MethodStatus::kNoCalibration:
      return "no_calibration";
    case MethodStatus::kOneCalibration:
      return "one_calibration";
    case MethodStatus::kDegenerate:
      return "degenerate";
    case MethodStatus::kNoMagnetometer:
      return "no_magnetometer";
    case MethodStatus::kNotHinge:
      return "not_hinge";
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

const OrientationEstimate* TrialEstimates::Orientation(const std::string& imu) const {
  for (const auto& o : orientations) {
    if (o.imu == imu) return &o;
  }
  return nullptr;
}

}  // namespace eval
