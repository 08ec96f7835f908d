#include "rfu/madgwick_filter.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rfu {

void MadgwickParams::Validate() const { RequireFiniteNonNegative("MadgwickParams", "beta", beta); }

Eigen::Matrix<double, 3, 4> RotateInverseJacobian(const Quat& q, const Vec3& v) {
  // R^T v = (w^2 - u.u) v + 2 u (u.v) - 2 w (u x v), u = (x, y, z).
  const double w = q.w();
  const Vec3 u = q.vec();
  Eigen::Matrix<double, 3, 4> J;
  J.col(0) = 2.0 * w * v - 2.0 * u.cross(v);
  Mat3 skew_v;
  skew_v << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  const Mat3 Ju = -2.0 * v * u.transpose() + 2.0 * u.dot(v) * Mat3::Identity() +
                  2.0 * u * v.transpose() + 2.0 * w * skew_v;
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
    initialized_ = StartFromTriad(acc, mag_uT, &q_ES_);  // no usable gravity: wait for one
    return;
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // Predict with the gyroscope (exact for a constant rate over dt), then take the gradient step at
  // the predicted orientation: the discrete form of dq/dt = 1/2 q (x) (0, w) - beta grad/|grad|
  // without a one-sample lag between the gyro and the vector measurements.
  q_ES_ = IntegrateBodyRate(q_ES_, gyr, dt_s);
  Eigen::Vector4d qdot = Eigen::Vector4d::Zero();  // Eigen order: x, y, z, w
  Eigen::Vector4d grad_wxyz = Eigen::Vector4d::Zero();
  const double na = acc.norm();
  if (na > 1e-6 && std::isfinite(na)) {
    const Vec3 a = acc / na;
    const Vec3 g_E = Vec3::UnitZ();
    const Vec3 f = q_ES_.conjugate() * g_E - a;
    const Eigen::Matrix<double, 3, 4> J_acc = RotateInverseJacobian(q_ES_, g_E);
    Eigen::Matrix<double, 3, 4> J_mag = Eigen::Matrix<double, 3, 4>::Zero();
    grad_wxyz += J_acc.transpose() * f;
    const double nm = mag_uT.norm();
    if (nm > 1e-9 && std::isfinite(nm)) {
      const Vec3 m = mag_uT / nm;
      const Vec3 h = q_ES_ * m;
      const Vec3 b_E(0.0, h.head<2>().norm(),
                     h.z());  // corrected reference: bx, bz (not 2 bx, 2 bz)
      const Vec3 fb = q_ES_.conjugate() * b_E - m;
      J_mag = RotateInverseJacobian(q_ES_, b_E);
      grad_wxyz += J_mag.transpose() * fb;
    }
    const double gn = grad_wxyz.norm();
    if (gn > 1e-12) {
      grad_wxyz /= gn;
      // The step beta dt along the normalised gradient, but never past the minimum of the
      // linearised cost along it (gn / |J g|^2): the plain step overshoots whenever the error is
      // below beta dt, which on exact data chatters by up to 2 beta dt (0.1 deg at 100 Hz) and
      // after a long dt throws the estimate anywhere.
      const double jg2 = (J_acc * grad_wxyz).squaredNorm() + (J_mag * grad_wxyz).squaredNorm();
      const double rate = gn < params_.beta * dt_s * jg2 ? gn / (jg2 * dt_s) : params_.beta;
      // Convert w, x, y, z to Eigen's x, y, z, w coefficient order.
      const Eigen::Vector4d grad_xyzw(grad_wxyz(1), grad_wxyz(2), grad_wxyz(3), grad_wxyz(0));
      qdot -= rate * grad_xyzw;
    }
  }
  Quat q;
  q.coeffs() = q_ES_.coeffs() + qdot * dt_s;
  q_ES_ = q.normalized();
}

}  // namespace rfu
