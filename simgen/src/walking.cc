#include "simgen/walking.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "dataset/dataset.h"
#include "rfu/euler.h"
#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/gait_cycle.h"
#include "simgen/generate.h"
#include "simgen/mujoco_model.h"
#include "simgen/rng.h"
#include "simgen/scenario.h"
#include "simgen/trial_writer.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::DegToRad;
using rfu::Quat;
using rfu::Vec3;

namespace {

constexpr std::size_t kNumDofs = kLimbDofs.size();
constexpr double kNominalHeight = 1.75;  // models/lower_limb.xml is built for this stature
constexpr double kNominalThigh = 0.424, kNominalShank = 0.436, kNominalFoot = 0.259;
constexpr const char* kImuSites[] = {"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"};
constexpr const char* kImuBodies[] = {"pelvis", "thigh", "shank", "foot"};

constexpr std::size_t Dof(std::string_view name) {
  for (std::size_t i = 0; i < kNumDofs; ++i) {
    if (name == kLimbDofs[i]) return i;
  }
  throw std::logic_error("no DoF " + std::string(name));
}

// The DoFs the motion addresses by name, resolved at compile time.
constexpr std::size_t kPelvisTx = Dof("pelvis_tx"), kPelvisTy = Dof("pelvis_ty"),
                      kPelvisTz = Dof("pelvis_tz");
constexpr std::size_t kHipFlexion = Dof("hip_flexion"), kHipAdduction = Dof("hip_adduction");
constexpr std::size_t kKneeFlexion = Dof("knee_flexion"), kAnkleFlexion = Dof("ankle_flexion");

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

struct Sines {                               // sum of w_i sin(omega_i t + psi_i)
  std::vector<std::array<double, 4>> terms;  // w, omega, psi, cos(psi)
  static Sines Draw(Rng& rng, int n, double f_lo_hz, double f_hi_hz) {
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
  void Eval(double t, double* v, double* dv, double* ddv, double* integral_from0) const {
    *v = *dv = *ddv = *integral_from0 = 0;
    for (const auto& [w, om, ps, cos_ps] : terms) {
      const double arg = om * t + ps;
      const double sn = std::sin(arg), cs = std::cos(arg);
      *v += w * sn;
      *dv += w * om * cs;
      *ddv -= w * om * om * sn;
      *integral_from0 += w * (cos_ps - cs) / om;
    }
  }
};

}  // namespace

std::vector<std::string> JointAngleColumns() {
  std::vector<std::string> out;
  for (const char* j : {"hip", "knee", "ankle"}) {
    for (const char* a : {"flexion", "adduction", "rotation"})
      out.push_back(fmt::format("{}_{}_deg", j, a));
  }
  return out;
}

std::vector<Subject> MakePopulation(int n, const WalkingParams& p, std::uint64_t seed) {
  std::vector<Subject> out;
  const int males = static_cast<int>(std::lround(0.7 * n));
  for (int i = 0; i < n; ++i) {
    Subject s;
    Rng rng(DeriveSeed(seed, fmt::format("subject/{}", i + 1)));
    s.id = fmt::format("s{:02d}", i + 1);
    s.sex = i < males ? "male" : "female";
    s.age_years = 20 + static_cast<int>(std::floor(rng.Uniform(0, 11)));
    // Heights spread over the paper's 155-184 cm (women 155-172, men 165-184), BMI 19-26.5 within
    // 50-90 kg.
    s.height_m = s.sex == "male" ? rng.Uniform(1.65, 1.84) : rng.Uniform(1.55, 1.72);
    s.mass_kg = std::clamp(rng.Uniform(19.0, 26.5) * s.height_m * s.height_m, 50.0, 90.0);
    s.speed_m_s = std::max(0.6, p.speed_m_s + p.speed_sd_m_s * rng.Normal());
    // Cadence from speed and stature: stride frequency ~ 1.0 Hz (120 steps/min) at 1.3 m/s for 1.75
    // m, growing with sqrt(speed) and falling with sqrt(height) (Froude scaling of natural
    // cadence).
    s.stride_hz = 1.0 * std::sqrt(s.speed_m_s / 1.3) * std::sqrt(kNominalHeight / s.height_m);
    // de Leva 1996 segment lengths as fractions of stature.
    const bool m = s.sex == "male";
    s.thigh_m = (m ? 0.2425 : 0.2124) * s.height_m;
    s.shank_m = (m ? 0.2493 : 0.2492) * s.height_m;
    s.foot_m = (m ? 0.1482 : 0.1316) * s.height_m;
    for (std::size_t d = 0; d < kNumDofs; ++d) {
      s.offset_deg[d] = d < 3 ? 0.0 : p.offset_sd_deg * rng.Normal();
      s.amplitude[d] = std::max(0.5, 1.0 + 0.01 * p.amplitude_sd_pct * rng.Normal());
    }
    for (std::size_t k = 0; k < kLimbImus.size(); ++k) {
      const double ax = rng.Normal(), ay = rng.Normal(),
                   az = rng.Normal();  // sequenced: same draws everywhere
      const Vec3 axis(ax, ay, az);
      const double angle = DegToRad(rng.Uniform(p.misalignment_min_deg, p.misalignment_max_deg));
      s.misalignment[k] =
          rfu::QuatFromAxisAngle(axis, angle);  // applied on top of the nominal mounting
    }
    out.push_back(s);
  }
  return out;
}

std::vector<ProtocolPhase> WalkingProtocol(const WalkingParams& p, double walking_s) {
  std::vector<ProtocolPhase> out;
  double t = 0;
  auto add = [&](const char* label, double d) {
    out.push_back({label, t, t + d});
    t += d + p.transition_s;
  };
  add(dataset::kPhaseStaticPre, p.static_s);
  add(dataset::kPhaseFunctionalPre, p.functional_s);
  add(dataset::kPhaseHipAbductionPre, p.hip_abduction_s);
  add(dataset::kPhaseWalking, walking_s);
  add(dataset::kPhaseStaticPost, p.static_s);
  add(dataset::kPhaseFunctionalPost, p.functional_s);
  add(dataset::kPhaseHipAbductionPost, p.hip_abduction_s);
  return out;
}

// ---------------------------------------------------------------------------------------------------------
// MotFile

MotTable ReadMotTable(const fs::path& path) {
  MotTable out;
  std::ifstream in(path);
  if (!in) throw ScenarioError(fmt::format("{}: cannot open motion file", path.string()));
  std::string line;
  std::size_t lineno = 0;
  bool degrees = true, header_done = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "endheader") {
      header_done = true;
      break;
    }
    if (line.rfind("inDegrees=", 0) == 0) degrees = line.substr(10) == "yes";
  }
  if (!header_done)
    throw ScenarioError(
        fmt::format("{}: no 'endheader' line (not an OpenSim .mot file)", path.string()));
  if (!std::getline(in, line))
    throw ScenarioError(fmt::format("{}:{}: no column names", path.string(), lineno + 1));
  ++lineno;
  std::vector<std::string>& columns = out.columns;
  {
    std::istringstream names(line);
    std::string c;
    while (names >> c) columns.push_back(c);
  }
  if (columns.empty() || columns.front() != "time") {
    throw ScenarioError(
        fmt::format("{}:{}: the first column must be 'time'", path.string(), lineno));
  }
  std::vector<std::vector<double>>& cols = out.values;
  cols.resize(columns.size());
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream row(line);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::string cell;
      double v = 0;
      if (!(row >> cell) || !dataset::ParseNumber(cell, &v) || !std::isfinite(v)) {
        throw ScenarioError(fmt::format("{}:{}: column '{}': value '{}' is not a finite number",
                                        path.string(), lineno, columns[c], cell));
      }
      cols[c].push_back(v);
    }
    if (cols[0].size() > 1 && !(cols[0].back() > cols[0][cols[0].size() - 2])) {
      throw ScenarioError(fmt::format("{}:{}: column 'time': value {} does not increase",
                                      path.string(), lineno, cols[0].back()));
    }
  }
  if (cols[0].size() < 4)
    throw ScenarioError(
        fmt::format("{}: needs at least 4 rows, has {}", path.string(), cols[0].size()));
  out.in_degrees = degrees;
  return out;
}

MotFile::MotFile(const fs::path& path) : path_(path) {
  MotTable table = ReadMotTable(path);
  columns_ = table.columns;
  const bool degrees = table.in_degrees;
  const std::vector<std::vector<double>>& cols = table.values;
  std::vector<double> t = cols[0];
  const double t0 = t.front();
  for (auto& v : t) v -= t0;
  auto splines = std::make_shared<SampledMotion>(std::move(t));
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    std::vector<double> y = cols[c];
    const std::string& name = columns_[c];
    const bool translation = name.size() > 3 && name[name.size() - 3] == '_' &&
                             name[name.size() - 2] == 't' &&
                             (name.back() == 'x' || name.back() == 'y' || name.back() == 'z');
    if (degrees && !translation && c > 0) {
      for (auto& v : y) v = DegToRad(v);
    }
    splines->AddCubic(std::move(y));
  }
  splines_ = std::move(splines);
}

double MotFile::duration_s() const { return splines_->duration_s(); }

bool MotFile::Has(const std::string& column) const {
  return std::find(columns_.begin(), columns_.end(), column) != columns_.end();
}

Kin1 MotFile::Eval(const std::string& column, double t) const {
  const auto it = std::find(columns_.begin(), columns_.end(), column);
  if (it == columns_.end()) return {};
  return splines_->Eval(static_cast<std::size_t>(it - columns_.begin()), t);
}

// ---------------------------------------------------------------------------------------------------------
// WalkingMotion

struct WalkingMotion::Impl {
  Subject subject;
  WalkingParams params;
  std::vector<ProtocolPhase> phases;
  Envelope walk_env{0, 0, 2.0};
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

  void Eval(double t, double* q, double* qd, double* qdd) const {
    for (std::size_t d = 0; d < kNumDofs; ++d) q[d] = qd[d] = qdd[d] = 0.0;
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
        const double dp =
            one_minus_cos ? amp_rad * om * std::sin(om * tau) : amp_rad * om * std::cos(om * tau);
        const double ddp = one_minus_cos ? amp_rad * om * om * std::cos(om * tau)
                                         : -amp_rad * om * om * std::sin(om * tau);
        q[d] += e * p;
        qd[d] += de * p + e * dp;
        qdd[d] += dde * p + 2 * de * dp + e * ddp;
      };
      if (calib_is_functional[c]) {
        add(kHipFlexion, DegToRad(15), true);     // 0..30 deg
        add(kKneeFlexion, -DegToRad(30), true);   // knee flexion 0..60 deg (qpos = -flexion)
        add(kAnkleFlexion, DegToRad(10), false);  // +-10 deg
      } else {
        add(kHipAdduction, -DegToRad(10), true);  // abduction 0..20 deg, knee locked
      }
    }
    // Walking.
    double e, de, dde, ie;
    walk_env.Eval(t, &e, &de, &dde, &ie);
    if (e == 0.0 && de == 0.0 && dde == 0.0 && ie == 0.0) return;
    const double tau = t - walk_env.a;
    if (mot) {
      EvalMot(tau, e, de, dde, ie, q, qd, qdd);
      return;
    }
    // Stride phase with slowly varying frequency: phi' = 2 pi f (1 + eps v(t)).
    const double eps = 0.01 * params.stride_variability_pct;
    double v, dv, ddv, iv;
    stride.Eval(t, &v, &dv, &ddv, &iv);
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
      amp_mod[d].Eval(t, &a, &da, &dda, &ia);
      const double A = subject.amplitude[d] * (1 + kAmpVar * a);
      const double dA = subject.amplitude[d] * kAmpVar * da;
      const double ddA = subject.amplitude[d] * kAmpVar * dda;
      const double a0 = c->coef_deg[0];
      // g = a0 + offset + A (F - a0) [deg], then radians (and the knee's sign).
      const double g = sign[d] * DegToRad(a0 + subject.offset_deg[d] + A * (f.f - a0));
      const double dg = sign[d] * DegToRad(dA * (f.f - a0) + A * f.df * dphi);
      const double ddg = sign[d] * DegToRad(ddA * (f.f - a0) + 2 * dA * f.df * dphi +
                                            A * (f.ddf * dphi * dphi + f.df * ddphi));
      q[d] += e * g;
      qd[d] += de * g + e * dg;
      qdd[d] += dde * g + 2 * de * dg + e * ddg;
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
    for (const auto& o : osc) {
      const double arg = o.harmonic * phi + o.phase;
      const double g = scale * (o.mean_m + o.amp_m * std::cos(arg));
      const double dg = -scale * o.amp_m * std::sin(arg) * o.harmonic * dphi;
      const double ddg = -scale * o.amp_m *
                         (std::cos(arg) * o.harmonic * o.harmonic * dphi * dphi +
                          std::sin(arg) * o.harmonic * ddphi);
      q[o.dof] += e * g;
      qd[o.dof] += de * g + e * dg;
      qdd[o.dof] += dde * g + 2 * de * dg + e * ddg;
    }
    if (overground) {
      const std::size_t x = kPelvisTx;
      q[x] += subject.speed_m_s * ie;
      qd[x] += subject.speed_m_s * e;
      qdd[x] += subject.speed_m_s * de;
    }
  }

  void EvalMot(double tau, double e, double de, double dde, double ie, double* q, double* qd,
               double* qdd) const {
    struct Map {
      const char* column;
      const char* dof;
      double sign;
      bool relative;  // translations relative to the first row
    };
    static const Map kMap[] = {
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
    const double T = mot->duration_s();
    for (const auto& m : kMap) {
      if (!mot->Has(m.column)) continue;
      Kin1 k = mot->Eval(m.column, tau);
      double v_mean = 0.0;  // translations: the mean velocity over the file (progression)
      if (m.relative) {
        const double x0 = mot->Eval(m.column, 0.0).q;
        v_mean = (mot->Eval(m.column, T).q - x0) / T;
        // What the envelope scales is the oscillation about the mean progression; the progression
        // itself goes through the envelope's integral (as the parametric overground mode), so the
        // walker never jumps back.
        k.q -= x0 + v_mean * tau;
        k.qd -= v_mean;
      } else if (std::string_view(m.column) == "pelvis_rotation") {
        k.q -= mot_rotation_mean;  // the file's lab heading is not the subject's: keep the swing
                                   // about it
      }
      const std::size_t d = Dof(m.dof);
      const double g = m.sign * k.q, dg = m.sign * k.qd, ddg = m.sign * k.qdd;
      q[d] += e * g;
      qd[d] += de * g + e * dg;
      qdd[d] += dde * g + 2 * de * dg + e * ddg;
      if (m.relative && params.mode == "overground") {
        q[d] += m.sign * v_mean * ie;
        qd[d] += m.sign * v_mean * e;
        qdd[d] += m.sign * v_mean * de;
      }
    }
  }
};

WalkingMotion::WalkingMotion(const Subject& subject, const WalkingParams& params, double walking_s,
                             std::uint64_t seed) {
  auto impl = std::make_shared<Impl>();
  impl->subject = subject;
  impl->params = params;
  if (!params.motion_file.empty()) {
    impl->mot = std::make_shared<MotFile>(params.motion_file);
    walking_s = impl->mot->duration_s();
    if (impl->mot->Has("pelvis_rotation")) {
      double sum = 0;
      for (int i = 0; i <= 200; ++i)
        sum += impl->mot->Eval("pelvis_rotation", walking_s * i / 200.0).q;
      impl->mot_rotation_mean = sum / 201.0;
    }
  }
  phases_ = WalkingProtocol(params, walking_s);
  impl->phases = phases_;
  for (const auto& p : phases_) {
    if (p.label == dataset::kPhaseWalking)
      impl->walk_env = {p.t_start_s, p.t_end_s, std::min(2.0, 0.25 * (p.t_end_s - p.t_start_s))};
    const bool functional =
        p.label == dataset::kPhaseFunctionalPre || p.label == dataset::kPhaseFunctionalPost;
    const bool abduction = dataset::IsHipAbductionPhase(p.label);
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
  impl_->Eval(t, q, qd, qdd);
}

// ---------------------------------------------------------------------------------------------------------
// Generation

namespace {

// A copy of the nominal model scaled to the subject and with the subject's IMU mountings.
MjModelPtr SubjectModel(const mjModel* base, const fs::path& file, const Subject& s,
                        std::array<Quat, kLimbImus.size()>* q_BS_out) {
  MjModelPtr m(mj_copyModel(nullptr, base));
  const double k = s.height_m / kNominalHeight;
  const double kt = s.thigh_m / kNominalThigh, ks = s.shank_m / kNominalShank,
               kf = s.foot_m / kNominalFoot;
  auto body = [&](const char* name) { return RequireId(m.get(), file, mjOBJ_BODY, name); };
  const int pelvis = body("pelvis"), thigh = body("thigh"), shank = body("shank"),
            foot = body("foot");
  // Hip joint centre offset scales with stature; the knee and ankle sit at the end of their
  // segments.
  for (int i = 0; i < 3; ++i) m->body_pos[3 * thigh + i] *= k;
  m->body_pos[3 * shank + 1] = -s.thigh_m;
  m->body_pos[3 * foot + 1] = -s.shank_m;
  const double ankle_height = 0.039 * s.height_m;
  m->body_pos[3 * pelvis + 2] = -m->body_pos[3 * thigh + 1] + s.thigh_m + s.shank_m + ankle_height;
  for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
    const int sid = RequireId(m.get(), file, mjOBJ_SITE, kImuSites[i]);
    const double along = i == 1   ? kt
                         : i == 2 ? ks
                         : i == 3 ? kf
                                  : k;  // along the segment's long axis
    m->site_pos[3 * sid + 0] *= i == 3 ? kf : k;
    m->site_pos[3 * sid + 1] *= i == 3 ? k : along;
    m->site_pos[3 * sid + 2] *= k;
    const Quat nominal(m->site_quat[4 * sid], m->site_quat[4 * sid + 1], m->site_quat[4 * sid + 2],
                       m->site_quat[4 * sid + 3]);  // MuJoCo stores w, x, y, z
    const Quat q_BS = (nominal * s.misalignment[i]).normalized();
    m->site_quat[4 * sid] = q_BS.w();
    m->site_quat[4 * sid + 1] = q_BS.x();
    m->site_quat[4 * sid + 2] = q_BS.y();
    m->site_quat[4 * sid + 3] = q_BS.z();
    (*q_BS_out)[i] = q_BS;
  }
  return m;
}

}  // namespace

void GenerateWalkingDataset(const Scenario& sc, const fs::path& out_dir,
                            const GenerateOptions& options) {
  for (const auto& a : sc.imu.attached) {
    if (std::find(kLimbImus.begin(), kLimbImus.end(), a.imu) == kLimbImus.end()) {
      throw ScenarioError(fmt::format(
          "{}: field 'imu.attached.{}': no such IMU (the limb has pelvis, thigh, shank, foot)",
          sc.file.string(), a.imu));
    }
  }
  const MjModelPtr base = LoadModel(sc.model);
  std::array<int, kNumDofs> qadr{};
  for (std::size_t d = 0; d < kNumDofs; ++d) {
    qadr[d] = base->jnt_qposadr[RequireId(base.get(), sc.model, mjOBJ_JOINT, kLimbDofs[d])];
  }
  if (base->nv != static_cast<int>(kNumDofs)) {
    throw ModelError(fmt::format("{}: expected {} degrees of freedom, found {}", sc.model.string(),
                                 kNumDofs, base->nv));
  }
  if (!sc.walking.motion_file.empty())
    MotFile check(sc.walking.motion_file);  // fail early, before any output
  dataset::StagedDir staged(out_dir, options.overwrite);
  TableOutput& tables = options.tables ? *options.tables : CsvFiles();
  const std::vector<Subject> subjects =
      MakePopulation(sc.subjects, sc.walking, DeriveSeed(sc.seed, "population"));
  const MagneticField field(sc.field);
  const int n_trials = sc.subjects * sc.trials;
  std::vector<nlohmann::json> trial_json(static_cast<std::size_t>(n_trials));
  std::vector<std::array<Quat, kLimbImus.size()>> mountings(subjects.size());
  std::mutex progress_mutex;
  int done = 0;
  const std::vector<std::string> angle_cols = JointAngleColumns();

  ParallelFor(n_trials, options.jobs, [&](int k) {
    const std::size_t si = static_cast<std::size_t>(k / sc.trials);
    const int ti = k % sc.trials;
    const Subject& subj = subjects[si];
    const std::string id = fmt::format("{}_t{}", subj.id, ti + 1);
    const std::uint64_t trial_seed = DeriveSeed(sc.seed, id);
    std::array<Quat, kLimbImus.size()> q_BS;
    const MjModelPtr model = SubjectModel(base.get(), sc.model, subj, &q_BS);
    if (ti == 0) mountings[si] = q_BS;
    const WalkingMotion motion(subj, sc.walking, sc.duration_s, DeriveSeed(trial_seed, "motion"));

    TrialSpec spec = ScenarioTrialSpec(sc, model.get(), field);
    spec.duration_s = motion.duration_s();  // the protocol around the walking phase
    for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
      const std::string name = kLimbImus[i];
      spec.imus.push_back(ScenarioTrialImu(
          sc, name, kImuSites[i], DeriveSeed(sc.seed, fmt::format("device/{}/{}", subj.id, name)),
          DeriveSeed(trial_seed, "imu/" + name)));
    }
    spec.state = [&](double t, double* q, double* qd, double* qdd) {
      std::array<double, kNumDofs> a{}, b{}, c{};
      motion.Eval(t, a.data(), b.data(), c.data());
      for (std::size_t d = 0; d < kNumDofs; ++d) {
        const auto i = static_cast<std::size_t>(qadr[d]);
        q[i] = a[d];
        qd[i] = b[d];
        qdd[i] = c[d];
      }
    };
    spec.angle_columns = angle_cols;
    spec.angles = [&](const double* q, double* out) {
      for (std::size_t j = 0; j < 9; ++j) {
        const double v = rfu::RadToDeg(q[static_cast<std::size_t>(qadr[kHipFlexion + j])]);
        out[j] = kHipFlexion + j == kKneeFlexion ? -v : v;  // clinical knee flexion
      }
    };
    const fs::path dir = staged.path() / "trials" / id;
    const TrialOutput written = WriteTrial(spec, dir, tables);
    std::vector<dataset::Phase> phases;
    for (const auto& p : motion.phases()) phases.push_back({p.label, p.t_start_s, p.t_end_s});
    dataset::WritePhases(dir / "phases.csv", phases);
    trial_json[static_cast<std::size_t>(k)] = {{"id", id},
                                               {"subject", subj.id},
                                               {"index", ti},
                                               {"seed", trial_seed},
                                               {"duration_s", motion.duration_s()},
                                               {"imu_samples", written.imu_samples},
                                               {"imu_sample_period_s", spec.period_s},
                                               {"devices", written.devices}};
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (options.progress) options.progress(done, n_trials);
  });

  nlohmann::json subj_json = nlohmann::json::array();
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    const Subject& s = subjects[i];
    nlohmann::json mount = nlohmann::json::object();
    for (std::size_t k = 0; k < kLimbImus.size(); ++k) {
      mount[kLimbImus[k]] = {
          {"segment", kImuBodies[k]},
          {"q_SB", QuatJson(mountings[i][k].conjugate())},
          {"misalignment_deg", rfu::RadToDeg(rfu::RotationAngle(s.misalignment[k]))}};
    }
    subj_json.push_back({{"id", s.id},
                         {"sex", s.sex},
                         {"age_years", s.age_years},
                         {"height_m", s.height_m},
                         {"mass_kg", s.mass_kg},
                         {"speed_m_s", s.speed_m_s},
                         {"stride_hz", s.stride_hz},
                         {"thigh_m", s.thigh_m},
                         {"shank_m", s.shank_m},
                         {"foot_m", s.foot_m},
                         {"mountings", mount}});
  }
  nlohmann::json imus = nlohmann::json::array();
  for (std::size_t k = 0; k < kLimbImus.size(); ++k) {
    // What an experimenter knows of the placement: the segment's lateral (ISB Z) axis in the sensor
    // frame for the nominal mounting (without the subject's misalignment). Estimation uses it to
    // fix axis signs.
    const int sid = RequireId(base.get(), sc.model, mjOBJ_SITE, kImuSites[k]);
    const Quat nominal_BS(base->site_quat[4 * sid], base->site_quat[4 * sid + 1],
                          base->site_quat[4 * sid + 2], base->site_quat[4 * sid + 3]);
    imus.push_back({{"name", kLimbImus[k]},
                    {"site", kImuSites[k]},
                    {"body", kImuBodies[k]},
                    {"lateral_hint_S", Vec3Json(nominal_BS.conjugate() * Vec3::UnitZ())}});
  }
  nlohmann::json manifest =
      ManifestHeader(sc.ToJson(), sc.seed,
                     "trial seed = DeriveSeed(scenario seed, trial id); device seed = "
                     "DeriveSeed(scenario seed, device/<subject>/<imu>); population = "
                     "DeriveSeed(scenario seed, population)");
  manifest["model"] = {
      {"name", "lower_limb"},
      {"file", sc.model.filename().string()},
      {"scaling", "body_pos and site_pos of the compiled model scaled per subject (de Leva 1996)"}};
  manifest["imus"] = imus;
  manifest["pairs"] = {{{"joint", "hip"}, {"proximal", "pelvis"}, {"distal", "thigh"}},
                       {{"joint", "knee"}, {"proximal", "thigh"}, {"distal", "shank"}},
                       {{"joint", "ankle"}, {"proximal", "shank"}, {"distal", "foot"}}};
  manifest["subjects"] = subj_json;
  manifest["trials"] = trial_json;
  dataset::WriteJsonFile(staged.path() / "manifest.json", manifest);
  staged.Commit();
}

}  // namespace simgen
