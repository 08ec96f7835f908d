#include "rfu/mahony_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rfu {
void MahonyParams::Validate() const {
  RequireFiniteNonNegative("MahonyParams", "kp", kp);
  RequireFiniteNonNegative("MahonyParams", "k_acc", k_acc);
  RequireFiniteNonNegative("MahonyParams", "k_mag", k_mag);
  RequireFiniteNonNegative("MahonyParams", "ki", ki);
  RequireFiniteNonNegative("MahonyParams", "max_bias", max_bias);
}

MahonyFilter::MahonyFilter(MahonyParams params) : params_(params) { params_.Validate(); }

void MahonyFilter::Reset() {
  q_ES_ = Quat::Identity();
  bias_ = Vec3::Zero();
  initialized_ = false;
  mag_elapsed_s_ = 0.0;
}

void MahonyFilter::Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) {
  if (!initialized_) {
    initialized_ = StartFromTriad(acc, mag_uT, &q_ES_);  // no usable gravity: wait for one
    return;
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // Predict with the bias-corrected gyro, then correct toward this sample's measured directions (so
  // exact data leave no one-sample lag).
  q_ES_ = IntegrateBodyRate(q_ES_, gyr - bias_, dt_s);
  // A field sample stands for the time since the previous one (NaN in between: a magnetometer
  // slower than the gyroscope): its error term is weighted by that time over dt, so the heading
  // gain is the same at any rate.
  mag_elapsed_s_ += dt_s;
  const double mag_span = mag_elapsed_s_ / dt_s;
  if (mag_uT.allFinite()) mag_elapsed_s_ = 0.0;
  Vec3 e = Vec3::Zero();
  const double na = acc.norm();
  if (na > 1e-6 && std::isfinite(na)) {
    const Vec3 up_S = q_ES_.conjugate() * Vec3::UnitZ();  // predicted
    e += params_.k_acc * (acc / na).cross(up_S);
  }
  const double nm = mag_uT.norm();
  double mag_gain = 0.0;  // k_mag * mag_span where this sample's field is used, else 0
  if (nm > 1e-9 && std::isfinite(nm)) {
    const Vec3 m = mag_uT / nm;
    const Vec3 h_E = q_ES_ * m;
    const double hxy = h_E.head<2>().norm();
    if (hxy > 1e-6) {
      // Heading only: compare the measured horizontal direction with North, both projected off the
      // vertical.
      const Vec3 north_S = q_ES_.conjugate() * Vec3(0, hxy, h_E.z());
      mag_gain = params_.k_mag * mag_span;
      e += mag_gain * m.cross(north_S);
    }
  }
  // A step longer than the correction's time constant corrects at most the whole error (gain * dt
  // capped at 1): explicit Euler would overshoot by gain * dt (after an 11-day gap, by 1e6 times
  // the error).
  // The cap counts the field's gain only where this sample used it: without a field (6D, or
  // between the samples of a slower magnetometer) mag_span grows without bound, and the cap
  // would throttle the accelerometer's correction (BROAD trial 01 in 6D: 10.5 deg instead of 0.6).
  const double gain = params_.kp * std::max(params_.k_acc, mag_gain);
  const double dt_c = gain * dt_s > 1.0 ? 1.0 / gain : dt_s;
  // Integral term (sign: the bias estimate moves against the correction).
  if (params_.ki > 0.0) {
    bias_ -= params_.ki * e * dt_c;
    bias_ = bias_.cwiseMax(-params_.max_bias).cwiseMin(params_.max_bias);
  }
  q_ES_ = IntegrateBodyRate(q_ES_, params_.kp * e, dt_c);
}

}  // namespace rfu
