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
void RequireNonNegative(const char* field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("RobustParams.") + field + " = " + std::to_string(v) +
                                ": must be finite and >= 0");
  }
}
double Fraction(double dt, double tau) { return 1.0 - std::exp(-dt / tau); }

// One scalar Kalman update of the state b with covariance P: measurement z = H . b + noise of
// variance r, `innovation` = z - H . b.
// Returns the normalised innovation square innovation^2 / (H P H' + r).
double ScalarKalmanUpdate(const Vec3& H, double innovation, double r, Vec3* b, Mat3* P) {
  const Vec3 PH = *P * H;
  const double s = H.dot(PH) + r;
  if (!(s > 0.0)) return 0.0;
  const Vec3 K = PH / s;
  *b += K * innovation;
  const Mat3 dP = K * PH.transpose();
  *P -= dP;
  const Mat3 P_sym = 0.5 * (*P + P->transpose());
  *P = P_sym;
  return innovation * innovation / s;
}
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
  RequireNonNegative("mag_lowpass_s", mag_lowpass_s);
  RequireNonNegative("mag_min_undisturbed_s", mag_min_undisturbed_s);
  RequireNonNegative("mag_accept_min_rate_dps", mag_accept_min_rate_dps);
  if (!(hard_iron_random_walk_uT >= 0.0) || !std::isfinite(hard_iron_random_walk_uT)) {
    throw std::invalid_argument(
        "RobustParams.hard_iron_random_walk_uT = " + std::to_string(hard_iron_random_walk_uT) +
        ": must be finite and >= 0 (0: no hard-iron estimation)");
  }
  RequirePositive("hard_iron_noise_uT", hard_iron_noise_uT);
  RequirePositive("hard_iron_unknown_sigma_uT", hard_iron_unknown_sigma_uT);
  RequirePositive("hard_iron_use_sigma_uT", hard_iron_use_sigma_uT);
  RequirePositive("hard_iron_change_nis", hard_iron_change_nis);
  RequirePositive("hard_iron_change_time_s", hard_iron_change_time_s);
  RequirePositive("hard_iron_min_rate_dps", hard_iron_min_rate_dps);
  RequireNonNegative("hard_iron_accept_time_s", hard_iron_accept_time_s);
}

RobustFilter::RobustFilter(RobustParams params) : params_(params) {
  params_.Validate();
  P_b_ = params_.hard_iron_unknown_sigma_uT * params_.hard_iron_unknown_sigma_uT * Mat3::Identity();
}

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
    cand_norm_ = norm_lp_ = norm_c_lp_ = ref_norm_;
    cand_dip_ = dip_lp_ = dip_c_lp_ = ref_dip_;
    undisturbed_time_ = params_.mag_min_undisturbed_s;
    acc_lp_ = acc;
    acc_E_lp_ = q_ES_ * acc;
    initialized_ = true;
    return;
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;

  // Rest detection and bias estimation. A non-finite acc skips everything it feeds (low-passes
  // included: one NaN in a low-pass would stay there for ever).
  const bool acc_ok = acc.allFinite();
  const double f_rest = Fraction(dt_s, 0.5);  // the rest filters' 0.5-s low-pass (VQF's)
  if (acc_ok) acc_lp_ += f_rest * (acc - acc_lp_);
  if (gyr.allFinite()) gyr_lp_ += f_rest * (gyr - bias_ - gyr_lp_);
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
  if (params_.hard_iron_random_walk_uT > 0.0 && mag_uT.allFinite() && ref_norm_ > 0.0 &&
      std::isfinite(ref_dip_) && RadToDeg(gyr_lp_.norm()) >= params_.hard_iron_min_rate_dps) {
    UpdateHardIron(mag_uT, mag_dt_s);
  }
  const Vec3 m_raw_E = q_ES_ * mag_uT;
  const double nm = m_raw_E.norm();
  if (!(nm > 1e-9) || !std::isfinite(nm) || !(m_raw_E.head<2>().norm() > 1e-9)) return;
  const double dip_raw = DipAngle(m_raw_E);
  if (!(ref_norm_ > 0.0) || !std::isfinite(ref_dip_)) {
    // The initialising sample had no usable field (zero or non-finite): the first usable one is the
    // reference.
    ref_norm_ = cand_norm_ = norm_lp_ = norm_c_lp_ = nm;
    ref_dip_ = cand_dip_ = dip_lp_ = dip_c_lp_ = dip_raw;
    cand_time_ = 0.0;
    undisturbed_time_ = params_.mag_min_undisturbed_s;
  }
  const double f_lp = params_.mag_lowpass_s > 0.0 ? Fraction(mag_dt_s, params_.mag_lowpass_s) : 1.0;
  norm_lp_ += f_lp * (nm - norm_lp_);
  dip_lp_ += f_lp * (dip_raw - dip_lp_);
  const double dip_tol = DegToRad(params_.mag_dip_tolerance_deg);
  auto within = [&](double n, double d, double n_ref, double d_ref) {
    return std::abs(n - n_ref) <= params_.mag_norm_tolerance * n_ref &&
           std::abs(d - d_ref) <= dip_tol;
  };
  // The raw field first; the field less the hard-iron offset only where the raw field fails the
  // test and the corrected one passes it (the offset model is used where it explains something).
  Vec3 m_E = m_raw_E;
  double n_now = norm_lp_, dip = dip_lp_;
  bool passes = within(n_now, dip, ref_norm_, ref_dip_);
  using_hard_iron_ = false;
  const Vec3 m_c_E = q_ES_ * Vec3(mag_uT - b_S_);
  const double nm_c = m_c_E.norm();
  if (hard_iron_known() && nm_c > 1e-9 && m_c_E.head<2>().norm() > 1e-9) {
    norm_c_lp_ += f_lp * (nm_c - norm_c_lp_);
    dip_c_lp_ += f_lp * (DipAngle(m_c_E) - dip_c_lp_);
    if (!passes && within(norm_c_lp_, dip_c_lp_, ref_norm_, ref_dip_)) {
      m_E = m_c_E, n_now = norm_c_lp_, dip = dip_c_lp_, passes = true;
      using_hard_iron_ = true;
    }
  } else {
    norm_c_lp_ = norm_lp_, dip_c_lp_ = dip_lp_;
  }
  undisturbed_time_ = passes ? undisturbed_time_ + mag_dt_s : 0.0;
  disturbed_ = !passes || undisturbed_time_ < params_.mag_min_undisturbed_s;
  const bool turning = RadToDeg(gyr_lp_.norm()) >= params_.mag_accept_min_rate_dps;
  double heading_fraction = 0.0;
  if (!disturbed_) {
    heading_fraction = Fraction(mag_dt_s, params_.mag_time_constant_s);
    cand_norm_ = n_now, cand_dip_ = dip, cand_time_ = 0.0;
  } else if (within(n_now, dip, cand_norm_, cand_dip_)) {
    if (turning) cand_time_ += mag_dt_s;
    cand_norm_ += Fraction(mag_dt_s, 1.0) * (n_now - cand_norm_);
    cand_dip_ += Fraction(mag_dt_s, 1.0) * (dip - cand_dip_);
    if (cand_time_ >= params_.mag_accept_time_s) {  // a new, steady field: the new reference
      ref_norm_ = cand_norm_, ref_dip_ = cand_dip_, cand_time_ = 0.0;
      undisturbed_time_ = params_.mag_min_undisturbed_s;
      disturbed_ = false;
    }
  } else {
    cand_norm_ = n_now, cand_dip_ = dip, cand_time_ = 0.0;
  }
  if (heading_fraction > 0.0) {
    const double heading_error = std::atan2(m_E.x(), m_E.y());
    const Quat q_h = QuatFromAxisAngle(Vec3::UnitZ(), heading_fraction * heading_error);
    q_ES_ = (q_h * q_ES_).normalized();
    acc_E_lp_ = q_h * acc_E_lp_;  // the stored average is in E, which the correction just turned
  }
}

void RobustFilter::UpdateHardIron(const Vec3& mag_uT, double mag_dt_s) {
  const double rw = params_.hard_iron_random_walk_uT;
  P_b_ += (rw * rw * std::min(mag_dt_s, 1e6)) * Mat3::Identity();
  const double r = params_.hard_iron_noise_uT * params_.hard_iron_noise_uT;
  // Vertical component: z = mag . up_S - v_ref = b . up_S + noise, with v_ref = -|m| sin(dip).
  const Vec3 up_S = q_ES_.conjugate() * Vec3::UnitZ();
  const double v_ref = -ref_norm_ * std::sin(ref_dip_);
  double nis = ScalarKalmanUpdate(up_S, (mag_uT - b_S_).dot(up_S) - v_ref, r, &b_S_, &P_b_);
  // Norm: |mag - b| = |m|, linearised at the current b (d|mag - b|/db = -(mag - b)/|mag - b|).
  const Vec3 d = mag_uT - b_S_;
  const double nd = d.norm();
  if (nd > 1e-9) nis += ScalarKalmanUpdate(-d / nd, ref_norm_ - nd, r, &b_S_, &P_b_);
  nis_lp_ += Fraction(mag_dt_s, params_.hard_iron_change_time_s) * (nis - nis_lp_);
  if (nis_lp_ > params_.hard_iron_change_nis) {  // b_S changed: start again from "unknown"
    const double s = params_.hard_iron_unknown_sigma_uT;
    P_b_ = s * s * Mat3::Identity();
    nis_lp_ = 0.0;
    b_consistent_s_ = 0.0;
  } else {
    b_consistent_s_ += mag_dt_s;
  }
}

bool RobustFilter::hard_iron_known() const {
  const double s = params_.hard_iron_use_sigma_uT;
  return params_.hard_iron_random_walk_uT > 0.0 && P_b_.diagonal().maxCoeff() < s * s &&
         b_consistent_s_ >= params_.hard_iron_accept_time_s;
}

}  // namespace rfu
