#include "rfu/complementary_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rfu/units.h"

namespace rfu {
namespace {

void RequirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("ComplementaryParams.") + field + " = " +
                                std::to_string(value) + ": must be finite and > 0");
  }
}

// The field references (norm, dip) from a field in E: the parameters where given, else this
// field's.
void FieldReferences(const ComplementaryParams& p, const Vec3& m_E, double* norm_uT,
                     double* dip_rad) {
  *norm_uT = std::isnan(p.mag_ref_norm_uT) ? m_E.norm() : p.mag_ref_norm_uT;
  *dip_rad = std::isnan(p.mag_ref_dip_deg) ? DipAngle(m_E) : DegToRad(p.mag_ref_dip_deg);
}

// 1 at deviation 0, falling linearly to 0 at `tolerance`.
double Ramp(double deviation, double tolerance) {
  return std::clamp(1.0 - std::abs(deviation) / tolerance, 0.0, 1.0);
}

}  // namespace

void ComplementaryParams::Validate() const {
  RequirePositive("acc_time_constant_s", acc_time_constant_s);
  RequirePositive("mag_time_constant_s", mag_time_constant_s);
  RequirePositive("acc_norm_tolerance", acc_norm_tolerance);
  RequirePositive("mag_norm_tolerance", mag_norm_tolerance);
  RequirePositive("mag_dip_tolerance_deg", mag_dip_tolerance_deg);
  RequirePositive("gravity", gravity);
  if (!std::isnan(mag_ref_norm_uT)) RequirePositive("mag_ref_norm_uT", mag_ref_norm_uT);
  if (!std::isnan(mag_ref_dip_deg) && !(std::abs(mag_ref_dip_deg) <= 90.0)) {
    throw std::invalid_argument("ComplementaryParams.mag_ref_dip_deg = " +
                                std::to_string(mag_ref_dip_deg) + ": must be within [-90, 90]");
  }
}

double DipAngle(const Vec3& m_E) { return std::atan2(-m_E.z(), m_E.head<2>().norm()); }

ComplementaryFilter::ComplementaryFilter(ComplementaryParams params) : params_(params) {
  params_.Validate();
}

void ComplementaryFilter::Reset() {
  q_ES_ = Quat::Identity();
  initialized_ = false;
  last_acc_weight_ = 0.0;
  last_mag_weight_ = 0.0;
  mag_elapsed_s_ = 0.0;
}

void ComplementaryFilter::Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT,
                                 double dt_s) {
  if (!initialized_) {
    if (!StartFromTriad(acc, mag_uT, &q_ES_))
      return;  // no usable gravity: wait for one (docs/filters.md, "Edge cases")
    FieldReferences(params_, q_ES_ * mag_uT, &mag_ref_norm_uT_, &mag_ref_dip_rad_);
    initialized_ = true;
    return;
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;  // a repeated timestamp: nothing to integrate

  q_ES_ = IntegrateBodyRate(q_ES_, gyr, dt_s);

  // 1. Inclination: turn the estimated up direction toward the measured specific force.
  const double na = acc.norm();
  last_acc_weight_ = 0.0;
  if (na > 1e-6) {
    const double w = Ramp((na - params_.gravity) / params_.gravity, params_.acc_norm_tolerance);
    const double fraction = w * (1.0 - std::exp(-dt_s / params_.acc_time_constant_s));
    if (fraction > 0.0) {
      const Vec3 a_E = q_ES_ * acc;
      const Quat q_err = ShortestArc(a_E, Vec3::UnitZ());  // takes a_E onto +z_E
      q_ES_ = (Quat::Identity().slerp(fraction, q_err) * q_ES_).normalized();
    }
    last_acc_weight_ = w;
  }

  // 2. Heading: rotate about E's vertical so that the horizontal field points North (+y_E). The
  // correction spans the time since the previous field sample (a magnetometer slower than the
  // gyroscope gives NaN in between), so the heading time constant is the same at any magnetometer
  // rate.
  mag_elapsed_s_ += dt_s;
  const double mag_dt_s = mag_elapsed_s_;
  if (mag_uT.allFinite()) mag_elapsed_s_ = 0.0;
  const Vec3 m_E = q_ES_ * mag_uT;
  const double nm = m_E.norm();
  last_mag_weight_ = 0.0;
  const bool field_usable = nm > 1e-9 && std::isfinite(nm);
  if (field_usable && !(mag_ref_norm_uT_ > 0.0 && std::isfinite(mag_ref_dip_rad_))) {
    // The initialising sample had no usable field (zero or non-finite): the first usable one sets
    // the references.
    FieldReferences(params_, m_E, &mag_ref_norm_uT_, &mag_ref_dip_rad_);
  }
  if (field_usable && m_E.head<2>().norm() > 1e-9 && mag_ref_norm_uT_ > 0.0) {
    const double w =
        Ramp((nm - mag_ref_norm_uT_) / mag_ref_norm_uT_, params_.mag_norm_tolerance) *
        Ramp(DipAngle(m_E) - mag_ref_dip_rad_, DegToRad(params_.mag_dip_tolerance_deg));
    const double fraction = w * (1.0 - std::exp(-mag_dt_s / params_.mag_time_constant_s));
    if (fraction > 0.0) {
      const double heading_error = std::atan2(m_E.x(), m_E.y());  // +: field is East of North
      q_ES_ = (QuatFromAxisAngle(Vec3::UnitZ(), fraction * heading_error) * q_ES_).normalized();
    }
    last_mag_weight_ = w;
  }
}

}  // namespace rfu
