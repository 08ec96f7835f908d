#include "rfu/madgwick_filter.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rfu {

void MadgwickParams::Validate() const {
  if (!(beta >= 0.0) || !std::isfinite(beta)) {
    throw std::invalid_argument("MadgwickParams.beta = " + std::to_string(beta) + ": must be finite and >= 0");
  }
}

Eigen::Matrix<double, 3, 4> RotateInverseJacobian(const Quat& q, const Vec3& v) {
  // R^T v = (w^2 - u.u) v + 2 u (u.v) - 2 w (u x v), u = (x, y, z).
  const double w = q.w();
  const Vec3 u = q.vec();
  Eigen::Matrix<double, 3, 4> J;
  J.col(0) = 2.0 * w * v - 2.0 * u.cross(v);
  Mat3 skew_v;
  skew_v << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  const Mat3 Ju = -2.0 * v * u.transpose() + 2.0 * u.dot(v) * Mat3::Identity() + 2.0 * u * v.transpose() +
                  2.0 * w * skew_v;
  J.rightCols<3>() = Ju;
  return J;
}

MadgwickFilter::MadgwickFilter(MadgwickParams params) : params_(params) { params_.Validate(); }

void MadgwickFilter::Reset() {
  q_ES_ = Quat::Identity();
  initialized_ = false;
}

void MadgwickFilter::Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) {
  if (!initialized_) {
    q_ES_ = TriadInit(acc, mag_uT);
    initialized_ = true;
    return;
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // Predict with the gyroscope (exact for a constant rate over dt), then take the gradient step at the
  // predicted orientation: the discrete form of dq/dt = 1/2 q (x) (0, w) - beta grad/|grad| without a
  // one-sample lag between the gyro and the vector measurements.
  q_ES_ = IntegrateBodyRate(q_ES_, gyr, dt_s);
  Eigen::Vector4d qdot = Eigen::Vector4d::Zero();  // Eigen order: x, y, z, w
  Eigen::Vector4d grad_wxyz = Eigen::Vector4d::Zero();
  const double na = acc.norm();
  if (na > 1e-6) {
    const Vec3 a = acc / na;
    const Vec3 g_E = Vec3::UnitZ();
    const Vec3 f = q_ES_.conjugate() * g_E - a;
    grad_wxyz += RotateInverseJacobian(q_ES_, g_E).transpose() * f;
    const double nm = mag_uT.norm();
    if (nm > 1e-9) {
      const Vec3 m = mag_uT / nm;
      const Vec3 h = q_ES_ * m;
      const Vec3 b_E(0.0, h.head<2>().norm(), h.z());  // corrected reference: bx, bz (not 2 bx, 2 bz)
      const Vec3 fb = q_ES_.conjugate() * b_E - m;
      grad_wxyz += RotateInverseJacobian(q_ES_, b_E).transpose() * fb;
    }
    const double gn = grad_wxyz.norm();
    if (gn > 1e-12) {
      grad_wxyz /= gn;
      // Convert w, x, y, z to Eigen's x, y, z, w coefficient order.
      const Eigen::Vector4d grad_xyzw(grad_wxyz(1), grad_wxyz(2), grad_wxyz(3), grad_wxyz(0));
      qdot -= params_.beta * grad_xyzw;
    }
  }
  Quat q;
  q.coeffs() = q_ES_.coeffs() + qdot * dt_s;
  q_ES_ = q.normalized();
}

}  // namespace rfu
