#include "rfu/robust_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rfu/complementary_filter.h"
#include "rfu/units.h"

namespace rfu {
namespace {
void RequirePositive(const char* field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("RobustParams.") + field + " = " + std::to_string(v) +
                                ": must be finite and > 0");
  }
}
double Fraction(double dt, double tau) { return 1.0 - std::exp(-dt / tau); }
}  // namespace

void RobustParams::Validate() const {
  RequirePositive("acc_time_constant_s", acc_time_constant_s);
  RequirePositive("mag_time_constant_s", mag_time_constant_s);
  RequirePositive("acc_norm_tolerance", acc_norm_tolerance);
  RequirePositive("gravity", gravity);
  RequirePositive("rest_gyr_dps", rest_gyr_dps);
  RequirePositive("rest_acc", rest_acc);
  RequirePositive("rest_time_s", rest_time_s);
  RequirePositive("bias_time_constant_s", bias_time_constant_s);
  RequirePositive("mag_norm_tolerance", mag_norm_tolerance);
  RequirePositive("mag_dip_tolerance_deg", mag_dip_tolerance_deg);
  RequirePositive("mag_accept_time_s", mag_accept_time_s);
}

RobustFilter::RobustFilter(RobustParams params) : params_(params) { params_.Validate(); }

void RobustFilter::Reset() { *this = RobustFilter(params_); }

void RobustFilter::Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) {
  if (!initialized_) {
    TriadStatus triad = TriadStatus::kOk;
    q_ES_ = TriadInit(acc, mag_uT, &triad);
    if (triad == TriadStatus::kNoGravity)
      return;  // no usable gravity: wait for one (docs/filters.md, "Edge cases")
    const Vec3 m_E = q_ES_ * mag_uT;
    ref_norm_ = m_E.norm();
    ref_dip_ = DipAngle(m_E);
    cand_norm_ = ref_norm_;
    cand_dip_ = ref_dip_;
    acc_lp_ = acc;
    acc_E_lp_ = q_ES_ * acc;
    initialized_ = true;
    return;
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;

  // Rest detection and bias estimation. A non-finite acc skips everything it feeds (low-passes
  // included: one NaN in a low-pass would stay there for ever).
  const bool acc_ok = acc.allFinite();
  if (acc_ok) acc_lp_ += Fraction(dt_s, 0.5) * (acc - acc_lp_);
  const bool still = acc_ok && RadToDeg((gyr - bias_).norm()) < params_.rest_gyr_dps &&
                     (acc - acc_lp_).norm() < params_.rest_acc;
  rest_time_ = still ? rest_time_ + dt_s : 0.0;
  if (at_rest()) bias_ += Fraction(dt_s, params_.bias_time_constant_s) * (gyr - bias_);

  q_ES_ = IntegrateBodyRate(q_ES_, gyr - bias_, dt_s);

  // Inclination: toward the (optionally low-passed, in E) specific force. Low-passing in the
  // reference frame averages movement accelerations out while gravity stays (VQF's idea, first
  // order here).
  const double na = acc.norm();
  const Vec3 a_E = q_ES_ * acc;
  if (acc_ok) {
    acc_E_lp_ = params_.acc_lowpass_s > 0.0
                    ? acc_E_lp_ + Fraction(dt_s, params_.acc_lowpass_s) * (a_E - acc_E_lp_)
                    : a_E;
  }
  if (acc_ok && na > 1e-6 && acc_E_lp_.norm() > 1e-6) {
    const double w = std::clamp(
        1.0 - std::abs(na - params_.gravity) / (params_.acc_norm_tolerance * params_.gravity), 0.0,
        1.0);
    const double f = w * Fraction(dt_s, params_.acc_time_constant_s);
    if (f > 0.0) {
      const Quat q_c = Quat::Identity().slerp(f, ShortestArc(acc_E_lp_, Vec3::UnitZ()));
      q_ES_ = (q_c * q_ES_).normalized();
      acc_E_lp_ = q_c * acc_E_lp_;  // the stored average is in E, which the correction just turned
    }
  }

  // Magnetic disturbance rejection and heading, each over the time since the previous field sample
  // (NaN between the samples of a magnetometer slower than the gyroscope): the same time constants
  // at any magnetometer rate.
  mag_elapsed_s_ += dt_s;
  const double mag_dt_s = mag_elapsed_s_;
  if (mag_uT.allFinite()) mag_elapsed_s_ = 0.0;
  const Vec3 m_E = q_ES_ * mag_uT;
  const double nm = m_E.norm();
  if (!(nm > 1e-9) || !std::isfinite(nm) || !(m_E.head<2>().norm() > 1e-9)) return;
  const double dip = DipAngle(m_E);
  if (!(ref_norm_ > 0.0) || !std::isfinite(ref_dip_)) {
    // The initialising sample had no usable field (zero or non-finite): the first usable one is the
    // reference.
    ref_norm_ = cand_norm_ = nm, ref_dip_ = cand_dip_ = dip, cand_time_ = 0.0;
  }
  const double dip_tol = DegToRad(params_.mag_dip_tolerance_deg);
  auto within = [&](double n_ref, double d_ref) {
    return std::abs(nm - n_ref) <= params_.mag_norm_tolerance * n_ref &&
           std::abs(dip - d_ref) <= dip_tol;
  };
  disturbed_ = !within(ref_norm_, ref_dip_);
  double heading_fraction = 0.0;
  if (!disturbed_) {
    heading_fraction = Fraction(mag_dt_s, params_.mag_time_constant_s);
    cand_norm_ = nm, cand_dip_ = dip, cand_time_ = 0.0;
  } else if (within(cand_norm_, cand_dip_)) {
    cand_time_ += mag_dt_s;
    cand_norm_ += Fraction(mag_dt_s, 1.0) * (nm - cand_norm_);
    cand_dip_ += Fraction(mag_dt_s, 1.0) * (dip - cand_dip_);
    if (cand_time_ >=
        params_.mag_accept_time_s) {  // a new, steady field: accept it as the reference
      ref_norm_ = cand_norm_, ref_dip_ = cand_dip_, cand_time_ = 0.0;
      disturbed_ = false;
    }
  } else {
    cand_norm_ = nm, cand_dip_ = dip, cand_time_ = 0.0;
  }
  if (heading_fraction > 0.0) {
    const double heading_error = std::atan2(m_E.x(), m_E.y());
    const Quat q_h = QuatFromAxisAngle(Vec3::UnitZ(), heading_fraction * heading_error);
    q_ES_ = (q_h * q_ES_).normalized();
    acc_E_lp_ = q_h * acc_E_lp_;  // the stored average is in E, which the correction just turned
  }
}

}  // namespace rfu
