#pragma once
// The gimbal deviation analysis of Yi et al. 2021, Section 3.3 (docs/cli.md, "study").
//
// IMU2's estimate is brought into IMU3's sensor frame through the known mounting and the j2 encoder
// angle, composed on the sensor side (the paper's Eq. 5 prints the factors on the wrong side):
//   q_E2S3'(t) = q_E2S2(t) * q_S2S3(theta(t)),   q_S2S3(theta) = q_S2S3_null * exp(theta/2 * j2_S3)
// where q_S2S3_null is the paper's Eq. 3 (T = R_S3S2 at the null position) and the rotation about
// j2 is its Eq. 4. Both q_E2S3' and IMU3's own q_E3S3 are decomposed intrinsic X, Y', Z'' (alpha,
// beta, gamma) and differenced: delta = (IMU2 via the joint) - (IMU3), wrapped to (-180, 180] deg.
// The rotation angle of q_E3S3* q_E2S3' (no Euler decomposition) is reported as well. With perfect
// estimates every difference is zero: the deviation is exactly the disagreement of the two IMUs'
// reference frames E2 and E3.

#include <array>
#include <string>
#include <vector>

#include "eval/stats.h"
#include "rfu/quat.h"

namespace dataset {
struct Manifest;
}  // namespace dataset

namespace eval {

struct GimbalGeometry {
  rfu::Quat q_S3S2_null =
      rfu::Quat::Identity();             // IMU2's frame in IMU3's at the null position (Eq. 3)
  rfu::Vec3 j2_S3 = rfu::Vec3::UnitY();  // the j2 axis in IMU3's frame (Eq. 4 rotates about it)
  std::string proximal_imu = "imu2";
  std::string distal_imu = "imu3";
  std::string joint = "j2";
  // From a dataset manifest's gimbal block (j2_S3 normalised); throws dataset::FormatError naming
  // the field where it has none or j2_S3 is not near unit length.
  static GimbalGeometry FromManifest(const dataset::Manifest& manifest);
  rfu::Quat q_S2S3(double theta_rad) const;
};

inline constexpr std::array<const char*, 3> kDeviationAxes = {"alpha", "beta", "gamma"};

struct DeviationSeries {
  std::vector<double> t_s;
  std::array<std::vector<double>, 3> delta_rad;  // alpha, beta, gamma differences
  std::vector<double> angle_rad;                 // rotation-angle difference
};

DeviationSeries GimbalDeviation(const std::vector<double>& t_s,
                                const std::vector<rfu::Quat>& q_E2S2,
                                const std::vector<rfu::Quat>& q_E3S3,
                                const std::vector<double>& theta_rad,
                                const GimbalGeometry& geometry);

struct TrialDeviation {
  std::string trial;
  std::array<double, 3> range_rad{};                   // max - min over the trial, per axis
  std::array<std::vector<double>, 3> subset_rmse_rad;  // [axis][subset]
  std::vector<double> subset_angle_rmse_rad;           // [subset]
  double angle_max_rad = 0.0;
};

// Splits the series into consecutive subsets of `subset_s` (only whole subsets; the sample at the
// end of the last one is included in it) and computes ranges and per-subset RMSEs.
TrialDeviation SummariseDeviation(const std::string& trial, const DeviationSeries& s,
                                  double subset_s, double duration_s);

struct DeviationStudy {
  std::vector<TrialDeviation> trials;
  int subsets = 0;
  std::array<AnovaResult, 3> anova;  // per axis, groups = subsets, obs = trials
  std::array<std::vector<PairwiseResult>, 3> posthoc;
};

DeviationStudy AnalyseSubsets(std::vector<TrialDeviation> trials);

}  // namespace eval
