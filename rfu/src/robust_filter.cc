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

// One step of the second-order low-pass tau T y'' + tau y' + y = u (rfu::RobustParams: tau =
// acc_time_constant_s, the lag at low frequencies; T = acc_lowpass_s; T = tau / 2 is the
// Butterworth filter of VQF, poles (-1 +- i) / tau), solved exactly for an input u held over the
// step, so that any step is stable and a huge one lands on u. With e = y - u and v = y' the
// system is (e, v)' = A (e, v), A = [0 1; -1 / (tau T) -1 / T]; its eigenvalues are
// -s +- sqrt(s^2 - 1 / (tau T)), s = 1 / (2 T), and
//   e^(A dt) = e^(-s dt) (c I + g (A + s I)),
// with c = cos(w dt), g = sin(w dt) / w for w^2 = 1 / (tau T) - s^2 > 0 (cosh, sinh where it is
// negative); where that is stiff (T << tau) the two real modes are taken apart. T = 0: the
// first-order low-pass of time constant tau.
struct LowPass2 {
  double ee = 0.0, ev = 0.0, ve = 0.0, vv = 0.0;  // e(dt) = ee e + ev v, v(dt) = ve e + vv v
  LowPass2(double dt, double tau, double T) {
    if (!(T > 0.0)) {            // first order: v stays 0
      ee = std::exp(-dt / tau);  // 0 for a huge step
      return;
    }
    const double s = 0.5 / T, k = 1.0 / (tau * T);  // A = [0 1; -k -2s]
    // The slowest mode decays with a time constant of at most max(tau, 2 T): a step 700 times
    // longer (or time constants so short that k overflows) lands on u.
    if (!(dt < 700.0 * std::max(tau, 2.0 * T)) || !std::isfinite(k)) return;
    const double d2 = s * s - k;  // squared half-distance of the eigenvalues
    double c, g;                  // e^(A dt) = damp (c I + g (A + s I)), damp = e^(-s dt)
    if (d2 < 0.0) {
      const double w = std::sqrt(-d2);
      c = std::cos(w * dt), g = std::sin(w * dt) / w;
    } else {
      const double d = std::sqrt(d2);
      if (d * dt > 1.0) {
        // Real, well separated modes l1 = -s + d (slow, computed without cancellation) and
        // l2 = -s - d: e^(A dt) = (e^(l1 dt) (A - l2 I) - e^(l2 dt) (A - l1 I)) / (2 d).
        const double l2 = -s - d, l1 = k / l2;
        const double x1 = std::exp(l1 * dt) / (2.0 * d), x2 = std::exp(l2 * dt) / (2.0 * d);
        ee = x1 * -l2 - x2 * -l1;
        ev = x1 - x2;
        ve = (x1 - x2) * -k;
        vv = x1 * (-2.0 * s - l2) - x2 * (-2.0 * s - l1);
        return;
      }
      c = std::cosh(d * dt), g = d > 0.0 ? std::sinh(d * dt) / d : dt;
    }
    const double damp = std::exp(-s * dt);
    // A + s I = [s 1; -k -s]
    ee = damp * (c + g * s), ev = damp * g, ve = damp * -g * k, vv = damp * (c - g * s);
  }
  template <class V>  // Vec3 or Mat3: each entry its own low-pass
  void Step(const V& u, V* y, V* rate) const {
    const V e = *y - u;
    *y = u + ee * e + ev * *rate;
    *rate = ve * e + vv * *rate;
  }
};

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
  if (!(acc_norm_tolerance > 0.0)) {  // NaN included; infinity: never gated
    throw std::invalid_argument("RobustParams.acc_norm_tolerance = " +
                                std::to_string(acc_norm_tolerance) + ": must be > 0");
  }
  RequireNonNegative("acc_lowpass_s", acc_lowpass_s);
  RequirePositive("gravity", gravity);
  RequirePositive("rest_gyr_dps", rest_gyr_dps);
  RequirePositive("rest_acc", rest_acc);
  RequirePositive("rest_time_s", rest_time_s);
  RequirePositive("bias_time_constant_s", bias_time_constant_s);
  RequirePositive("mag_norm_tolerance", mag_norm_tolerance);
  RequirePositive("mag_dip_tolerance_deg", mag_dip_tolerance_deg);
  RequirePositive("mag_accept_time_s", mag_accept_time_s);
  RequireNonNegative("motion_bias_sigma_dps", motion_bias_sigma_dps);
  RequirePositive("bias_sigma_init_dps", bias_sigma_init_dps);
  RequirePositive("bias_random_walk_dps", bias_random_walk_dps);
  RequirePositive("rest_bias_sigma_dps", rest_bias_sigma_dps);
  RequirePositive("bias_vertical_forgetting", bias_vertical_forgetting);
  RequirePositive("bias_clip_dps", bias_clip_dps);
  RequireNonNegative("mag_lowpass_s", mag_lowpass_s);
  RequireNonNegative("mag_min_undisturbed_s", mag_min_undisturbed_s);
  RequireNonNegative("mag_accept_min_rate_dps", mag_accept_min_rate_dps);
  RequireNonNegative("mag_delay_max_s", mag_delay_max_s);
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
  const double s0 = DegToRad(params_.bias_sigma_init_dps);
  P_bias_ = s0 * s0 * Mat3::Identity();
}

void RobustFilter::TurnE(const Quat& q_E2E1) {
  const Mat3 R = q_E2E1.toRotationMatrix();
  acc_E_lp_ = R * acc_E_lp_;
  acc_E_lp_rate_ = R * acc_E_lp_rate_;
  if (params_.motion_bias_sigma_dps > 0.0) {
    R_ES_lp_ = R * R_ES_lp_;
    R_ES_lp_rate_ = R * R_ES_lp_rate_;
    bias_E_lp_ = R * bias_E_lp_;
    bias_E_lp_rate_ = R * bias_E_lp_rate_;
  }
}

void RobustFilter::UpdateBiasInMotion(const Vec3& w_corr_E, double dt_s) {
  // Random walk, up to the initial variance.
  const double s0 = DegToRad(params_.bias_sigma_init_dps);
  const double rw = DegToRad(params_.bias_random_walk_dps);
  const double v = rw * rw * dt_s;
  for (int i = 0; i < 3; ++i)
    P_bias_(i, i) = std::max(P_bias_(i, i), std::min(P_bias_(i, i) + v, s0 * s0));
  // Measurement noise such that the covariance settles at motion_bias_sigma_dps^2 (the steady
  // state of P -> (P + v) r / (P + v + r) is p where r = p^2 / v + p).
  const double p =
      DegToRad(params_.motion_bias_sigma_dps) * DegToRad(params_.motion_bias_sigma_dps);
  const double r = p * p / v + p;
  const double clip = DegToRad(params_.bias_clip_dps);
  // The correction undoes the drift the bias error caused, as seen through the low-pass:
  // -w_corr_E = LP(R_ES (b - b_est)), so y = -w_corr_E + LP(R_ES b_est) = LP(R_ES) b (horizontal
  // rows). The vertical row (unobservable without the field) is a zero measurement of weight
  // bias_vertical_forgetting that lets that component decay.
  for (int i = 0; i < 3; ++i) {
    const Vec3 H = R_ES_lp_.row(i).transpose();
    const double y = i < 2 ? -w_corr_E(i) + bias_E_lp_(i) : 0.0;
    const double innovation = std::clamp(y - H.dot(bias_), -clip, clip);
    const Vec3 before = bias_;
    ScalarKalmanUpdate(H, innovation, i < 2 ? r : r / params_.bias_vertical_forgetting, &bias_,
                       &P_bias_);
    // No component is taken beyond bias_clip_dps (nor further beyond, where the rest estimate put
    // it).
    bias_ = bias_.cwiseMax(before.cwiseMin(-clip)).cwiseMin(before.cwiseMax(clip));
  }
}

void RobustFilter::Reset() { *this = RobustFilter(params_); }

void RobustFilter::Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) {
  if (!initialized_) {
    if (!StartFromTriad(acc, mag_uT, &q_ES_))
      return;  // no usable gravity: wait for one (docs/filters.md, "Edge cases")
    const Vec3 m_E = q_ES_ * mag_uT;
    ref_norm_ = m_E.norm();
    ref_dip_ = DipAngle(m_E);
    cand_norm_ = norm_lp_ = norm_c_lp_ = ref_norm_;
    cand_dip_ = dip_lp_ = dip_c_lp_ = ref_dip_;
    undisturbed_time_ = params_.mag_min_undisturbed_s;
    acc_lp_ = acc;
    acc_E_lp_ = q_ES_ * acc;
    R_ES_lp_ = q_ES_.toRotationMatrix();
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
  if (at_rest()) {
    const double f = Fraction(dt_s, params_.bias_time_constant_s);
    bias_ += f * (gyr - bias_);
    // The estimate's uncertainty relaxes at the same rate toward that of a rest estimate.
    const double s_rest = DegToRad(params_.rest_bias_sigma_dps);
    P_bias_ += f * (s_rest * s_rest * Mat3::Identity() - P_bias_);
  }

  q_ES_ = IntegrateBodyRate(q_ES_, gyr - bias_, dt_s);
  // The gyro's history for the field-delay estimate; a non-finite reading starts it again.
  if (gyr.allFinite()) {
    gyr_hist_head_ = (gyr_hist_head_ + 1) % kDelaySlots;
    gyr_hist_[gyr_hist_head_] = gyr - bias_;
    gyr_hist_n_ = std::min(gyr_hist_n_ + 1, kDelaySlots);
  } else {
    gyr_hist_n_ = 0;
  }
  // A non-finite gyro reading holds the orientation over its step: the inclination correction then
  // repairs the rotation missed, over the low-pass's settling time (3 tau: the step response is
  // within 5 % of its end), and that repair is no bias. The bias in motion waits that long.
  gyr_gap_hold_s_ = gyr.allFinite() ? gyr_gap_hold_s_ - dt_s : 3.0 * params_.acc_time_constant_s;

  // Inclination (VQF's): the specific force, turned into E by the gyro's orientation, is low-passed
  // there by the second-order filter of acc_time_constant_s and acc_lowpass_s (movement
  // accelerations average out, gravity stays), and the estimate is turned so that the low-passed
  // force is vertical. E is redefined by every correction, so every average stored in E is turned
  // with it (TurnE): the averages are those of an almost-inertial frame, the gyro's.
  if (acc_ok) {
    // A sample whose |acc| is far from g (beyond acc_norm_tolerance), or free fall (|acc| ~ 0:
    // no gravity to see), is skipped: the averages hold and the gyro carries the inclination.
    const double na = acc.norm();
    const bool take =
        na > 1e-6 && std::abs(na - params_.gravity) <= params_.acc_norm_tolerance * params_.gravity;
    const LowPass2 lp(take ? dt_s : 0.0, params_.acc_time_constant_s, params_.acc_lowpass_s);
    lp.Step(Vec3(q_ES_ * acc), &acc_E_lp_, &acc_E_lp_rate_);
    Vec3 w_corr_E = Vec3::Zero();  // the correction as a rate [rad/s]
    bool corrected = false;
    if (take && acc_E_lp_.norm() > 1e-6) {
      const Quat q_c = ShortestArc(acc_E_lp_, Vec3::UnitZ());
      q_ES_ = (q_c * q_ES_).normalized();
      TurnE(q_c);
      w_corr_E = RotationVector(q_c) / dt_s;
      corrected = true;
    }
    if (params_.motion_bias_sigma_dps > 0.0) {
      // R_ES and R_ES bias_ through the same low-pass as the specific force: the model of the
      // correction sees the drift as the correction does.
      const Mat3 R_ES = q_ES_.toRotationMatrix();
      lp.Step(R_ES, &R_ES_lp_, &R_ES_lp_rate_);
      lp.Step(Vec3(R_ES * bias_), &bias_E_lp_, &bias_E_lp_rate_);
      if (corrected && !at_rest() && gyr_gap_hold_s_ <= 0.0) {
        UpdateBiasInMotion(w_corr_E, dt_s);
      }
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
  // Field delay (RobustParams::mag_delay_max_s): estimated from the field's kinematics, then the
  // field is turned by the rotation it missed, m + d (-w x m) (first order: w d is a few degrees).
  const bool delay_on = params_.mag_delay_max_s > 0.0 && gyr.allFinite();
  Vec3 mag_d_uT = mag_uT, b_d_uT = b_S_;  // the field and the field less b_S, delay-compensated
  if (delay_on && mag_uT.allFinite()) {
    const Vec3 b = hard_iron_known() ? b_S_ : Vec3::Zero();  // the part of the field that turns
    // The field's difference quotient stands for its rate only over a small rotation (0.1 rad).
    if (mag_prev_.allFinite() && mag_dt_s <= 1.5 * dt_s && !disturbed_ &&
        (gyr - bias_).norm() * mag_dt_s < 0.1 &&
        RadToDeg(gyr_lp_.norm()) >= params_.mag_accept_min_rate_dps) {
      const int n = std::min(
          gyr_hist_n_, std::min(kDelaySlots, static_cast<int>(params_.mag_delay_max_s / dt_s) + 1));
      const Vec3 dm = (mag_uT - mag_prev_) / mag_dt_s;
      const Vec3 m_mid = 0.5 * (mag_uT + mag_prev_) - b;
      const double f = Fraction(mag_dt_s, 10.0);
      double e0 = 0.0;
      for (int k = 0; k < n; ++k) {
        const Vec3& w = gyr_hist_[(gyr_hist_head_ - k + kDelaySlots) % kDelaySlots];
        const double e = (dm + w.cross(m_mid)).squaredNorm();
        if (k == 0) e0 = e;
        delay_energy_[k] += f * (e - delay_energy_[k]);
        delay_diff_sq_[k] += f * ((e - e0) * (e - e0) - delay_diff_sq_[k]);
      }
      dm_energy_ += f * (dm.squaredNorm() - dm_energy_);
      delay_weight_ += f * (1.0 - delay_weight_);
      if (delay_weight_ > 0.5 && n >= 3) {  // ~7 s of rotation: the best slot, interpolated
        int k_min = 0;
        for (int k = 1; k < n; ++k)
          if (delay_energy_[k] < delay_energy_[k_min]) k_min = k;
        // Significance: the energy difference to slot 0 against its standard error (an
        // exponential average of weight f holds (2 - f) / f samples' worth).
        const double diff = delay_energy_[0] - delay_energy_[k_min];
        const double var = std::max(0.0, delay_diff_sq_[k_min] - diff * diff);
        // Differences at the rounding level of the field's rate (exact data, a constant rate: every
        // slot alike) show no delay either.
        if (!(diff > 3.0 * std::sqrt(var * f / (2.0 - f)) + 1e-9 * dm_energy_)) k_min = 0;
        double frac = 0.0;
        if (k_min > 0 && k_min < n - 1) {
          const double a = delay_energy_[k_min - 1], c = delay_energy_[k_min + 1];
          const double curv = a - 2.0 * delay_energy_[k_min] + c;
          if (curv > 0.0) frac = std::clamp(0.5 * (a - c) / curv, -0.5, 0.5);
        }
        mag_delay_s_ = (k_min + frac) * dt_s;
      }
    }
    mag_prev_ = mag_uT;
    const Vec3 w = gyr - bias_;
    mag_d_uT = mag_uT - mag_delay_s_ * w.cross(mag_uT - b);
    b_d_uT = b_S_ + mag_delay_s_ * w.cross(mag_uT - b_S_) - mag_delay_s_ * w.cross(mag_uT - b);
  } else if (!delay_on) {
    mag_prev_ = Vec3::Constant(NAN);
  }
  const Vec3 m_raw_E = q_ES_ * mag_d_uT;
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
  const Vec3 m_c_E = q_ES_ * Vec3(mag_d_uT - b_d_uT);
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
    TurnE(q_h);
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
