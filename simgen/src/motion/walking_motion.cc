#include "simgen/motion/walking_motion.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "dataset/dataset.h"
#include "motion/walking_internal.h"
#include "rfu/units.h"
#include "simgen/core/error.h"
#include "simgen/core/rng.h"
#include "simgen/motion/gait_cycle.h"
#include "simgen/motion/mot_file.h"

namespace simgen {
using rfu::DegToRad;
using walking_internal::Dof;
using walking_internal::kAnkleFlexion;
using walking_internal::kHipAdduction;
using walking_internal::kHipFlexion;
using walking_internal::kHipRotation;
using walking_internal::kKneeAdduction;
using walking_internal::kKneeFlexion;
using walking_internal::kKneeRotation;
using walking_internal::kNominalHeight;
using walking_internal::kNumDofs;
using walking_internal::kPelvisTx;
using walking_internal::kPelvisTy;
using walking_internal::kPelvisTz;

namespace {

// Ankle inversion and rotation during gait: no source data in the fitted set, so small assumed
// first-harmonic curves (a few degrees, inversion peaking in swing), documented in docs/walking.md.
const GaitCurve kAnkleAdduction{"ankle_adduction", {0.0, 2.0, -2.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}};
const GaitCurve kAnkleRotation{"ankle_rotation", {0.0, 1.5, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}};

// Smoothstep-quintic ramp and its integral, for the activity envelopes.
struct Ramp {
  double s, ds, dds, integral;  // integral of s over [0, u] in units of u
};
Ramp Smoother(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return {u * u * u * (u * (6 * u - 15) + 10), 30 * u * u * (u - 1) * (u - 1),
          60 * u * (2 * u * u - 3 * u + 1), u * u * u * u * (u * (u - 3) + 2.5)};
}

// A 0 -> 1 -> 0 envelope over [a, b] with ramps of r at both ends; value, derivatives and integral
// from a.
struct Envelope {
  double a, b, r;
  void Eval(double t, double* e, double* de, double* dde, double* integral) const {
    *e = *de = *dde = 0.0;
    *integral = 0.0;
    if (t <= a) return;
    if (t < a + r) {
      const Ramp k = Smoother((t - a) / r);
      *e = k.s, *de = k.ds / r, *dde = k.dds / (r * r), *integral = r * k.integral;
      return;
    }
    const double up = r * 0.5;
    if (t < b - r) {
      *e = 1.0, *integral = up + (t - a - r);
      return;
    }
    const double flat = up + (b - r - a - r);
    if (t < b) {
      const double u = (t - (b - r)) / r;
      const Ramp k = Smoother(u);
      *e = 1 - k.s, *de = -k.ds / r, *dde = -k.dds / (r * r),
      *integral = flat + r * (u - k.integral);
      return;
    }
    *integral = flat + r * 0.5;
  }
};

// Sum of w_i sin(omega_i t + psi_i), by angle addition from a grid (generator version 2). With
// t = T + r and T = k / 16 s the grid point below t:
//   sin(omega t + psi) = sin(omega T + psi) cos(omega r) + cos(omega T + psi) sin(omega r).
// The grid point's sines and cosines come from the C library (computed when t enters its cell, held
// for the cell); those of omega r, at most 2 pi f_hi / 16 = 0.118 rad, from their Taylor series to
// the 9th and 10th power (truncation below 2e-18). A value is a function of t alone, whichever
// instants came before; the cell's cache makes an object serve one thread at a time (one
// WalkingMotion per recording).
struct Sines {
  // A power of 2: k kCellS is exact, and so is t - k kCellS for t >= 0 (Sterbenz) and k <= -2;
  // for t in (-1/16, 0) it rounds (by at most 2^-57 s), deterministically.
  static constexpr double kCellS = 1.0 / 16;
  static constexpr double kMaxArgInCell = 0.12;  // [rad] the Taylor series' range
  std::vector<std::array<double, 4>> terms;      // w, omega, psi, cos(psi)
  struct Cell {
    double k = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> sin_at, cos_at;  // of omega_i k kCellS + psi_i
  };
  mutable Cell cell;
  static Sines Draw(Rng& rng, int n, double f_lo_hz, double f_hi_hz) {
    if (2 * rfu::kPi * f_hi_hz * kCellS > kMaxArgInCell)
      throw std::logic_error("Sines: frequency above the angle addition's range");
    Sines s;
    double sum2 = 0;
    for (int i = 0; i < n; ++i) {
      const double w = rng.Uniform(0.5, 1.0);
      const double om =
          2 * rfu::kPi * rng.Uniform(f_lo_hz, f_hi_hz);  // sequenced: frequency, then phase
      const double ps = rng.Uniform(0, 2 * rfu::kPi);
      s.terms.push_back({w, om, ps, std::cos(ps)});
      sum2 += w * w;
    }
    for (auto& t : s.terms) t[0] *= std::sqrt(2.0 / sum2);  // RMS 1
    return s;
  }
  // kRates: dv and ddv too.
  template <bool kRates = true>
  void Eval(double t, double* v, double* dv, double* ddv, double* integral_from0) const {
    *v = *dv = *ddv = *integral_from0 = 0;
    const double k = std::floor(t / kCellS);
    if (!(k == cell.k)) {
      cell.k = k;
      cell.sin_at.resize(terms.size());
      cell.cos_at.resize(terms.size());
      for (std::size_t i = 0; i < terms.size(); ++i) {
        const double arg = terms[i][1] * (k * kCellS) + terms[i][2];
        cell.sin_at[i] = std::sin(arg);
        cell.cos_at[i] = std::cos(arg);
      }
    }
    const double r = t - k * kCellS;
    for (std::size_t i = 0; i < terms.size(); ++i) {
      const auto& [w, om, ps, cos_ps] = terms[i];
      const double x = om * r, x2 = x * x;
      const double sx =
          x * (1 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880)))));
      const double cx =
          1 + x2 * (-0.5 + x2 * (1.0 / 24 +
                                 x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800)))));
      const double sn = cell.sin_at[i] * cx + cell.cos_at[i] * sx;
      const double cs = cell.cos_at[i] * cx - cell.sin_at[i] * sx;
      *v += w * sn;
      if constexpr (kRates) {
        *dv += w * om * cs;
        *ddv -= w * om * om * sn;
      }
      *integral_from0 += w * (cos_ps - cs) / om;
    }
  }
};

}  // namespace

std::vector<std::string> JointAngleColumns() {
  std::vector<std::string> out;
  for (const char* j : {"hip", "knee", "ankle"}) {
    for (const std::string& a : dataset::kIsbAxisNames)
      out.push_back(fmt::format("{}_{}_deg", j, a));
  }
  return out;
}

KneeTranslation KneeApTranslation(const RealismParams& realism, const double* q, const double* qd,
                                  const double* qdd) {
  const double c = 1e-3 * realism.knee_ap_translation_mm / DegToRad(60.0);  // [m/rad]
  if (c == 0.0) return {};
  return {-c * q[kKneeFlexion], -c * qd[kKneeFlexion], -c * qdd[kKneeFlexion]};
}

std::vector<ProtocolPhase> WalkingProtocol(const WalkingParams& p, double walking_s,
                                           WalkingRecording recording) {
  std::vector<ProtocolPhase> out;
  double t = 0;
  auto add = [&](const char* label, double d) {
    out.push_back({label, t, t + d});
    t += d + p.transition_s;
  };
  using R = WalkingRecording;
  if (recording == R::kProtocol || recording == R::kCalibrationPre) {
    add(dataset::kPhaseStaticPre, p.static_s);
    add(dataset::kPhaseFunctionalPre, p.functional_s);
    add(dataset::kPhaseHipAbductionPre, p.hip_abduction_s);
  }
  if (recording == R::kTrial) add(dataset::kPhaseRest, p.static_s);  // the filters initialise
  if (recording == R::kProtocol || recording == R::kTrial) {
    if (p.motion_file.empty()) {
      add(dataset::kPhaseWalking, walking_s);
    } else {
      // The file exactly, between the transitions from and to standing (contiguous with it).
      const double r = p.motion_transition_s;
      out.push_back({dataset::kPhaseToMotion, t, t + r});
      out.push_back({dataset::kPhaseWalking, t + r, t + r + walking_s});
      out.push_back({dataset::kPhaseFromMotion, t + r + walking_s, t + 2 * r + walking_s});
      t += 2 * r + walking_s + p.transition_s;
    }
  }
  if (recording == R::kProtocol || recording == R::kCalibrationPost) {
    add(dataset::kPhaseStaticPost, p.static_s);
    add(dataset::kPhaseFunctionalPost, p.functional_s);
    add(dataset::kPhaseHipAbductionPost, p.hip_abduction_s);
  }
  return out;
}

const std::vector<WalkingMotColumn>& WalkingMotColumns() {
  static const std::vector<WalkingMotColumn> k = {
      {"pelvis_tilt", "pelvis_tilt", 1, false},
      {"pelvis_list", "pelvis_list", 1, false},
      {"pelvis_rotation", "pelvis_rotation", 1, false},
      {"pelvis_tx", "pelvis_tx", 1, true},
      {"pelvis_ty", "pelvis_tz", 1, true},
      {"pelvis_tz", "pelvis_ty", -1, true},
      {"hip_flexion_r", "hip_flexion", 1, false},
      {"hip_adduction_r", "hip_adduction", 1, false},
      {"hip_rotation_r", "hip_rotation", 1, false},
      {"knee_angle_r", "knee_flexion", 1, false},
      {"ankle_angle_r", "ankle_flexion", 1, false},
      {"subtalar_angle_r", "ankle_adduction", 1, false},
  };
  return k;
}

MotConventions WalkingMotConventions(const WalkingParams& p) {
  MotConventions c;
  if (p.motion_in_degrees != "auto") c.in_degrees = p.motion_in_degrees == "yes";
  c.signs = p.motion_signs;
  return c;
}

void CheckWalkingMotPlausible(const MotFile& mot, const WalkingParams& p) {
  if (p.allow_implausible == "yes") return;
  const std::string file = mot.path().string();
  const std::string escape = "; or set walking.allow_implausible: yes";
  const std::string units = mot.units().in_degrees ? "degrees" : "radians";
  const std::string units_from =
      mot.units().from == "header" ? "its header's inDegrees" : "walking.motion_in_degrees";
  // The limb's clinical angle of each checked column [deg], its plausible range and the cause of
  // a value outside it.
  struct Check {
    const char* column;
    double scale;  // clinical angle = scale * the DoF's value (the knee: flexion = -qpos)
    double lo_deg, hi_deg;
    const char* what;
  };
  static const Check kChecks[] = {
      {"knee_angle_r", -1.0, -20.0, 170.0, "knee flexion"},
      {"hip_flexion_r", 1.0, -150.0, 150.0, "hip flexion"},
      {"hip_adduction_r", 1.0, -150.0, 150.0, "hip adduction"},
      {"hip_rotation_r", 1.0, -150.0, 150.0, "hip rotation"},
      {"ankle_angle_r", 1.0, -90.0, 90.0, "ankle flexion"},
      {"subtalar_angle_r", 1.0, -90.0, 90.0, "ankle adduction"},
      {"pelvis_tilt", 1.0, -90.0, 90.0, "pelvis tilt"},
      {"pelvis_list", 1.0, -90.0, 90.0, "pelvis list"},
  };
  double largest_abs_deg = 0.0, knee_range_deg = -1.0;
  bool any = false;
  for (const Check& c : kChecks) {
    if (!mot.Has(c.column)) continue;
    const std::vector<double>& v = mot.Values(c.column);  // rad, signed
    const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
    double lo = c.scale * rfu::RadToDeg(*lo_it), hi = c.scale * rfu::RadToDeg(*hi_it);
    if (lo > hi) std::swap(lo, hi);
    lo += 0.0, hi += 0.0;  // no -0.0 in messages
    any = true;
    largest_abs_deg = std::max({largest_abs_deg, std::abs(lo), std::abs(hi)});
    if (std::string_view(c.column) == "knee_angle_r") knee_range_deg = hi - lo;
    if (lo >= c.lo_deg && hi <= c.hi_deg) continue;
    std::string cause;
    if (std::string_view(c.column) == "knee_angle_r" && lo < c.lo_deg && -hi >= c.lo_deg) {
      cause = fmt::format(
          "likely cause: the sign (the walking kind reads gait2392's knee_angle_r, negative = "
          "flexion; Rajagopal2015 and OpenCap's LaiUhlrich2022 write flexion positive): set "
          "walking.motion_signs: {{{}: {}}}",
          c.column, p.motion_signs.count(c.column) ? -p.motion_signs.at(c.column) : -1.0);
    } else if (!mot.units().in_degrees &&
               std::max(std::abs(lo), std::abs(hi)) / rfu::RadToDeg(1.0) <=
                   std::max(std::abs(c.lo_deg), std::abs(c.hi_deg))) {
      cause = fmt::format(
          "likely cause: the units (read as radians by {}; as degrees its values would be "
          "plausible): set walking.motion_in_degrees: yes",
          units_from);
    } else {
      cause =
          fmt::format("likely cause: the sign or the units (read as {} by {})", units, units_from);
    }
    throw ScenarioError(
        fmt::format("{}: column '{}': {} from {:.1f} to {:.1f} deg, outside {} to {} "
                    "deg: {}{}",
                    file, c.column, c.what, lo, hi, c.lo_deg, c.hi_deg, cause, escape));
  }
  // Radians read as degrees: every angle within +-pi "degrees" while the knee still moves.
  if (any && mot.units().in_degrees && largest_abs_deg <= rfu::kPi && knee_range_deg >= 0.5) {
    throw ScenarioError(fmt::format(
        "{}: every joint angle lies within +-{:.2f} deg while the knee moves {:.2f} deg: likely "
        "cause: the units (radians read as degrees by {}): set walking.motion_in_degrees: no{}",
        file, largest_abs_deg, knee_range_deg, units_from, escape));
  }
}

MotActivity MotionActivity(const MotFile& mot) {
  MotActivity a;
  const double T = mot.duration_s();
  if (mot.Has("pelvis_tx"))
    a.speed_m_s = (mot.Eval("pelvis_tx", T).q - mot.Eval("pelvis_tx", 0).q) / T;
  if (!mot.Has("hip_flexion_r")) return a;
  // The file resampled at 100 Hz, about its mean.
  constexpr double kStep_s = 0.01;
  std::vector<double> x;
  for (double t = 0; t <= T + 1e-12; t += kStep_s) x.push_back(mot.Eval("hip_flexion_r", t).q);
  double mean = 0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (double& v : x) v -= mean;
  auto r = [&](std::size_t lag) {
    double num = 0, den0 = 0, den1 = 0;
    for (std::size_t i = 0; i + lag < x.size(); ++i) {
      num += x[i] * x[i + lag];
      den0 += x[i] * x[i];
      den1 += x[i + lag] * x[i + lag];
    }
    return den0 > 0 && den1 > 0 ? num / std::sqrt(den0 * den1) : 0.0;
  };
  const auto lo = static_cast<std::size_t>(0.4 / kStep_s);
  const auto hi = std::min(static_cast<std::size_t>(3.0 / kStep_s),
                           static_cast<std::size_t>(T / 1.5 / kStep_s));
  for (std::size_t lag = lo + 1; lag + 1 <= hi; ++lag) {
    const double here = r(lag);
    if (here > 0.7 && here >= r(lag - 1) && here >= r(lag + 1)) {
      a.stride_hz = 1.0 / (static_cast<double>(lag) * kStep_s);
      break;
    }
  }
  return a;
}

struct WalkingMotion::Impl {
  Subject subject;
  WalkingParams params;
  std::vector<ProtocolPhase> phases;
  Envelope walk_env{0, 0, 2.0};
  bool walks = false;  // the recording has a walking phase
  std::vector<Envelope>
      calib_env;  // functional_pre, hip_abduction_pre, functional_post, hip_abduction_post
  std::vector<bool> calib_is_functional;
  Sines stride;                   // stride-frequency variation (RMS 1)
  double stride_integral0 = 0.0;  // its integral from 0 to the start of walking
  bool overground = false;
  std::array<double, kNumDofs> sign{};  // -1 for the knee (qpos = -flexion), else 1
  std::array<Sines, kNumDofs> amp_mod;  // amplitude variation per DoF (RMS 1)
  std::array<const GaitCurve*, kNumDofs> curve{};
  std::shared_ptr<MotFile> mot;
  double mot_rotation_mean = 0.0;  // mean pelvis_rotation of the file [rad]
  double mot_start_s = 0.0;        // where the walking phase (the file's first row) starts [s]
  double mot_blend_s = 0.25;       // w of the transitions' velocity term [s]
  // Realism (all zero: the rigid motion).
  RealismParams realism;
  std::vector<std::array<double, 3>> calib_extra;  // per calib_env: hip add, hip rot, knee [rad]
  struct StaticOffset {
    Envelope env;
    std::array<double, kNumDofs> offset_rad{};
  };
  std::vector<StaticOffset> static_offsets;
  std::vector<double> heel_strikes, heel_weights;

  // Stride phase and its rate during walking (the parametric gait).
  void Phase(double t, double* phi, double* dphi, double* ddphi) const {
    const double eps = 0.01 * params.stride_variability_pct;
    double v, dv, ddv, iv;
    stride.Eval(t, &v, &dv, &ddv, &iv);
    const double w = 2 * rfu::kPi * subject.stride_hz;
    *phi = w * ((t - walk_env.a) + eps * (iv - stride_integral0));
    *dphi = w * (1 + eps * v);
    *ddphi = w * eps * dv;
  }

  // Draws the realism's per-repetition values (its own stream) and finds the heel strikes.
  void InitRealism(std::uint64_t realism_seed) {
    Rng rng(realism_seed);
    const double oop = DegToRad(realism.functional_out_of_plane_deg);
    const double unlock = DegToRad(realism.knee_unlock_deg);
    for (std::size_t c = 0; c < calib_env.size(); ++c) {
      std::array<double, 3> x{};
      if (calib_is_functional[c]) {
        x[0] = rng.Uniform(-oop, oop);
        x[1] = rng.Uniform(-oop, oop);
      } else {
        x[2] = rng.Uniform(0.0, unlock);
      }
      calib_extra.push_back(x);
    }
    if (realism.posture_sd_deg > 0) {
      // Held through the static phase, reached and left in the transitions around it.
      const double r = 0.5 * params.transition_s;
      for (const auto& p : phases) {
        if (p.label != dataset::kPhaseStaticPre && p.label != dataset::kPhaseStaticPost) continue;
        StaticOffset so{{p.t_start_s - r, p.t_end_s + r, r}, {}};
        for (std::size_t d = kRootDofs; d < kNumDofs; ++d)
          so.offset_rad[d] = DegToRad(realism.posture_sd_deg) * rng.BoxMullerNormal();
        static_offsets.push_back(so);
      }
    }
    if (!mot && walks) {
      // Right heel strike: the stride phase crosses a multiple of 2 pi (phase 0 is right heel
      // strike); the phase increases monotonically, so a coarse scan then bisection finds each.
      const double a = walk_env.a, b = walk_env.b;
      auto phase = [&](double t) {
        double phi, dphi, ddphi;
        Phase(t, &phi, &dphi, &ddphi);
        return phi / (2 * rfu::kPi);
      };
      const double step = 0.05 / std::max(subject.stride_hz, 0.1);
      double t0 = a, c0 = std::floor(phase(a) + 1e-12);
      for (double t1 = a + step; t0 < b; t1 += step) {
        t1 = std::min(t1, b);
        const double c1 = std::floor(phase(t1));
        if (c1 > c0) {
          double lo = t0, hi = t1;
          for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (lo + hi);
            (phase(mid) >= c1 ? hi : lo) = mid;
          }
          double e, de, dde, ie;
          walk_env.Eval(hi, &e, &de, &dde, &ie);
          heel_strikes.push_back(hi);
          heel_weights.push_back(e);
          c0 = c1;
        }
        t0 = t1;
      }
    }
  }

  // kRates: qd and qdd too; else q alone (qd, qdd unused: the positions are the same bits, the
  // same code computes them).
  template <bool kRates>
  void EvalRealism(double t, double* q, double* qd, double* qdd) const {
    for (const auto& so : static_offsets) {
      double e, de, dde, ie;
      so.env.Eval(t, &e, &de, &dde, &ie);
      if (e == 0.0 && de == 0.0 && dde == 0.0) continue;
      for (std::size_t d = 0; d < kNumDofs; ++d) {
        q[d] += e * so.offset_rad[d];
        if constexpr (kRates) {
          qd[d] += de * so.offset_rad[d];
          qdd[d] += dde * so.offset_rad[d];
        }
      }
    }
    // The tibia's adduction and internal rotation follow the knee's flexion (qpos = -flexion).
    const double ca = realism.knee_adduction_coupling_deg / 60.0;
    const double cr = realism.knee_rotation_coupling_deg / 60.0;
    if (ca != 0.0 || cr != 0.0) {
      const double f = -q[kKneeFlexion];
      q[kKneeAdduction] += ca * f;
      q[kKneeRotation] += cr * f;
      if constexpr (kRates) {
        const double df = -qd[kKneeFlexion], ddf = -qdd[kKneeFlexion];
        qd[kKneeAdduction] += ca * df, qdd[kKneeAdduction] += ca * ddf;
        qd[kKneeRotation] += cr * df, qdd[kKneeRotation] += cr * ddf;
      }
    }
  }

  template <bool kRates>
  void Eval(double t, double* q, double* qd, double* qdd) const {
    EvalRigid<kRates>(t, q, qd, qdd);
    if (realism.Any()) EvalRealism<kRates>(t, q, qd, qdd);
  }

  template <bool kRates>
  void EvalRigid(double t, double* q, double* qd, double* qdd) const {
    for (std::size_t d = 0; d < kNumDofs; ++d) {
      q[d] = 0.0;
      if constexpr (kRates) qd[d] = qdd[d] = 0.0;
    }
    // Calibration movements (Palermo et al. 2014 functional flexion; hip ab/adduction with the knee
    // locked).
    for (std::size_t c = 0; c < calib_env.size(); ++c) {
      double e, de, dde, ie;
      calib_env[c].Eval(t, &e, &de, &dde, &ie);
      if (e == 0.0 && de == 0.0 && dde == 0.0) continue;
      const double tau = t - calib_env[c].a;
      const double om = 2 * rfu::kPi * 0.4;
      // p(t) = A (1 - cos om tau): a flexion from neutral and back, 0.4 Hz.
      auto add = [&](std::size_t d, double amp_rad, bool one_minus_cos) {
        const double p =
            one_minus_cos ? amp_rad * (1 - std::cos(om * tau)) : amp_rad * std::sin(om * tau);
        q[d] += e * p;
        if constexpr (kRates) {
          const double dp =
              one_minus_cos ? amp_rad * om * std::sin(om * tau) : amp_rad * om * std::cos(om * tau);
          const double ddp = one_minus_cos ? amp_rad * om * om * std::cos(om * tau)
                                           : -amp_rad * om * om * std::sin(om * tau);
          qd[d] += de * p + e * dp;
          qdd[d] += dde * p + 2 * de * dp + e * ddp;
        }
      };
      if (calib_is_functional[c]) {
        add(kHipFlexion, DegToRad(15), true);     // 0..30 deg
        add(kKneeFlexion, -DegToRad(30), true);   // knee flexion 0..60 deg (qpos = -flexion)
        add(kAnkleFlexion, DegToRad(10), false);  // +-10 deg
      } else {
        add(kHipAdduction, -DegToRad(10), true);  // abduction 0..20 deg, knee locked
      }
      if (!calib_extra.empty()) {  // realism: out-of-plane motion, a knee not quite locked
        const auto& x = calib_extra[c];
        if (x[0] != 0.0) add(kHipAdduction, 0.5 * x[0], true);  // peaks at x (1 - cos)
        if (x[1] != 0.0) add(kHipRotation, 0.5 * x[1], true);
        if (x[2] != 0.0) add(kKneeFlexion, -0.5 * x[2], true);
      }
    }
    // Walking.
    if (!walks) return;
    if (mot) {
      EvalMot<kRates>(t, q, qd, qdd);
      return;
    }
    double e, de, dde, ie;
    walk_env.Eval(t, &e, &de, &dde, &ie);
    if (e == 0.0 && de == 0.0 && dde == 0.0 && ie == 0.0) return;
    const double tau = t - walk_env.a;
    // Stride phase with slowly varying frequency: phi' = 2 pi f (1 + eps v(t)).
    const double eps = 0.01 * params.stride_variability_pct;
    double v, dv, ddv, iv;
    stride.Eval<kRates>(t, &v, &dv, &ddv, &iv);
    const double iv0 = stride_integral0;
    const double w = 2 * rfu::kPi * subject.stride_hz;
    const double phi =
        w * (tau + eps * (iv - iv0));  // integral of the frequency since walking started
    const double dphi = w * (1 + eps * v);
    const double ddphi = w * eps * dv;
    constexpr double kAmpVar = 0.03;     // stride-to-stride amplitude variation, 1 sigma
    const GaitHarmonics harmonics(phi);  // shared by every curve
    for (std::size_t d = 3; d < kNumDofs; ++d) {
      const GaitCurve* c = curve[d];
      const CurveValue f = EvalCurve(*c, harmonics);
      double a, da, dda, ia;
      amp_mod[d].Eval<kRates>(t, &a, &da, &dda, &ia);
      const double A = subject.amplitude[d] * (1 + kAmpVar * a);
      const double a0 = c->coef_deg[0];
      // g = a0 + offset + A (F - a0) [deg], then radians (and the knee's sign).
      const double g = sign[d] * DegToRad(a0 + subject.offset_deg[d] + A * (f.f - a0));
      q[d] += e * g;
      if constexpr (kRates) {
        const double dA = subject.amplitude[d] * kAmpVar * da;
        const double ddA = subject.amplitude[d] * kAmpVar * dda;
        const double dg = sign[d] * DegToRad(dA * (f.f - a0) + A * f.df * dphi);
        const double ddg = sign[d] * DegToRad(ddA * (f.f - a0) + 2 * dA * f.df * dphi +
                                              A * (f.ddf * dphi * dphi + f.df * ddphi));
        qd[d] += de * g + e * dg;
        qdd[d] += dde * g + 2 * de * dg + e * ddg;
      }
    }
    // Pelvis translation: vertical (2 per stride), lateral (1 per stride), fore-aft (2 per stride),
    // plus the progression overground.
    struct Osc {
      std::size_t dof;
      double amp_m, harmonic, phase, mean_m;
    };
    // Phase 0 is right heel strike: the pelvis is lowest in double support (cos(2 phi + pi)) and
    // furthest to the right (-y) at right mid-stance (cos(phi + pi/2) = -sin(phi)).
    const Osc osc[] = {{kPelvisTz, 0.012, 2, rfu::kPi, -0.02},
                       {kPelvisTy, 0.02, 1, 0.5 * rfu::kPi, 0.0},
                       {kPelvisTx, 0.01, 2, 1.0, 0.0}};
    const double scale = subject.height_m / kNominalHeight;
    static const std::array<std::array<double, 2>, std::size(osc)> kCosSinPhase = [&] {
      std::array<std::array<double, 2>, std::size(osc)> cs{};
      for (std::size_t i = 0; i < cs.size(); ++i)
        cs[i] = {std::cos(osc[i].phase), std::sin(osc[i].phase)};
      return cs;
    }();
    for (std::size_t i = 0; i < std::size(osc); ++i) {
      const Osc& o = osc[i];
      // cos and sin of harmonic phi + phase, by angle addition from the gait's harmonics.
      const auto h = static_cast<std::size_t>(o.harmonic) - 1;
      const double cos_p = kCosSinPhase[i][0], sin_p = kCosSinPhase[i][1];
      const double cos_arg = harmonics.cos_k[h] * cos_p - harmonics.sin_k[h] * sin_p;
      const double sin_arg = harmonics.sin_k[h] * cos_p + harmonics.cos_k[h] * sin_p;
      const double g = scale * (o.mean_m + o.amp_m * cos_arg);
      q[o.dof] += e * g;
      if constexpr (kRates) {
        const double dg = -scale * o.amp_m * sin_arg * o.harmonic * dphi;
        const double ddg =
            -scale * o.amp_m *
            (cos_arg * o.harmonic * o.harmonic * dphi * dphi + sin_arg * o.harmonic * ddphi);
        qd[o.dof] += de * g + e * dg;
        qdd[o.dof] += dde * g + 2 * de * dg + e * ddg;
      }
    }
    if (overground) {
      const std::size_t x = kPelvisTx;
      q[x] += subject.speed_m_s * ie;
      if constexpr (kRates) {
        qd[x] += subject.speed_m_s * e;
        qdd[x] += subject.speed_m_s * de;
      }
    }
  }

  // The motion file (docs/walking.md, "Your own motion file"): in the walking phase the file
  // exactly; in to_motion and from_motion its first and last frame continued along their velocity,
  // g(u) = g_b + g'_b u exp(-(u/w)^2) (value, velocity and the natural spline's zero acceleration
  // meet the file's at the boundary), scaled by the envelope from and to standing.
  template <bool kRates>
  void EvalMot(double t, double* q, double* qd, double* qdd) const {
    double e, de, dde, ie;
    walk_env.Eval(t, &e, &de, &dde, &ie);
    if (e == 0.0 && de == 0.0 && dde == 0.0 && ie == 0.0) return;
    const double T = mot->duration_s();
    const double tau = t - mot_start_s;
    const double tau_b = std::clamp(tau, 0.0, T);  // in a transition: the file's end it leaves from
    const double u = tau - tau_b;                  // < 0 in to_motion, > 0 in from_motion
    const double x = u / mot_blend_s, ex = std::exp(-x * x);
    const double h = u * ex, dh = (1 - 2 * x * x) * ex,
                 ddh = (4 * x * x * x - 6 * x) * ex / mot_blend_s;
    for (const WalkingMotColumn& m : WalkingMotColumns()) {
      if (!mot->Has(m.column)) continue;
      Kin1 k = mot->Eval(m.column, tau_b);
      double v_mean = 0.0;  // translations: the mean velocity over the file (progression)
      if (m.relative) {
        const double x0 = mot->Eval(m.column, 0.0).q;
        v_mean = (mot->Eval(m.column, T).q - x0) / T;
        // What the envelope scales is the oscillation about the mean progression; the progression
        // itself goes through the envelope's integral (as the parametric overground mode), so the
        // walker never jumps back.
        k.q -= x0 + v_mean * tau_b;
        k.qd -= v_mean;
      } else if (std::string_view(m.column) == "pelvis_rotation") {
        k.q -= mot_rotation_mean;  // the file's lab heading is not the subject's: keep the swing
                                   // about it
      }
      if (u != 0.0) {
        const double v_b = k.qd;
        k.q += v_b * h;
        k.qd = v_b * dh;
        k.qdd = v_b * ddh;
      }
      const std::size_t d = Dof(m.dof);
      const double g = m.sign * k.q, dg = m.sign * k.qd, ddg = m.sign * k.qdd;
      q[d] += e * g;
      if constexpr (kRates) {
        qd[d] += de * g + e * dg;
        qdd[d] += dde * g + 2 * de * dg + e * ddg;
      }
      if (m.relative && params.mode == "overground") {
        q[d] += m.sign * v_mean * ie;
        if constexpr (kRates) {
          qd[d] += m.sign * v_mean * e;
          qdd[d] += m.sign * v_mean * de;
        }
      }
    }
  }
};

WalkingMotion::WalkingMotion(const Subject& subject, const WalkingParams& params, double walking_s,
                             std::uint64_t seed, const RealismParams& realism,
                             std::uint64_t realism_seed, WalkingRecording recording) {
  auto impl = std::make_shared<Impl>();
  impl->subject = subject;
  impl->params = params;
  if (!params.motion_file.empty()) {
    impl->mot = std::make_shared<MotFile>(params.motion_file, WalkingMotConventions(params),
                                          "walking.motion_in_degrees");
    walking_s = impl->mot->duration_s();
    if (impl->mot->Has("pelvis_rotation")) {
      double sum = 0;
      for (int i = 0; i <= 200; ++i)
        sum += impl->mot->Eval("pelvis_rotation", walking_s * i / 200.0).q;
      impl->mot_rotation_mean = sum / 201.0;
    }
  }
  phases_ = WalkingProtocol(params, walking_s, recording);
  impl->phases = phases_;
  for (const auto& p : phases_) {
    if (p.label == dataset::kPhaseWalking && !impl->mot) {
      impl->walk_env = {p.t_start_s, p.t_end_s, std::min(2.0, 0.25 * (p.t_end_s - p.t_start_s))};
      impl->walks = true;
    }
    if (p.label == dataset::kPhaseWalking && impl->mot) {
      // The envelope rises through to_motion and falls through from_motion, outside the file.
      const double r = params.motion_transition_s;
      impl->walk_env = {p.t_start_s - r, p.t_end_s + r, r};
      impl->mot_start_s = p.t_start_s;
      impl->mot_blend_s = std::min(r / 3.0, 0.25);
      impl->walks = true;
    }
    const bool functional =
        p.label == dataset::kPhaseFunctionalPre || p.label == dataset::kPhaseFunctionalPost;
    const bool abduction = dataset::IsTogetherPhase(p.label);
    if (functional || abduction) {
      impl->calib_env.push_back(
          {p.t_start_s, p.t_end_s, std::min(1.0, 0.25 * (p.t_end_s - p.t_start_s))});
      impl->calib_is_functional.push_back(functional);
    }
  }
  Rng rng(seed);
  impl->stride = Sines::Draw(rng, 4, 0.01, 0.1);
  {
    double v0, dv0, ddv0;
    impl->stride.Eval(impl->walk_env.a, &v0, &dv0, &ddv0, &impl->stride_integral0);
  }
  impl->overground = params.mode == "overground";
  impl->realism = realism;
  if (realism.Any()) impl->InitRealism(realism_seed);
  for (std::size_t d = 0; d < kNumDofs; ++d) impl->sign[d] = d == kKneeFlexion ? -1.0 : 1.0;
  for (auto& m : impl->amp_mod) m = Sines::Draw(rng, 3, 0.05, 0.3);
  for (std::size_t d = 3; d < kNumDofs; ++d) {
    const std::string_view name = kLimbDofs[d];
    if (name == "ankle_adduction")
      impl->curve[d] = &kAnkleAdduction;
    else if (name == "ankle_rotation")
      impl->curve[d] = &kAnkleRotation;
    else
      impl->curve[d] = &NormativeGaitCurve(name);
  }
  impl_ = impl;
}

void WalkingMotion::Eval(double t, double* q, double* qd, double* qdd) const {
  impl_->Eval<true>(t, q, qd, qdd);
}

void WalkingMotion::Position(double t, double* q) const {
  impl_->Eval<false>(t, q, nullptr, nullptr);
}

const std::vector<double>& WalkingMotion::heel_strikes_s() const { return impl_->heel_strikes; }
const std::vector<double>& WalkingMotion::heel_strike_weights() const {
  return impl_->heel_weights;
}

}  // namespace simgen
