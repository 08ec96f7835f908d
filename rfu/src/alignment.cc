#include "rfu/alignment.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace rfu {

AlignmentResult AlignSegment(const std::vector<Vec3>& acc_static,
                             const std::vector<Vec3>& gyr_functional, const Vec3& z_hint,
                             double min_rms_rate) {
  AlignmentResult out;
  Vec3 mean = Vec3::Zero();
  std::size_t n = 0;
  for (const auto& a : acc_static) {
    if (!a.allFinite()) continue;
    mean += a;
    ++n;
  }
  if (n == 0 || !(mean.norm() > 1e-6 * static_cast<double>(n))) return out;
  const Vec3 y = mean.normalized();
  Mat3 scatter = Mat3::Zero();
  std::size_t finite = 0;
  for (const auto& w : gyr_functional) {
    if (!w.allFinite()) continue;
    scatter += w * w.transpose();
    ++finite;
  }
  const double energy = scatter.trace();
  const double samples = static_cast<double>(std::max<std::size_t>(1, finite));
  if (!(energy > 1e-12) || !(std::sqrt(energy / samples) >= min_rms_rate)) {
    out.status = AlignmentStatus::kNoMotion;
    return out;
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter);
  Vec3 z = eig.eigenvectors().col(2);
  out.axis_share = eig.eigenvalues()(2) / energy;
  if (z.dot(z_hint) < 0) z = -z;
  const Vec3 x_raw = y.cross(z);
  out.y_z_angle_rad =
      std::atan2(x_raw.norm(), std::abs(y.dot(z)));  // acos(|y.z|) loses all below 2e-8 rad
  if (!(x_raw.norm() > 1e-3)) {                      // within ~0.06 deg of parallel
    out.status = AlignmentStatus::kDegenerate;
    return out;
  }
  const Vec3 x = x_raw.normalized();
  const Vec3 z_orth = x.cross(y);
  Mat3 R_SB;  // columns: the segment's axes in the sensor frame
  R_SB.col(0) = x;
  R_SB.col(1) = y;
  R_SB.col(2) = z_orth;
  out.q_SB = QuatFromMatrix(R_SB);
  out.status = AlignmentStatus::kOk;
  return out;
}

JointAngles JointAnglesFromEstimates(Joint joint, const Quat& q_EpSp, const Quat& q_SpBp,
                                     const Quat& q_EpEd, const Quat& q_EdSd, const Quat& q_SdBd) {
  const Quat q_EpBp = q_EpSp * q_SpBp;
  const Quat q_EdBd = q_EdSd * q_SdBd;
  const Quat q_BpBd = q_EpBp.conjugate() * q_EpEd * q_EdBd;
  return JointAnglesFromQuat(joint, q_BpBd.normalized());
}

}  // namespace rfu
