// The virtual optical reference (simgen/output/omc.h): the Soderkvist-Wedin fit recovers planted
// motions, the zero-lag Butterworth has its closed-form gain, the anatomical frames are the ISB
// constructions, an error-free OMC reproduces the hinge angles, a planted landmark error gives its
// known angle offset, the seeds decide every draw, long trials filter in windows to the whole
// trial's values, and Validate() names the field.

#include "simgen/output/omc.h"

#include <Eigen/SVD>
#include <cmath>
#include <numbers>

#include "dataset/csv.h"
#include "dataset/table_store.h"
#include "rfu/euler.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/kinds/walking.h"
#include "simgen/motion/walking_motion.h"
#include "simgen/motion/walking_population.h"
#include "simgen/output/hdf5_tables.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfu::Mat3;
using rfu::Quat;
using rfu::Vec3;
using ::testing::HasSubstr;

const fs::path kModel = fs::path(rfulab::kModelsDir) / "lower_limb.xml";
constexpr double kPi = std::numbers::pi;

// Exact arithmetic up to rounding: a fit, a frame or a Cardan decomposition of exact data.
constexpr double kExactTol = 1e-12;
// Degrees after mj_kinematics, SVD and Cardan of a whole chain: a few hundred ulps of 180 deg.
constexpr double kExactDegTol = 1e-9;

Mat3 RandomRotation(simgen::Rng& rng) {
  const Vec3 axis(rng.Normal(), rng.Normal(), rng.Normal());
  return rfu::QuatFromAxisAngle(axis, rng.Uniform(-kPi, kPi)).toRotationMatrix();
}

double AngleOf(const Mat3& R) { return rfu::RotationAngle(rfu::QuatFromMatrix(R)); }

// ---------------------------------------------------------------- Soderkvist & Wedin fit

TEST(OmcFit, RecoversAPlantedRotationAndTranslationFromNoiselessMarkers) {
  simgen::Rng rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 3 + trial % 6;
    std::vector<Vec3> ref, meas;
    const Mat3 R = RandomRotation(rng);
    const Vec3 p(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-2, 2));
    for (int k = 0; k < n; ++k) {
      ref.emplace_back(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1));
      meas.push_back(R * ref.back() + p);
    }
    const simgen::RigidFit fit = simgen::FitRigidMotion(ref, meas);
    ASSERT_TRUE(fit.ok);
    EXPECT_LT(AngleOf(R.transpose() * fit.R), kExactTol) << n << " markers";
    EXPECT_TRUE(rfutest::VecNear(fit.p, p, kExactTol));
    EXPECT_LT(fit.rms_m, kExactTol);
    EXPECT_NEAR(fit.R.determinant(), 1.0, kExactTol);
  }
}

TEST(OmcFit, PlanarMarkersGiveTheRotationNotItsMirrorImage) {
  // Coplanar points are fitted exactly by the rotation and by a reflection; the SVD's det
  // correction must return the rotation.
  simgen::Rng rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 R = RandomRotation(rng);
    std::vector<Vec3> ref = {Vec3(0.05, 0, 0), Vec3(0, 0.06, 0), Vec3(-0.04, 0.01, 0),
                             Vec3(0.01, -0.05, 0)};
    std::vector<Vec3> meas;
    for (const Vec3& a : ref) meas.push_back(R * a);
    const simgen::RigidFit fit = simgen::FitRigidMotion(ref, meas);
    ASSERT_TRUE(fit.ok);
    EXPECT_LT(AngleOf(R.transpose() * fit.R), kExactTol);
    EXPECT_NEAR(fit.R.determinant(), 1.0, kExactTol);
  }
}

TEST(OmcFit, DegradesGracefullyWithNoise) {
  // Isotropic noise sigma on n markers: E[sum of squared residuals] = (3n - 6) sigma^2, and the
  // rotation error scales with sigma / radius.
  simgen::Rng rng(3);
  const int n = 4;
  const std::vector<Vec3> ref = {Vec3(0.06, 0, 0.01), Vec3(0, 0.06, -0.01), Vec3(-0.06, 0, 0.01),
                                 Vec3(0, -0.06, -0.01)};
  auto run = [&](double sigma, double* mean_ss, double* rms_angle) {
    const int trials = 4000;
    double ss = 0, aa = 0;
    for (int t = 0; t < trials; ++t) {
      const Mat3 R = RandomRotation(rng);
      const Vec3 p(1, 2, 3);
      std::vector<Vec3> meas;
      for (const Vec3& a : ref)
        meas.push_back(R * a + p + sigma * Vec3(rng.Normal(), rng.Normal(), rng.Normal()));
      const simgen::RigidFit fit = simgen::FitRigidMotion(ref, meas);
      ss += n * fit.rms_m * fit.rms_m;
      aa += std::pow(AngleOf(R.transpose() * fit.R), 2);
    }
    *mean_ss = ss / trials;
    *rms_angle = std::sqrt(aa / trials);
  };
  double ss1, a1, ss2, a2;
  run(0.3e-3, &ss1, &a1);
  run(0.6e-3, &ss2, &a2);
  // 4000 trials of a chi-square with 6 degrees of freedom: relative SD of the mean 0.9 %.
  EXPECT_NEAR(ss1 / ((3 * n - 6) * 0.3e-3 * 0.3e-3), 1.0, 0.04);
  EXPECT_NEAR(a2 / a1, 2.0, 0.1);    // linear in the noise
  EXPECT_LT(a1, 3 * 0.3e-3 / 0.06);  // of order sigma / radius
  EXPECT_GT(a1, 0.3 * 0.3e-3 / 0.06);
}

// The least-squares rotation by the SVD, written out (Soderkvist & Wedin 1993): what the fitter's
// Newton polar factor must equal.
Mat3 SvdFitRotation(const std::vector<Vec3>& ref, const std::vector<Vec3>& meas) {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  for (std::size_t k = 0; k < ref.size(); ++k) a += ref[k], b += meas[k];
  a /= static_cast<double>(ref.size());
  b /= static_cast<double>(ref.size());
  Mat3 C = Mat3::Zero();
  for (std::size_t k = 0; k < ref.size(); ++k) C += (meas[k] - b) * (ref[k] - a).transpose();
  const Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 UVt = svd.matrixU() * svd.matrixV().transpose();
  const Vec3 d(1.0, 1.0, UVt.determinant() < 0.0 ? -1.0 : 1.0);
  return svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
}

TEST(OmcFit, OneReferenceFitterGivesTheSvdRotationForNoisyMirroredAndPlanarMarkers) {
  simgen::Rng rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + trial % 6;
    std::vector<Vec3> ref;
    for (int k = 0; k < n; ++k)
      ref.emplace_back(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1));
    if (trial % 5 == 1) {
      for (Vec3& a : ref) a.z() = 0.0;  // planar: a rank-2 cross-covariance
    }
    const simgen::RigidFitter fitter(ref);
    ASSERT_TRUE(fitter.ok());
    const Mat3 R = RandomRotation(rng);
    // Noise up to the cluster's size (an ill-fitting cluster), or a mirror image (det C < 0).
    const double sigma = trial % 3 == 0 ? 0.0 : trial % 3 == 1 ? 0.003 : 0.05;
    std::vector<Vec3> meas;
    for (const Vec3& a : ref) {
      const Vec3 m = trial % 7 == 3 ? Vec3(-a.x(), a.y(), a.z()) : a;
      meas.push_back(R * m + Vec3(1, 2, 3) +
                     sigma * Vec3(rng.Normal(), rng.Normal(), rng.Normal()));
    }
    const simgen::RigidFit fit = fitter.Fit(meas);
    ASSERT_TRUE(fit.ok);
    const Mat3 want = SvdFitRotation(ref, meas);
    EXPECT_LT((fit.R - want).norm(), kExactTol) << trial;
    EXPECT_NEAR(fit.R.determinant(), 1.0, kExactTol);
    const simgen::RigidFit once = simgen::FitRigidMotion(ref, meas);
    EXPECT_EQ(once.R, fit.R);  // the one-shot function is the fitter
    EXPECT_EQ(once.p, fit.p);
    // From a nearby rotation (the previous frame's, 2 degrees off) and from a far one (130 degrees,
    // where Newton's method may not reach the maximum and the fitter must fall back): the same.
    for (const double off_rad : {0.035, 2.27}) {
      const rfu::Quat near_R =
          rfu::Quat(R) * rfu::QuatFromRotationVector(off_rad * Vec3(0.6, -0.8, 0.0));
      const simgen::RigidFit hinted = fitter.Fit(meas, near_R);
      ASSERT_TRUE(hinted.ok);
      EXPECT_LT((hinted.R - want).norm(), kExactTol) << trial << " hint " << off_rad;
      EXPECT_LT((hinted.p - fit.p).norm(), kExactTol) << trial;
    }
  }
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  EXPECT_FALSE(simgen::RigidFitter(line).ok());
  EXPECT_FALSE(simgen::RigidFitter(line).Fit(line).ok);
}

TEST(OmcFit, RefusesTooFewCollinearOrNonFiniteMarkers) {
  const std::vector<Vec3> two = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_FALSE(simgen::FitRigidMotion(two, two).ok);
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  EXPECT_FALSE(simgen::FitRigidMotion(line, line).ok);
  std::vector<Vec3> bad = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::vector<Vec3> good = bad;
  bad[1].x() = std::nan("");
  EXPECT_FALSE(simgen::FitRigidMotion(good, bad).ok);
  EXPECT_FALSE(simgen::FitRigidMotion(good, two).ok);
}

// ---------------------------------------------------------------- zero-lag Butterworth

// Amplitude and in-phase share of the steady response to sin(2 pi f t), by least squares over the
// middle of a 40 s signal (far from the ends and the filter's transients).
void Response(double f_hz, double fs_hz, double fc_hz, int passes, double* gain, double* quad) {
  const int n = static_cast<int>(40 * fs_hz);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = std::sin(2 * kPi * f_hz * i / fs_hz);
  rfu::ZeroLagButterworth(&x, fs_hz, fc_hz, passes, 6);
  double s = 0, c = 0, ss = 0, cc = 0;
  for (int i = n / 4; i < 3 * n / 4; ++i) {
    const double a = 2 * kPi * f_hz * i / fs_hz;
    s += x[static_cast<std::size_t>(i)] * std::sin(a);
    c += x[static_cast<std::size_t>(i)] * std::cos(a);
    ss += std::sin(a) * std::sin(a);
    cc += std::cos(a) * std::cos(a);
  }
  *gain = s / ss;
  *quad = c / cc;
}

TEST(OmcFilter, SinusoidsPassWithTheZeroLagButterworthGainAndNoPhase) {
  constexpr double kFs = 100, kFc = 6;
  // The closed form: -3 dB at the cutoff for one and two bidirectional passes.
  EXPECT_NEAR(rfu::ZeroLagButterworthGain(kFc, kFs, kFc, 1), std::sqrt(0.5), 1e-14);
  EXPECT_NEAR(rfu::ZeroLagButterworthGain(kFc, kFs, kFc, 2), std::sqrt(0.5), 1e-14);
  EXPECT_NEAR(rfu::ZeroLagButterworthGain(0, kFs, kFc, 1), 1.0, 1e-15);
  // Per run of the 2nd-order filter |H|^2 = 1 / (1 + (tan(pi f/fs) / W_p)^4), the whole filter
  // |H|^(2 passes): check the per-pass cutoff against its definition at 1 Hz.
  const double wp = std::tan(kPi * kFc / kFs) / std::pow(std::sqrt(2.0) - 1.0, 0.25);
  EXPECT_NEAR(rfu::ZeroLagButterworthGain(1, kFs, kFc, 1),
              1.0 / (1.0 + std::pow(std::tan(kPi / kFs) / wp, 4)), 1e-15);
  for (int passes : {1, 2}) {
    for (double f : {0.5, 1.0, 3.0, 6.0, 9.0, 15.0, 30.0}) {
      double g, quad;
      Response(f, kFs, kFc, passes, &g, &quad);
      // The steady state is exact up to the least-squares window's leakage (zero: whole periods
      // up to 1e-12) and rounding.
      EXPECT_NEAR(g, rfu::ZeroLagButterworthGain(f, kFs, kFc, passes), 1e-9)
          << f << " Hz, " << passes << " passes";
      EXPECT_NEAR(quad, 0.0, 1e-9) << "zero lag: no quadrature part at " << f << " Hz";
    }
  }
  double g;
  double quad;
  Response(1.0, kFs, kFc, 1, &g, &quad);
  EXPECT_GT(g, 0.999);  // gait's fundamental passes
  Response(20.0, kFs, kFc, 1, &g, &quad);
  EXPECT_LT(g, 0.02);  // well above the cutoff: attenuated (0.0113)
}

TEST(OmcFilter, LinesPassUnchangedAndShortSignalsAreLeftAlone) {
  std::vector<double> x(500);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 3.0 - 0.01 * static_cast<double>(i);
  const std::vector<double> before = x;
  rfu::ZeroLagButterworth(&x, 100, 6);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], before[i], 1e-12) << i;
  std::vector<double> one = {5.0};
  rfu::ZeroLagButterworth(&one, 100, 6);
  EXPECT_EQ(one[0], 5.0);
}

TEST(OmcFilter, RefusesACutoffAtOrAboveNyquist) {
  std::vector<double> x(10, 1.0);
  EXPECT_THROW(rfu::ZeroLagButterworth(&x, 100, 50), std::invalid_argument);
  EXPECT_THROW(rfu::ZeroLagButterworth(&x, 100, 0), std::invalid_argument);
  EXPECT_THROW(rfu::ZeroLagButterworth(&x, 100, 6, 0), std::invalid_argument);
  EXPECT_THROW(rfu::ZeroLagButterworth(&x, 100, 6, 1, -1), std::invalid_argument);
}

// ---------------------------------------------------------------- anatomical frames

TEST(OmcLandmarks, ErrorFreeLandmarksGiveTheBoneFrameAndFramesFollowTheirLandmarks) {
  const simgen::MjModelPtr model = simgen::LoadModel(kModel);
  simgen::Rng rng(4);
  for (std::size_t s = 0; s < simgen::kOmcNumSegments; ++s) {
    const std::vector<Vec3> L = simgen::OmcLandmarks(model.get(), s);
    ASSERT_EQ(L.size(), simgen::OmcLandmarkNames(s).size());
    EXPECT_LT(AngleOf(simgen::AnatomicalFrame(s, L)), kExactTol) << simgen::kOmcSegments[s];
    // Moving the landmarks rigidly moves the frame with them.
    const Mat3 R = RandomRotation(rng);
    std::vector<Vec3> moved;
    for (const Vec3& v : L) moved.push_back(R * v + Vec3(0.3, -0.2, 1.0));
    EXPECT_LT(AngleOf(R.transpose() * simgen::AnatomicalFrame(s, moved)), kExactTol);
  }
  // Right leg: the lateral epicondyle and malleolus are on +Z, the ASISs ahead of the PSISs.
  EXPECT_GT(simgen::OmcLandmarks(model.get(), 1)[1].z(), 0.0);
  EXPECT_GT(simgen::OmcLandmarks(model.get(), 2)[2].z(), 0.0);
  EXPECT_GT(simgen::OmcLandmarks(model.get(), 0)[0].x(),
            simgen::OmcLandmarks(model.get(), 0)[2].x());
  EXPECT_THROW(simgen::AnatomicalFrame(1, {Vec3::Zero()}), std::invalid_argument);
}

// ---------------------------------------------------------------- whole trials

// Every degree of freedom of the model moving at once, far from the null posture (pelvis
// translations and rotations included).
// kLimbDofs order.
void LimbPosture(double t, double* q) {
  for (std::size_t d = 0; d < simgen::kLimbDofs.size(); ++d) {
    const double k = static_cast<double>(d);
    const double amp = d < 3 ? 0.3 : (d == 9 ? 0.6 : 0.35);  // m or rad; knee flexes (qpos < 0)
    q[d] = amp * std::sin(2 * kPi * (0.4 + 0.13 * k) * t + 0.7 * k) - (d == 9 ? 0.7 : 0.0);
  }
}

const simgen::LimbLayout& Layout() {
  static const simgen::LimbLayout layout = [] {
    const simgen::MjModelPtr m = simgen::LoadModel(kModel);
    return simgen::LimbQposLayout(m.get(), kModel);
  }();
  return layout;
}

// qpos (the model's nq): the limb's posture and the knee's slide at knee_ap_m [m].
void PostureWithKnee(double t, double* q, double knee_ap_m) {
  std::array<double, simgen::kLimbDofs.size()> limb{};
  LimbPosture(t, limb.data());
  std::fill(q, q + Layout().nq, 0.0);
  Layout().Scatter(limb.data(), knee_ap_m, q);
}
void Posture(double t, double* q) { PostureWithKnee(t, q, 0.0); }

simgen::OmcTrialSpec Spec(const simgen::MjModelPtr& model, double duration_s = 3.0) {
  simgen::OmcTrialSpec spec;
  spec.model = model.get();
  spec.model_file = kModel;
  spec.position = Posture;
  spec.duration_s = duration_s;
  spec.subject_seed = 11;
  spec.trial_seed = 12;
  return spec;
}

class OmcTrialTest : public ::testing::Test {
 protected:
  OmcTrialTest() : model_(simgen::LoadModel(kModel)) {
    // The knee's hinges at 9..11 (the knee-only postures below set them), its slide after them.
    for (std::size_t d = 0; d < simgen::kLimbDofs.size(); ++d)
      EXPECT_EQ(model_->jnt_qposadr[mj_name2id(model_.get(), mjOBJ_JOINT, simgen::kLimbDofs[d])],
                static_cast<int>(d < 12 ? d : d + 1));
    EXPECT_EQ(Layout().knee_ap, 12);
  }
  simgen::MjModelPtr model_;
};

TEST_F(OmcTrialTest, ExactOmcReproducesTheHingeAngles) {
  const simgen::OmcTrial t = simgen::SimulateOmc(simgen::OmcParams::Exact(), Spec(model_));
  ASSERT_EQ(t.t_s.size(), 301u);  // 0 .. 3 s at 100 Hz
  double worst = 0;
  for (std::size_t i = 0; i < t.t_s.size(); ++i) {
    EXPECT_NEAR(t.t_s[i], 0.01 * static_cast<double>(i), 1e-12);
    std::array<double, simgen::kLimbDofs.size()> q{};
    LimbPosture(t.t_s[i], q.data());
    for (std::size_t j = 0; j < simgen::kOmcNumAngles; ++j) {
      // angles.csv: the hinge qpos from hip_flexion on, knee flexion negated.
      const double want = rfu::RadToDeg(q[6 + j]) * (j == 3 ? -1.0 : 1.0);
      worst = std::max(worst, std::abs(t.angles_deg[i][j] - want));
      EXPECT_EQ(t.truth_deg[i][j], want);
    }
  }
  EXPECT_LT(worst, kExactDegTol);
  for (double r : t.rmse_deg) EXPECT_LT(r, kExactDegTol);
  for (double e : t.frame_error_deg) EXPECT_LT(e, kExactDegTol);
  for (double r : t.max_fit_rms_mm) EXPECT_LT(r, 1e-9);
}

// A knee that translates (the slide, up to 8 mm) moves the shank's and foot's markers with their
// bones: the exact optical reference still gives the hinge angles, and its truth is unchanged.
TEST_F(OmcTrialTest, ExactOmcSeesATranslatingKneesBones) {
  const simgen::OmcTrial rigid = simgen::SimulateOmc(simgen::OmcParams::Exact(), Spec(model_));
  simgen::OmcTrialSpec spec = Spec(model_);
  spec.position = [](double t, double* q) {
    PostureWithKnee(t, q, 0.008 * std::sin(2 * kPi * 0.9 * t + 0.3));
  };
  const simgen::OmcTrial t = simgen::SimulateOmc(simgen::OmcParams::Exact(), spec);
  ASSERT_EQ(t.t_s.size(), rigid.t_s.size());
  for (std::size_t i = 0; i < t.t_s.size(); ++i) {
    for (std::size_t j = 0; j < simgen::kOmcNumAngles; ++j) {
      EXPECT_EQ(t.truth_deg[i][j], rigid.truth_deg[i][j]);
      EXPECT_NEAR(t.angles_deg[i][j], t.truth_deg[i][j], kExactDegTol);
    }
  }
}

TEST_F(OmcTrialTest, APlantedLandmarkErrorGivesItsKnownAngleOffset) {
  // The thigh's lateral epicondyle placed delta too far forward and the medial one delta too far
  // back: the femur frame turns about its long axis by phi = atan(2 delta / w), R_BA = Ry(phi).
  // Post-multiplying Rz Rx Ry by Ry(phi) adds phi to the hip's third (rotation) angle exactly and
  // leaves flexion and adduction alone; with the knee at its null posture the knee's rotation is
  // -phi (R = Ry(-phi)).
  const simgen::OmcParams p = simgen::OmcParams::Exact();
  simgen::OmcSubjectDraw draw = simgen::DrawOmcSubject(p, 1);
  const double delta = 0.008;
  draw.landmark_error_B[1][1] = Vec3(delta, 0, 0);
  draw.landmark_error_B[1][2] = Vec3(-delta, 0, 0);
  const std::vector<Vec3> L = simgen::OmcLandmarks(model_.get(), 1);
  const double w = (L[1] - L[2]).norm();
  const double phi_deg = rfu::RadToDeg(std::atan(2 * delta / w));
  simgen::OmcTrialSpec spec = Spec(model_);
  spec.subject = &draw;
  spec.position = [](double t, double* q) {
    Posture(t, q);
    for (std::size_t d = 9; d < 12; ++d) q[d] = 0.0;  // knee at its null posture
  };
  const simgen::OmcTrial t = simgen::SimulateOmc(p, spec);
  EXPECT_NEAR(t.frame_error_deg[1], phi_deg, 1e-9);
  for (std::size_t i = 0; i < t.t_s.size(); ++i) {
    const auto& a = t.angles_deg[i];
    const auto& truth = t.truth_deg[i];
    EXPECT_NEAR(a[0], truth[0], kExactDegTol);
    EXPECT_NEAR(a[1], truth[1], kExactDegTol);
    EXPECT_NEAR(a[2], truth[2] + phi_deg, kExactDegTol);
    EXPECT_NEAR(a[3], 0.0, kExactDegTol);
    EXPECT_NEAR(a[4], 0.0, kExactDegTol);
    EXPECT_NEAR(a[5], -phi_deg, kExactDegTol);
    for (std::size_t j = 6; j < 9; ++j) EXPECT_NEAR(a[j], truth[j], kExactDegTol);  // ankle
  }
  EXPECT_NEAR(t.rmse_deg[2], phi_deg, kExactDegTol);
}

TEST_F(OmcTrialTest, TheSameSeedsGiveTheSameAnglesAndTheSubjectSeedTheSameDraws) {
  const simgen::OmcParams p = simgen::OmcParams::Realistic();
  const simgen::OmcTrial a = simgen::SimulateOmc(p, Spec(model_));
  const simgen::OmcTrial b = simgen::SimulateOmc(p, Spec(model_));
  ASSERT_EQ(a.angles_deg.size(), b.angles_deg.size());
  for (std::size_t i = 0; i < a.angles_deg.size(); ++i) EXPECT_EQ(a.angles_deg[i], b.angles_deg[i]);
  // Another trial of the subject: new noise, the same landmark errors and STA.
  simgen::OmcTrialSpec other_trial = Spec(model_);
  other_trial.trial_seed = 13;
  const simgen::OmcTrial c = simgen::SimulateOmc(p, other_trial);
  EXPECT_EQ(c.frame_error_deg, a.frame_error_deg);
  EXPECT_NE(c.angles_deg[100], a.angles_deg[100]);
  simgen::OmcTrialSpec other_subject = Spec(model_);
  other_subject.subject_seed = 14;
  EXPECT_NE(simgen::SimulateOmc(p, other_subject).frame_error_deg, a.frame_error_deg);
  // Turning the noise off leaves the subject's draws as they were.
  simgen::OmcParams quiet = p;
  quiet.marker_noise_mm = 0.0;
  EXPECT_EQ(simgen::SimulateOmc(quiet, Spec(model_)).frame_error_deg, a.frame_error_deg);
}

TEST_F(OmcTrialTest, EachErrorAloneMovesTheAnglesByAPlausibleAmount) {
  const simgen::OmcTrial exact = simgen::SimulateOmc(simgen::OmcParams::Exact(), Spec(model_));
  auto worst_rmse = [&](const simgen::OmcParams& p) {
    const simgen::OmcTrial t = simgen::SimulateOmc(p, Spec(model_));
    return *std::max_element(t.rmse_deg.begin(), t.rmse_deg.end());
  };
  // The noise's share of the error: the angles with it minus those without (the filter's own
  // attenuation of the motion cancels).
  auto noise_rms = [&](double lowpass_hz) {
    simgen::OmcParams p = simgen::OmcParams::Exact();
    p.lowpass_hz = lowpass_hz;
    const simgen::OmcTrial quiet = simgen::SimulateOmc(p, Spec(model_));
    p.marker_noise_mm = 0.3;
    const simgen::OmcTrial noisy = simgen::SimulateOmc(p, Spec(model_));
    double ss = 0;
    for (std::size_t i = 0; i < quiet.angles_deg.size(); ++i) {
      for (std::size_t j = 0; j < simgen::kOmcNumAngles; ++j)
        ss += std::pow(noisy.angles_deg[i][j] - quiet.angles_deg[i][j], 2);
    }
    return std::sqrt(ss / static_cast<double>(quiet.angles_deg.size() * simgen::kOmcNumAngles));
  };
  // 0.3 mm on clusters of 4-6 cm radius: about a tenth of a degree unfiltered; the 6 Hz filter
  // keeps about 12 % of the white noise's power (its noise bandwidth over the 50 Hz Nyquist band).
  const double raw = noise_rms(0.0);
  EXPECT_GT(raw, 0.03);
  EXPECT_LT(raw, 0.5);
  EXPECT_LT(noise_rms(6.0), 0.5 * raw);
  simgen::OmcParams lm = simgen::OmcParams::Exact();
  lm.landmark_min_mm = 5.0;
  lm.landmark_max_mm = 10.0;
  const double landmark = worst_rmse(lm);
  EXPECT_GT(landmark, 0.5);  // 5-10 mm over 7-25 cm landmark spans: degrees
  EXPECT_LT(landmark, 20.0);
  simgen::OmcParams sta = simgen::OmcParams::Exact();
  sta.thigh = simgen::OmcParams().thigh;
  const simgen::OmcTrial st = simgen::SimulateOmc(sta, Spec(model_));
  EXPECT_GT(st.rmse_deg[0] + st.rmse_deg[1] + st.rmse_deg[2], 0.3);  // the thigh's STA: the hip
  for (std::size_t j = 6; j < 9; ++j) EXPECT_LT(st.rmse_deg[j], kExactDegTol);  // not the ankle
  EXPECT_GT(st.max_fit_rms_mm[1], 0.1);  // the non-rigid part deforms the cluster
  EXPECT_LT(exact.max_fit_rms_mm[1], 1e-9);
}

TEST_F(OmcTrialTest, WritesOmcAnglesWithTheColumnsOfAnglesCsv) {
  rfutest::TempDir dir;
  const simgen::OmcTrialOutput out =
      simgen::WriteOmcTrial(simgen::OmcParams::Realistic(), Spec(model_, 2.0), dir.path());
  EXPECT_EQ(out.samples, 201u);
  const dataset::Table table = dataset::ReadTable(dir / "omc_angles.csv");
  std::vector<std::string> want = {"t_s"};
  for (const auto& c : simgen::JointAngleColumns()) want.push_back(c);
  EXPECT_EQ(table.columns, want);
  EXPECT_EQ(table.Col("t_s").size(), 201u);
  EXPECT_NEAR(table.Col("t_s")[200], 2.0, 1e-12);
  EXPECT_TRUE(out.record.contains("rmse_against_truth_deg"));
  EXPECT_TRUE(out.record.at("segments").contains("thigh"));
}

TEST_F(OmcTrialTest, WritesTheSameTableIntoADatasetsHdf5File) {
  rfutest::TempDir dir;
  const fs::path trial = dir / "trials" / "s01_t1";
  fs::create_directories(trial);
  simgen::WriteOmcTrial(simgen::OmcParams::Realistic(), Spec(model_, 1.0), trial);
  dataset::StorageOptions options;
  options.format = dataset::StorageFormat::kHdf5;
  rfutest::TempDir h5dir;
  nlohmann::json manifest;
  {
    simgen::Hdf5Tables tables(h5dir.path(), options);
    simgen::WriteOmcTrial(simgen::OmcParams::Realistic(), Spec(model_, 1.0),
                          h5dir / "trials/s01_t1", tables);
    tables.Finish(&manifest);
  }
  const dataset::TableStore store(
      h5dir.path(), dataset::ReadStorage(manifest, h5dir.path(), h5dir / "manifest.json"));
  ASSERT_TRUE(store.Has("trials/s01_t1/omc_angles"));
  const dataset::Table h5 = store.Read("trials/s01_t1/omc_angles");
  const dataset::Table csv = dataset::ReadTable(trial / "omc_angles.csv");
  EXPECT_EQ(h5.columns, csv.columns);
  ASSERT_EQ(h5.rows(), csv.rows());
  for (std::size_t c = 0; c < csv.columns.size(); ++c) {
    for (std::size_t i = 0; i < csv.rows(); ++i)  // CSV: 17 significant digits, round trip exact
      EXPECT_EQ(h5.values[c][i], csv.values[c][i]) << csv.columns[c] << " " << i;
  }
}

TEST_F(OmcTrialTest, RealisticOmcOfAWalkingTrialHasDegreeSizedErrors) {
  // The OMC of real gait (the walking scenario's motion): errors of the order the literature
  // reports for skin markers (a few degrees; flexion best), none of them zero.
  const std::vector<simgen::Subject> subjects =
      simgen::MakePopulation(1, simgen::WalkingParams{}, 5);
  simgen::WalkingParams wp;
  wp.static_s = 1;
  wp.functional_s = 1;
  wp.hip_abduction_s = 1;
  wp.transition_s = 1;
  const simgen::WalkingMotion motion(subjects[0], wp, 8.0, 6);
  simgen::OmcTrialSpec spec = Spec(model_, motion.duration_s());
  spec.position = [&](double t, double* q) {
    std::array<double, simgen::kLimbDofs.size()> limb{}, qd{}, qdd{};
    motion.Eval(t, limb.data(), qd.data(), qdd.data());
    std::fill(q, q + Layout().nq, 0.0);
    Layout().Scatter(limb.data(), 0.0, q);
  };
  const simgen::OmcTrial t = simgen::SimulateOmc(simgen::OmcParams::Realistic(), spec);
  for (std::size_t j = 0; j < simgen::kOmcNumAngles; ++j) {
    EXPECT_GT(t.rmse_deg[j], 0.05) << simgen::JointAngleColumns()[j];
    EXPECT_LT(t.rmse_deg[j], 15.0) << simgen::JointAngleColumns()[j];
  }
}

TEST_F(OmcTrialTest, LongTrialsAreFilteredInWindowsWithTheWholeTrialsValues) {
  // The same subject and trial seeds, a 30-s and a 60-s trial (3,001 and 6,001 frames: two and
  // four windows of the low-pass, three and six noise blocks): a frame's markers and noise do not
  // depend on the trial's length, and the zero-lag filter is linear, so away from the ends (its
  // transients die within its margin) both trials filter to the same markers whatever their end
  // lines, windows and block boundaries, up to rounding.
  const simgen::OmcParams p = simgen::OmcParams::Realistic();
  std::vector<simgen::OmcFrame> rows;
  const simgen::OmcSummary longer =
      simgen::StreamOmc(p, Spec(model_, 60.0), [&](const simgen::OmcFrame& f) {
        EXPECT_NEAR(f.t_s, static_cast<double>(rows.size()) / 100.0, 1e-12);
        rows.push_back(f);
      });
  ASSERT_EQ(longer.frames, 6001u);
  ASSERT_EQ(rows.size(), 6001u);
  const simgen::OmcTrial shorter = simgen::SimulateOmc(p, Spec(model_, 30.0));
  ASSERT_EQ(shorter.angles_deg.size(), 3001u);
  const std::vector<double> last(3, 0.0);
  const std::size_t margin = rfu::ZeroLagStream(3, 6001, last, p.rate_hz, p.lowpass_hz,
                                                p.lowpass_passes, p.reflected_frames)
                                 .margin();
  ASSERT_LT(2 * margin, 3001u);
  double worst = 0;
  for (std::size_t i = margin; i + margin < 3001; ++i) {
    EXPECT_EQ(rows[i].truth_deg, shorter.truth_deg[i]);
    for (std::size_t j = 0; j < simgen::kOmcNumAngles; ++j)
      worst = std::max(worst, std::abs(rows[i].angles_deg[j] - shorter.angles_deg[i][j]));
  }
  EXPECT_LT(worst, 1e-9);
  // Near the shorter trial's end its own end treatment shows: the filter is really applied.
  double end_gap = 0;
  for (std::size_t i = 2995; i < 3001; ++i) {
    for (std::size_t j = 0; j < simgen::kOmcNumAngles; ++j)
      end_gap = std::max(end_gap, std::abs(rows[i].angles_deg[j] - shorter.angles_deg[i][j]));
  }
  EXPECT_GT(end_gap, 1e-6);
  // Without the low-pass every frame is the same in both, bit for bit (the noise by blocks).
  simgen::OmcParams raw = p;
  raw.lowpass_hz = 0.0;
  const simgen::OmcTrial a = simgen::SimulateOmc(raw, Spec(model_, 12.0));
  const simgen::OmcTrial b = simgen::SimulateOmc(raw, Spec(model_, 25.0));
  for (std::size_t i = 0; i < a.angles_deg.size(); ++i) EXPECT_EQ(a.angles_deg[i], b.angles_deg[i]);
}

// ---------------------------------------------------------------- parameters

TEST(OmcParams, ValidateNamesTheFieldAndValue) {
  EXPECT_NO_THROW(simgen::OmcParams().Validate());
  EXPECT_NO_THROW(simgen::OmcParams::Exact().Validate());
  EXPECT_FALSE(simgen::OmcParams().enabled);
  EXPECT_TRUE(simgen::OmcParams::Realistic().enabled);
  auto message = [](const simgen::OmcParams& p) {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  simgen::OmcParams p;
  p.rate_hz = 0;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.rate_hz = 0"));
  p = {};
  p.markers_per_cluster = 2;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.markers_per_cluster = 2"));
  p = {};
  p.marker_noise_mm = -1;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.marker_noise_mm = -1"));
  p = {};
  p.thigh.sta_deg = 50;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.thigh.sta_deg = 50"));
  p = {};
  p.foot.cluster_radius_m = 0;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.foot.cluster_radius_m = 0"));
  p = {};
  p.shank.nonrigid_mm = std::nan("");
  EXPECT_THAT(message(p), HasSubstr("OmcParams.shank.nonrigid_mm = nan"));
  p = {};
  p.landmark_max_mm = 4;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.landmark_max_mm = 4: must be in [landmark_min_mm"));
  p = {};
  p.lowpass_hz = 50;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.lowpass_hz = 50"));
  p = {};
  p.lowpass_passes = 0;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.lowpass_passes = 0"));
  p = {};
  p.reflected_frames = -1;
  EXPECT_THAT(message(p), HasSubstr("OmcParams.reflected_frames = -1"));
}

TEST(OmcParams, ATrialWithoutAModelOrCallbackIsRefused) {
  simgen::OmcTrialSpec spec;
  EXPECT_THROW(simgen::SimulateOmc(simgen::OmcParams::Exact(), spec), std::invalid_argument);
  const simgen::MjModelPtr model = simgen::LoadModel(kModel);
  spec.model = model.get();
  EXPECT_THROW(simgen::SimulateOmc(simgen::OmcParams::Exact(), spec), std::invalid_argument);
  // A refused trial writes nothing: no model body, no callback, a bad parameter.
  rfutest::TempDir dir;
  EXPECT_THROW(simgen::WriteOmcTrial(simgen::OmcParams::Exact(), spec, dir.path()),
               std::invalid_argument);
  simgen::OmcParams bad = simgen::OmcParams::Realistic();
  bad.markers_per_cluster = 2;
  spec.position = [](double, double* q) { std::fill(q, q + Layout().nq, 0.0); };
  spec.duration_s = 1.0;
  EXPECT_THROW(simgen::WriteOmcTrial(bad, spec, dir.path()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "omc_angles.csv"));
  simgen::WriteOmcTrial(simgen::OmcParams::Realistic(), spec, dir.path());
  EXPECT_TRUE(fs::exists(dir / "omc_angles.csv"));
}

}  // namespace
