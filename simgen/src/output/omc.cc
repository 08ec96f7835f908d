#include "simgen/output/omc.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "rfu/euler.h"
#include "rfu/rfu_methods.h"
#include "rfu/units.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/motion/walking_motion.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Mat3;
using rfu::Quat;
using rfu::Vec3;

namespace {

constexpr double kPi = std::numbers::pi;

// The nominal model (models/lower_limb.xml, a 1.75 m subject): thigh and shank lengths. Every
// landmark and cluster below is for it and scaled by the subject's leg length over this one.
constexpr double kNominalLeg_m = 0.424 + 0.436;

// The hinge joints of the angle columns, in JointAngleColumns() order (knee flexion negated).
constexpr std::array<const char*, kOmcNumAngles> kAngleJoints = {
    "hip_flexion",   "hip_adduction", "hip_rotation",    "knee_flexion",  "knee_adduction",
    "knee_rotation", "ankle_flexion", "ankle_adduction", "ankle_rotation"};
constexpr std::size_t kKneeFlexionColumn = 3;

// Anatomical landmarks in B of the nominal subject [m] (OmcLandmarkNames order). Pelvis: ASIS
// breadth 0.25 m, PSISs 0.16 m behind the ASISs and 0.09 m apart; thigh: epicondylar width 0.09 m
// at the knee centre; shank: condyles 0.08 m apart at the knee centre, malleoli 0.07 m apart at
// the ankle centre; foot: heel 0.05 m behind and metatarsal heads 0.13 m ahead of the ankle, 0.05
// m below it, heads 0.07 m apart (docs/omc.md: approximate adult figures).
std::vector<Vec3> NominalLandmarks(std::size_t segment, double thigh_m, double shank_m) {
  switch (segment) {
    case 0:
      return {Vec3(0.035, 0.0, 0.125), Vec3(0.035, 0.0, -0.125), Vec3(-0.125, 0.0, 0.045),
              Vec3(-0.125, 0.0, -0.045)};
    case 1:
      return {Vec3(0, 0, 0), Vec3(0, -thigh_m, 0.045), Vec3(0, -thigh_m, -0.045)};
    case 2:
      return {Vec3(0, 0, 0.04), Vec3(0, 0, -0.04), Vec3(0, -shank_m, 0.035),
              Vec3(0, -shank_m, -0.035)};
    default:
      return {Vec3(-0.05, -0.05, 0), Vec3(0.13, -0.05, -0.035), Vec3(0.13, -0.05, 0.035)};
  }
}

// Marker clusters of the nominal subject, in B: centre [m] and two unit vectors spanning the
// plate. Pelvis: sacral plate (behind the sacrum, facing -X); thigh: anterolateral, distal third
// (the IMU sits laterally at mid-thigh); shank: lateral, mid-shank (the IMU is anteromedial);
// foot: lateral side of the shoe (the IMU is on the dorsum).
struct Cluster {
  Vec3 centre_B, e1_B, e2_B;
};
Cluster NominalCluster(std::size_t segment) {
  const double h = std::sqrt(0.5);
  switch (segment) {
    case 0:
      return {Vec3(-0.13, 0.02, 0.0), Vec3::UnitY(), Vec3::UnitZ()};
    case 1:
      return {Vec3(0.045, -0.29, 0.045), Vec3::UnitY(), Vec3(h, 0.0, -h)};
    case 2:
      return {Vec3(-0.01, -0.25, 0.05), Vec3::UnitY(), Vec3::UnitX()};
    default:
      return {Vec3(0.04, -0.04, 0.05), Vec3::UnitX(), Vec3::UnitY()};
  }
}

// Marker k of n on the plate: an irregular ring (angles 2 pi k / n + 0.3 k) with every other
// marker 1 cm off the plate, so that no cluster is symmetric or (from four markers on) planar.
Vec3 MarkerOffset(const Cluster& c, double radius_m, int k, int n) {
  const double phi = 2.0 * kPi * k / n + 0.3 * k;
  const Vec3 normal = c.e1_B.cross(c.e2_B);
  const double off = n >= 4 ? (k % 2 == 0 ? 0.01 : -0.01) : 0.0;
  return radius_m * (std::cos(phi) * c.e1_B + std::sin(phi) * c.e2_B) + off * normal;
}

Vec3 UniformUnitVector(Rng& rng) {
  for (;;) {
    const Vec3 v(rng.BoxMullerNormal(), rng.BoxMullerNormal(), rng.BoxMullerNormal());
    const double n = v.norm();
    if (n > 1e-12) return v / n;
  }
}

// Orthonormal frame from a primary axis and a second direction orthogonalised against it.
Vec3 Orthogonalised(const Vec3& v, const Vec3& primary) {
  return (v - v.dot(primary) * primary).normalized();
}

void Require(bool ok, const std::string& field, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(
        fmt::format("OmcParams.{} = {}: must be {}", field, value, expected));
  }
}

// In [-180, 180] already, remainder returns d itself (its quotient rounds to 0, to even at +-180).
double WrapDeg(double d) { return d >= -180.0 && d <= 180.0 ? d : std::remainder(d, 360.0); }

// The clinical angles of one joint from the two anatomical frames, in degrees.
void JointDeg(rfu::Joint joint, const Quat& q_WAp, const Quat& q_WAd, double* out) {
  const rfu::JointAngles a = rfu::JointAnglesFromQuat(joint, q_WAp.conjugate() * q_WAd);
  out[0] = rfu::RadToDeg(a.flexion_rad);
  out[1] = rfu::RadToDeg(a.adduction_rad);
  out[2] = rfu::RadToDeg(a.rotation_rad);
}

Vec3 MatrixRow(const double* m, int r) { return Vec3(m[3 * r], m[3 * r + 1], m[3 * r + 2]); }

// The subject's thigh and shank lengths (the knee sits at the thigh's end, the ankle at the
// shank's) and the scale of the nominal geometry.
struct Leg {
  double thigh_m = 0, shank_m = 0, scale = 1;
};
Leg LegOf(const mjModel* m, int shank_body, int foot_body) {
  Leg leg;
  leg.thigh_m = Eigen::Map<const Vec3>(m->body_pos + 3 * shank_body).norm();
  leg.shank_m = Eigen::Map<const Vec3>(m->body_pos + 3 * foot_body).norm();
  leg.scale = (leg.thigh_m + leg.shank_m) / kNominalLeg_m;
  return leg;
}

std::vector<Vec3> ScaledLandmarks(std::size_t segment, const Leg& leg) {
  std::vector<Vec3> L = NominalLandmarks(segment, leg.thigh_m / leg.scale, leg.shank_m / leg.scale);
  for (Vec3& v : L) v *= leg.scale;
  return L;
}

}  // namespace

const OmcSegmentParams& OmcParams::Segment(std::size_t s) const {
  switch (s) {
    case 0:
      return pelvis;
    case 1:
      return thigh;
    case 2:
      return shank;
    case 3:
      return foot;
  }
  throw std::out_of_range(fmt::format("OMC segment {}: there are {}", s, kOmcNumSegments));
}

void OmcParams::Validate() const {
  Require(rate_hz > 0.0 && rate_hz <= 10000.0, "rate_hz", rate_hz, "in (0, 10000] Hz");
  Require(markers_per_cluster >= 3 && markers_per_cluster <= 16, "markers_per_cluster",
          markers_per_cluster, "in [3, 16]");
  Require(marker_noise_mm >= 0.0 && marker_noise_mm <= 100.0, "marker_noise_mm", marker_noise_mm,
          "in [0, 100] mm");
  for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
    const OmcSegmentParams& p = Segment(s);
    const std::string name = kOmcSegments[s];
    Require(p.cluster_radius_m > 0.0 && p.cluster_radius_m <= 0.3, name + ".cluster_radius_m",
            p.cluster_radius_m, "in (0, 0.3] m");
    Require(p.sta_deg >= 0.0 && p.sta_deg <= 45.0, name + ".sta_deg", p.sta_deg, "in [0, 45] deg");
    Require(p.sta_mm >= 0.0 && p.sta_mm <= 100.0, name + ".sta_mm", p.sta_mm, "in [0, 100] mm");
    Require(p.nonrigid_mm >= 0.0 && p.nonrigid_mm <= 50.0, name + ".nonrigid_mm", p.nonrigid_mm,
            "in [0, 50] mm");
  }
  Require(landmark_min_mm >= 0.0 && landmark_min_mm <= 50.0, "landmark_min_mm", landmark_min_mm,
          "in [0, 50] mm");
  Require(landmark_max_mm >= landmark_min_mm && landmark_max_mm <= 50.0, "landmark_max_mm",
          landmark_max_mm,
          fmt::format("in [landmark_min_mm = {}, 50] mm", landmark_min_mm).c_str());
  Require(lowpass_hz == 0.0 || (lowpass_hz > 0.0 && lowpass_hz < rate_hz / 2.0), "lowpass_hz",
          lowpass_hz,
          fmt::format("0 (no filter) or in (0, rate_hz / 2 = {}) Hz", rate_hz / 2.0).c_str());
  Require(lowpass_passes >= 1 && lowpass_passes <= 4, "lowpass_passes", lowpass_passes,
          "in [1, 4]");
  Require(reflected_frames >= 0 && reflected_frames <= 1000, "reflected_frames", reflected_frames,
          "in [0, 1000]");
}

OmcParams OmcParams::Exact() {
  OmcParams p;
  p.enabled = true;
  p.marker_noise_mm = 0.0;
  for (OmcSegmentParams* s : {&p.pelvis, &p.thigh, &p.shank, &p.foot}) {
    s->sta_deg = 0.0;
    s->sta_mm = 0.0;
    s->nonrigid_mm = 0.0;
  }
  p.landmark_min_mm = 0.0;
  p.landmark_max_mm = 0.0;
  p.lowpass_hz = 0.0;
  return p;
}

OmcParams OmcParams::Realistic() {
  OmcParams p;
  p.enabled = true;
  return p;
}

namespace {

// The rotation maximising tr(R^T C): U diag(1, 1, det(U V^T)) V^T of C's SVD (Soderkvist & Wedin
// 1993).
Mat3 SvdRotation(const Mat3& C) {
  const Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3& U = svd.matrixU();
  const Mat3& V = svd.matrixV();
  Vec3 d(1.0, 1.0, (U * V.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  return U * d.asDiagonal() * V.transpose();
}

// C's orthogonal polar factor by Higham's Newton iteration X <- (z X + X^-T / z) / 2 (z =
// |det X|^(-1/3) until the steps are small), or false where C is not safely a proper, well
// conditioned matrix (the SVD is needed: a reflection, rank < 3) or it does not converge. Where C
// has full rank and det C > 0 the polar factor is the rotation SvdRotation returns.
bool PolarRotation(const Mat3& C, Mat3* R) {
  const double scale = C.norm();
  if (!(scale > 0.0)) return false;
  Mat3 X = C / scale;  // |X|_F = 1: det X <= 3^-1.5 = 0.19
  if (!(X.determinant() > 1e-4)) return false;
  bool scaled = true;
  for (int it = 0; it < 40; ++it) {
    const double det = X.determinant();
    if (!(det > 0.0)) return false;
    Mat3 cof;  // X^-T = cof(X) / det X
    cof.col(0) = X.col(1).cross(X.col(2));
    cof.col(1) = X.col(2).cross(X.col(0));
    cof.col(2) = X.col(0).cross(X.col(1));
    const double z = scaled ? std::cbrt(1.0 / det) : 1.0;
    const Mat3 next = 0.5 * (z * X + cof / (z * det));
    const double step = (next - X).norm();
    X = next;
    if (step < 1e-2) scaled = false;
    // Quadratic convergence: a step of 1e-9 leaves an error of order 1e-18, below rounding.
    if (step < 1e-9) {
      *R = X;
      return true;
    }
  }
  return false;
}

}  // namespace

RigidFitter::RigidFitter(std::span<const Vec3> ref) : ref_(ref.begin(), ref.end()) {
  const std::size_t n = ref.size();
  if (n < 3) return;
  for (const Vec3& a : ref) {
    if (!a.allFinite()) return;
  }
  for (const Vec3& a : ref) mean_ += a;
  mean_ /= static_cast<double>(n);
  Mat3 A = Mat3::Zero();  // the reference's own scatter
  for (const Vec3& a : ref) {
    centred_.push_back(a - mean_);
    A += centred_.back() * centred_.back().transpose();
  }
  // Collinear (or coincident) references leave the rotation about their line undetermined.
  const Eigen::JacobiSVD<Mat3> sa(A);
  ok_ = sa.singularValues()(1) > 1e-12 * sa.singularValues()(0);
}

RigidFit RigidFitter::Fit(std::span<const Vec3> meas) const { return Solve(meas, nullptr); }

RigidFit RigidFitter::Fit(std::span<const Vec3> meas, const Quat& near_R) const {
  return Solve(meas, &near_R);
}

RigidFit RigidFitter::Solve(std::span<const Vec3> meas, const Quat* near_R) const {
  RigidFit fit;
  const std::size_t n = ref_.size();
  if (!ok_ || meas.size() != n) return fit;
  for (const Vec3& b : meas) {
    if (!b.allFinite()) return fit;
  }
  Vec3 b_mean = Vec3::Zero();
  for (const Vec3& b : meas) b_mean += b;
  b_mean /= static_cast<double>(n);
  Mat3 C = Mat3::Zero();  // cross-covariance
  for (std::size_t k = 0; k < n; ++k) C += (meas[k] - b_mean) * centred_[k].transpose();
  if (near_R) {
    fit.R = rfu::RotationFromProfile(C, *near_R).toRotationMatrix();
  } else if (!PolarRotation(C, &fit.R)) {
    fit.R = SvdRotation(C);
  }
  fit.p = b_mean - fit.R * mean_;
  double ss = 0.0;
  for (std::size_t k = 0; k < n; ++k) ss += (meas[k] - (fit.R * ref_[k] + fit.p)).squaredNorm();
  fit.rms_m = std::sqrt(ss / static_cast<double>(n));
  fit.ok = true;
  return fit;
}

RigidFit FitRigidMotion(std::span<const Vec3> ref, std::span<const Vec3> meas) {
  if (ref.size() < 3 || meas.size() != ref.size()) return {};
  return RigidFitter(ref).Fit(meas);
}

std::vector<std::string> OmcLandmarkNames(std::size_t segment) {
  switch (segment) {
    case 0:
      return {"RASIS", "LASIS", "RPSIS", "LPSIS"};
    case 1:
      return {"HJC", "LE", "ME"};
    case 2:
      return {"LC", "MC", "LM", "MM"};
    case 3:
      return {"HEE", "MT1", "MT5"};
  }
  throw std::out_of_range(fmt::format("OMC segment {}: there are {}", segment, kOmcNumSegments));
}

Mat3 AnatomicalFrame(std::size_t segment, const std::vector<Vec3>& L) {
  const std::size_t want = OmcLandmarkNames(segment).size();
  if (L.size() != want) {
    throw std::invalid_argument(fmt::format("segment '{}': {} landmarks, expected {}",
                                            kOmcSegments[segment], L.size(), want));
  }
  Vec3 x, y, z;
  switch (segment) {
    case 0:  // pelvis: Z along the ASISs, X towards them from the PSISs' midpoint
      z = (L[0] - L[1]).normalized();
      x = Orthogonalised(0.5 * (L[0] + L[1]) - 0.5 * (L[2] + L[3]), z);
      y = z.cross(x);
      break;
    case 1:  // femur: Y from the epicondyles' midpoint to the hip centre, Z towards LE
      y = (L[0] - 0.5 * (L[1] + L[2])).normalized();
      z = Orthogonalised(L[1] - L[2], y);
      x = y.cross(z);
      break;
    case 2:  // tibia: Y from the malleoli's midpoint to the condyles', Z towards LM
      y = (0.5 * (L[0] + L[1]) - 0.5 * (L[2] + L[3])).normalized();
      z = Orthogonalised(L[2] - L[3], y);
      x = y.cross(z);
      break;
    default:  // foot: X from the heel to the metatarsal heads, Z towards MT5
      x = (0.5 * (L[1] + L[2]) - L[0]).normalized();
      z = Orthogonalised(L[2] - L[1], x);
      y = z.cross(x);
      break;
  }
  Mat3 R_BA;
  R_BA.col(0) = x;
  R_BA.col(1) = y;
  R_BA.col(2) = z;
  return R_BA;
}

std::vector<Vec3> OmcLandmarks(const mjModel* model, std::size_t segment) {
  OmcLandmarkNames(segment);  // range check
  const int shank = mj_name2id(model, mjOBJ_BODY, "shank"),
            foot = mj_name2id(model, mjOBJ_BODY, "foot");
  if (shank < 0 || foot < 0)
    throw std::invalid_argument("OMC landmarks: the model has no 'shank' or 'foot' body");
  return ScaledLandmarks(segment, LegOf(model, shank, foot));
}

std::vector<OmcAdjacentDof> OmcAdjacentDofs(std::size_t segment) {
  // Normative peak excursions in level walking from the standing posture (docs/omc.md).
  constexpr OmcAdjacentDof kHipFlex{"hip_flexion", 30.0}, kHipAdd{"hip_adduction", 10.0},
      kHipRot{"hip_rotation", 10.0}, kKneeFlex{"knee_flexion", 60.0},
      kAnkleFlex{"ankle_flexion", 20.0}, kAnkleAdd{"ankle_adduction", 10.0},
      kAnkleRot{"ankle_rotation", 10.0};
  switch (segment) {
    case 0:
      return {kHipFlex, kHipAdd, kHipRot};
    case 1:
      return {kHipFlex, kHipAdd, kHipRot, kKneeFlex};
    case 2:
      return {kKneeFlex, kAnkleFlex};
    case 3:
      return {kAnkleFlex, kAnkleAdd, kAnkleRot};
  }
  throw std::out_of_range(fmt::format("OMC segment {}: there are {}", segment, kOmcNumSegments));
}

OmcSubjectDraw DrawOmcSubject(const OmcParams& params, std::uint64_t subject_seed) {
  params.Validate();
  OmcSubjectDraw d;
  const auto nm = static_cast<std::size_t>(params.markers_per_cluster);
  for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
    const std::string seg = kOmcSegments[s];
    Rng lm(DeriveSeed(subject_seed, "omc/landmarks/" + seg));
    for (std::size_t k = 0; k < OmcLandmarkNames(s).size(); ++k) {
      const Vec3 u = UniformUnitVector(lm);
      const double len_m = 1e-3 * lm.Uniform(params.landmark_min_mm, params.landmark_max_mm);
      d.landmark_error_B[s].push_back(len_m * u);
    }
    // a_j = peak w_j u_j / range_j with weights w_j uniform in [0.5, 1] normalised to sum 1: the
    // displacement is at most `peak` while every |theta_j| <= range_j.
    Rng sta(DeriveSeed(subject_seed, "omc/sta/" + seg));
    const std::vector<OmcAdjacentDof> dofs = OmcAdjacentDofs(s);
    auto coefficients = [&](double peak) {
      std::vector<double> w(dofs.size());
      double sum = 0.0;
      for (double& v : w) sum += (v = sta.Uniform(0.5, 1.0));
      std::vector<Vec3> c;
      for (std::size_t j = 0; j < dofs.size(); ++j) {
        const Vec3 u = UniformUnitVector(sta);
        c.push_back(peak * (w[j] / sum) * u / rfu::DegToRad(dofs[j].range_deg));
      }
      return c;
    };
    const OmcSegmentParams& p = params.Segment(s);
    d.sta_rotation[s] = coefficients(rfu::DegToRad(p.sta_deg));
    d.sta_translation[s] = coefficients(1e-3 * p.sta_mm);
    d.sta_marker[s].assign(dofs.size(), std::vector<Vec3>(nm, Vec3::Zero()));
    for (std::size_t k = 0; k < nm; ++k) {
      const std::vector<Vec3> c = coefficients(1e-3 * p.nonrigid_mm);
      for (std::size_t j = 0; j < dofs.size(); ++j) d.sta_marker[s][j][k] = c[j];
    }
  }
  return d;
}

OmcSummary StreamOmc(const OmcParams& params, const OmcTrialSpec& spec,
                     const std::function<void(const OmcFrame&)>& row) {
  params.Validate();
  if (!spec.model) throw std::invalid_argument("OMC trial: no model");
  if (!spec.position) throw std::invalid_argument("OMC trial: no position callback");
  if (!(spec.duration_s >= 0.0) || !std::isfinite(spec.duration_s)) {
    throw std::invalid_argument(
        fmt::format("OMC trial: duration {} s: must be finite and >= 0", spec.duration_s));
  }
  const mjModel* m0 = spec.model;
  std::array<int, kOmcNumSegments> body{};
  for (std::size_t s = 0; s < kOmcNumSegments; ++s)
    body[s] = RequireId(m0, spec.model_file, mjOBJ_BODY, kOmcSegments[s]);
  std::array<int, kOmcNumAngles> angle_adr{};
  for (std::size_t j = 0; j < kOmcNumAngles; ++j)
    angle_adr[j] = m0->jnt_qposadr[RequireId(m0, spec.model_file, mjOBJ_JOINT, kAngleJoints[j])];
  std::array<std::vector<int>, kOmcNumSegments> dof_adr;
  for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
    for (const OmcAdjacentDof& a : OmcAdjacentDofs(s))
      dof_adr[s].push_back(m0->jnt_qposadr[RequireId(m0, spec.model_file, mjOBJ_JOINT, a.joint)]);
  }
  const Leg leg = LegOf(m0, body[2], body[3]);
  const double scale = leg.scale;

  OmcSummary out;
  out.subject = spec.subject ? *spec.subject : DrawOmcSubject(params, spec.subject_seed);
  const OmcSubjectDraw& d = out.subject;
  const auto nm = static_cast<std::size_t>(params.markers_per_cluster);
  std::array<std::vector<Vec3>, kOmcNumSegments> ref_B;  // the cluster in the standing posture
  std::array<Vec3, kOmcNumSegments> centre_B;
  std::array<Mat3, kOmcNumSegments> R_BA;
  for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
    if (d.landmark_error_B[s].size() != OmcLandmarkNames(s).size() ||
        d.sta_rotation[s].size() != dof_adr[s].size() ||
        d.sta_translation[s].size() != dof_adr[s].size() ||
        d.sta_marker[s].size() != dof_adr[s].size() ||
        std::any_of(d.sta_marker[s].begin(), d.sta_marker[s].end(),
                    [&](const std::vector<Vec3>& v) { return v.size() != nm; })) {
      throw std::invalid_argument(
          fmt::format("OMC trial: the subject's draw does not fit segment '{}' ({} markers)",
                      kOmcSegments[s], nm));
    }
    const Cluster c = NominalCluster(s);
    centre_B[s] = scale * c.centre_B;
    const double radius = scale * params.Segment(s).cluster_radius_m;
    for (std::size_t k = 0; k < nm; ++k) {
      ref_B[s].push_back(centre_B[s] +
                         MarkerOffset(c, radius, static_cast<int>(k), static_cast<int>(nm)));
    }
    const std::vector<Vec3> truth = ScaledLandmarks(s, leg);
    std::vector<Vec3> misplaced = truth;
    for (std::size_t k = 0; k < truth.size(); ++k) misplaced[k] += d.landmark_error_B[s][k];
    // The error relative to the error-free frame (which is B itself, by construction).
    R_BA[s] = AnatomicalFrame(s, truth).transpose() * AnatomicalFrame(s, misplaced);
    out.frame_error_deg[s] = rfu::RadToDeg(rfu::RotationAngle(rfu::QuatFromMatrix(R_BA[s])));
  }

  const std::size_t n =
      static_cast<std::size_t>(std::floor(spec.duration_s * params.rate_hz + 1e-9)) + 1;
  const MjModelPtr model = KinematicsOnlyModel(m0);
  const MjDataPtr data(mj_makeData(model.get()));
  std::vector<double> q(static_cast<std::size_t>(model->nq), 0.0);
  const double sigma_m = 1e-3 * params.marker_noise_mm;
  const std::size_t channels = kOmcNumSegments * nm * 3;  // (s * nm + k) * 3 + axis
  // The markers of frame i (channels values, noise added) and the hinge angles there.
  auto frame_at = [&](std::size_t i, Rng& noise, double* coords, double* truth_deg) {
    spec.position(static_cast<double>(i) / params.rate_hz, q.data());
    std::copy(q.begin(), q.end(), data->qpos);
    mj_kinematics(model.get(), data.get());
    for (std::size_t j = 0; j < kOmcNumAngles; ++j) {
      const double v = rfu::RadToDeg(q[static_cast<std::size_t>(angle_adr[j])]);
      truth_deg[j] = j == kKneeFlexionColumn ? -v : v;
    }
    for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
      const double* xm = data->xmat + 9 * body[s];
      Mat3 R_WB;
      R_WB << MatrixRow(xm, 0).transpose(), MatrixRow(xm, 1).transpose(),
          MatrixRow(xm, 2).transpose();
      const Vec3 p_WB(data->xpos[3 * body[s]], data->xpos[3 * body[s] + 1],
                      data->xpos[3 * body[s] + 2]);
      Vec3 r_D = Vec3::Zero(), d_B = Vec3::Zero();
      for (std::size_t j = 0; j < dof_adr[s].size(); ++j) {
        const double th = q[static_cast<std::size_t>(dof_adr[s][j])];
        r_D += d.sta_rotation[s][j] * th;
        d_B += d.sta_translation[s][j] * th;
      }
      const Mat3 R_D = rfu::QuatFromRotationVector(r_D).toRotationMatrix();
      for (std::size_t k = 0; k < nm; ++k) {
        Vec3 e_B = Vec3::Zero();
        for (std::size_t j = 0; j < dof_adr[s].size(); ++j)
          e_B += d.sta_marker[s][j][k] * q[static_cast<std::size_t>(dof_adr[s][j])];
        const Vec3 m_B = centre_B[s] + d_B + R_D * (ref_B[s][k] - centre_B[s]) + e_B;
        const Vec3 m_W = p_WB + R_WB * m_B;
        for (int a = 0; a < 3; ++a) {
          const double e = sigma_m > 0.0 ? sigma_m * noise.Normal() : 0.0;
          coords[(s * nm + k) * 3 + static_cast<std::size_t>(a)] = m_W(a) + e;
        }
      }
    }
  };
  // The marker noise of frame i comes from the stream of its block of kOmcNoiseBlockFrames, so that
  // any frame's noise can be drawn without drawing every frame before it.
  auto noise_of_block = [&](std::size_t block) {
    return Rng(DeriveSeed(spec.trial_seed, fmt::format("omc/noise/{}", block)));
  };

  std::vector<double> coords(channels), filtered(channels);
  std::array<double, kOmcNumAngles> truth{};
  std::optional<rfu::ZeroLagStream> lowpass;
  if (params.lowpass_hz > 0.0) {
    // The filter's end line needs the last frame first: its block's stream, drawn up to it.
    Rng tail = noise_of_block((n - 1) / kOmcNoiseBlockFrames);
    if (sigma_m > 0.0) {
      for (std::size_t k = 0; k < ((n - 1) % kOmcNoiseBlockFrames) * channels; ++k)
        tail.SkipNormal();
    }
    frame_at(n - 1, tail, coords.data(), truth.data());
    lowpass.emplace(channels, n, coords, params.rate_hz, params.lowpass_hz, params.lowpass_passes,
                    params.reflected_frames);
  }

  std::vector<Vec3> meas(nm);
  std::vector<RigidFitter> fitters;
  for (std::size_t s = 0; s < kOmcNumSegments; ++s) fitters.emplace_back(ref_B[s]);
  std::array<double, kOmcNumAngles> ss{};
  std::deque<std::array<double, kOmcNumAngles>> truth_due;  // of the frames not yet fitted
  std::array<Quat, kOmcNumSegments> q_WB_prev;  // each cluster's fitted rotation, last frame
  OmcFrame f;
  auto fit = [&](const double* markers) {
    f.t_s = static_cast<double>(out.frames) / params.rate_hz;
    f.truth_deg = truth_due.front();
    truth_due.pop_front();
    std::array<Quat, kOmcNumSegments> q_WA;
    for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
      for (std::size_t k = 0; k < nm; ++k) {
        const double* c = markers + (s * nm + k) * 3;
        meas[k] = Vec3(c[0], c[1], c[2]);
      }
      // From the previous frame's rotation (the first frame from scratch).
      const RigidFit r = out.frames > 0 ? fitters[s].Fit(meas, q_WB_prev[s]) : fitters[s].Fit(meas);
      // The clusters are well conditioned by construction: a failed fit is a bug, not data.
      if (!r.ok) throw std::logic_error("OMC: rigid fit failed (non-finite markers?)");
      out.max_fit_rms_mm[s] = std::max(out.max_fit_rms_mm[s], 1e3 * r.rms_m);
      q_WB_prev[s] = rfu::QuatFromMatrix(r.R);
      q_WA[s] = rfu::QuatFromMatrix(r.R * R_BA[s]);
    }
    double* a = f.angles_deg.data();
    JointDeg(rfu::Joint::kHip, q_WA[0], q_WA[1], a);
    JointDeg(rfu::Joint::kKnee, q_WA[1], q_WA[2], a + 3);
    JointDeg(rfu::Joint::kAnkle, q_WA[2], q_WA[3], a + 6);
    for (std::size_t j = 0; j < kOmcNumAngles; ++j)
      ss[j] += std::pow(WrapDeg(a[j] - f.truth_deg[j]), 2);
    ++out.frames;
    if (row) row(f);
  };
  Rng noise = noise_of_block(0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && i % kOmcNoiseBlockFrames == 0) noise = noise_of_block(i / kOmcNoiseBlockFrames);
    frame_at(i, noise, coords.data(), truth.data());
    truth_due.push_back(truth);
    if (!lowpass) {
      fit(coords.data());
      continue;
    }
    lowpass->Push(coords.data());
    while (lowpass->Pop(filtered.data())) fit(filtered.data());
  }
  if (out.frames != n) throw std::logic_error("OMC: the low-pass kept frames back");
  for (std::size_t j = 0; j < kOmcNumAngles; ++j)
    out.rmse_deg[j] = std::sqrt(ss[j] / static_cast<double>(n));
  return out;
}

OmcTrial SimulateOmc(const OmcParams& params, const OmcTrialSpec& spec) {
  OmcTrial t;
  static_cast<OmcSummary&>(t) = StreamOmc(params, spec, [&](const OmcFrame& f) {
    t.t_s.push_back(f.t_s);
    t.angles_deg.push_back(f.angles_deg);
    t.truth_deg.push_back(f.truth_deg);
  });
  return t;
}

OmcTrialOutput WriteOmcTrial(const OmcParams& params, const OmcTrialSpec& spec,
                             const fs::path& trial_dir, TableOutput& tables) {
  std::vector<std::string> cols = {"t_s"};
  const std::vector<std::string> angle_cols = JointAngleColumns();
  cols.insert(cols.end(), angle_cols.begin(), angle_cols.end());
  std::unique_ptr<TableSink> sink;
  std::vector<double> row(cols.size());
  // Each frame's row goes to the table as soon as it is fitted (nothing of the trial is kept). The
  // table opens with the first frame, after the parameters, the model and the subject's draw have
  // been checked: a refused trial leaves no file behind.
  const OmcSummary trial = StreamOmc(params, spec, [&](const OmcFrame& f) {
    if (!sink) sink = tables.Open(trial_dir / "omc_angles.csv", cols);
    row[0] = f.t_s;
    std::copy(f.angles_deg.begin(), f.angles_deg.end(), row.begin() + 1);
    sink->Row(row);
  });
  if (!sink) sink = tables.Open(trial_dir / "omc_angles.csv", cols);  // (every trial has a frame)
  sink->Close();
  OmcTrialOutput out;
  out.samples = trial.frames;
  out.rmse_deg = trial.rmse_deg;
  nlohmann::json segments = nlohmann::json::object();
  for (std::size_t s = 0; s < kOmcNumSegments; ++s) {
    segments[kOmcSegments[s]] = {{"anatomical_frame_error_deg", trial.frame_error_deg[s]},
                                 {"max_fit_rms_mm", trial.max_fit_rms_mm[s]}};
  }
  nlohmann::json rmse = nlohmann::json::object();
  for (std::size_t j = 0; j < kOmcNumAngles; ++j) rmse[angle_cols[j]] = trial.rmse_deg[j];
  out.record = {{"rate_hz", params.rate_hz},
                {"samples", out.samples},
                {"segments", segments},
                {"rmse_against_truth_deg", rmse}};
  return out;
}

}  // namespace simgen
