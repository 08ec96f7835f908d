// Joint axis identification (Seel et al. 2014): a perfect hinge is recovered exactly, signs follow
// the conventions (and a flipped sensor), degenerate input gives a status, and the simulated knee's
// axes are found.

#include "rfu/joint_axis.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>

#include "dataset/dataset.h"
#include "simgen/generate.h"
#include "simgen/scenario.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

struct Hinge {
  std::vector<Vec3> g1, g2;
  Vec3 j1, j2;
};

// Segment 1 rotates arbitrarily; segment 2 turns about the hinge by theta(t). j2 is fixed in S2,
// and q_S1S2(theta) = q0 * exp(theta/2 j2), so j1 = q0 * j2 is fixed in S1 and w_S2 = q_S1S2* w_S1
// + theta' j2.
Hinge MakeHinge(const Quat& q0, const Vec3& j2_S2, int n = 2000) {
  Hinge h;
  h.j2 = j2_S2.normalized();
  h.j1 = q0 * h.j2;
  for (int i = 0; i < n; ++i) {
    const double t = 0.01 * i;
    const Vec3 w1(1.2 * std::sin(0.9 * t), 0.8 * std::cos(1.3 * t + 0.4),
                  0.6 * std::sin(0.5 * t + 1.0));
    const double theta = 0.8 * std::sin(2.0 * t), theta_dot = 1.6 * std::cos(2.0 * t);
    const Quat q_S1S2 = q0 * rfu::QuatFromAxisAngle(h.j2, theta);
    h.g1.push_back(w1);
    h.g2.push_back(q_S1S2.conjugate() * w1 + theta_dot * h.j2);
  }
  return h;
}

constexpr double kExactDeg =
    0.01;  // a perfect hinge with exact rates: only the solver's tolerance remains

double AngleDeg(const Vec3& a, const Vec3& b) {
  return rfu::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(JointAxis, APerfectHingeIsRecoveredWithTheHintedSign) {
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(0.3, 1, -0.2), 1.1), Vec3(0.2, -0.5, 0.84));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1);
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, h.j2), kExactDeg);  // relative sign from the rate correlation
  EXPECT_LT(r.relative_residual, 1e-4);
  EXPECT_NEAR(r.j1_S1.norm(), 1.0, 1e-12);
  // The opposite hint flips both axes together.
  const auto f = rfu::IdentifyJointAxis(h.g1, h.g2, {}, -h.j1);
  EXPECT_LT(AngleDeg(f.j1_S1, -h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(f.j2_S2, -h.j2), kExactDeg);
}

TEST(JointAxis, ASensorMountedUpsideDownGetsItsAxisFlippedWithIt) {
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(1, 0, 0.5), -0.7), Vec3(0, 0, 1));
  // Sensor 2 turned 180 deg about its x axis: its readings and its axis both change sign in y and
  // z.
  const Quat flip = rfu::QuatFromAxisAngle(Vec3::UnitX(), M_PI);
  std::vector<Vec3> g2f;
  for (const auto& g : h.g2) g2f.push_back(flip.conjugate() * g);
  const auto r = rfu::IdentifyJointAxis(h.g1, g2f, {}, h.j1);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, flip.conjugate() * h.j2), kExactDeg);
  // So the joint axis expressed through either sensor is the same physical direction (the rate of
  // the hinge angle, g2.j2 - (q_S1S2* g1).j2, keeps its sign).
  const auto plain = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1);
  for (std::size_t i = 0; i < 50; ++i)
    EXPECT_NEAR(h.g2[i].dot(plain.j2_S2), g2f[i].dot(r.j2_S2), 1e-6);
}

TEST(JointAxis, NoHintMeansTheLargestComponentOfJ1IsPositive) {
  const Hinge h = MakeHinge(Quat::Identity(), Vec3(0.1, -0.9, 0.2));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2);
  // The largest component of the true j1 = (0.1, -0.9, 0.2)/|.| is y, negative: the convention
  // flips it.
  EXPECT_GT(r.j1_S1.y(), 0.9);
  EXPECT_LT(AngleDeg(r.j1_S1, -h.j1), kExactDeg);
}

TEST(JointAxis, TooLittleRotationGivesAStatusAndTheHints) {
  std::vector<Vec3> g1(100, Vec3(0.01, 0, 0)), g2(100, Vec3(0, 0.01, 0));
  const auto r = rfu::IdentifyJointAxis(g1, g2, {}, Vec3(0, 0, 2), Vec3(0, 1, 0));
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kTooFewSamples);
  EXPECT_EQ(r.j1_S1, Vec3(0, 0, 1));
  EXPECT_EQ(r.j2_S2, Vec3(0, 1, 0));
  EXPECT_THROW(rfu::IdentifyJointAxis(g1, std::vector<Vec3>(3)), std::invalid_argument);
  rfu::JointAxisParams bad;
  bad.starts = 0;
  EXPECT_THROW(rfu::IdentifyJointAxis(g1, g2, bad), std::invalid_argument);
}

TEST(JointAxis, RecoversTheSimulatedKneeAxesDuringWalking) {
  // The model's knee is a 3-DoF joint whose internal rotation (about 8 deg peak to peak, Schwartz
  // et al. 2008) moves with flexion, so its best-fit hinge axis is tilted from the anatomical Z by
  // several degrees. The independent reference is therefore the principal direction of the true
  // relative angular velocity in each sensor frame (from the simulated orientations); the
  // anatomical axis is checked more loosely.
  rfutest::TempDir dir;
  std::ofstream(dir / "w.yaml")
      << "kind: walking\nseed: 2\nsubjects: 1\ntrials: 1\nduration_s: 30\n"
         "imu: {preset: ideal}\nwalking: {static_s: 1, functional_s: 3, hip_abduction_s: 3}\n";
  simgen::GenerateDataset(simgen::LoadScenario(dir / "w.yaml"), dir / "d");
  const auto m = dataset::ReadManifest(dir / "d");
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const auto& walk = trial.phases[3];
  std::vector<Vec3> g1, g2;
  const auto& thigh = trial.imu.at("thigh").imu;
  const auto& shank = trial.imu.at("shank").imu;
  const auto& t1 = trial.truth.at("thigh");
  const auto& t2 = trial.truth.at("shank");
  auto q_WS = [](const dataset::Table& t, std::size_t i) {
    return rfu::QuatFromWxyz(t.Col("q_WS_qw")[i], t.Col("q_WS_qx")[i], t.Col("q_WS_qy")[i],
                             t.Col("q_WS_qz")[i]);
  };
  Eigen::Matrix3d scatter1 = Eigen::Matrix3d::Zero(), scatter2 = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < thigh.size(); ++i) {
    if (thigh.t_s[i] < walk.t_start_s + 3 || thigh.t_s[i] > walk.t_end_s - 3) continue;
    g1.push_back(thigh.gyr[i]);
    g2.push_back(shank.gyr[i]);
    const Quat q_S1S2 = q_WS(t1, i).conjugate() * q_WS(t2, i);
    const Vec3 rel_S1 = q_S1S2 * shank.gyr[i] - thigh.gyr[i];  // relative rate of the knee, in S1
    const Vec3 rel_S2 = shank.gyr[i] - q_S1S2.conjugate() * thigh.gyr[i];
    scatter1 += rel_S1 * rel_S1.transpose();
    scatter2 += rel_S2 * rel_S2.transpose();
  }
  const Vec3 fit1 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter1).eigenvectors().col(2);
  const Vec3 fit2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter2).eigenvectors().col(2);
  auto q_SB = [&](const char* imu) {
    const auto& q = m.json.at("subjects")[0].at("mountings").at(imu).at("q_SB");
    return rfu::QuatFromWxyz(q[0], q[1], q[2], q[3]);
  };
  // The knee's flexion axis is Z of the thigh (= Z of the shank at zero ab/adduction), in each
  // sensor frame.
  const Vec3 z1 = q_SB("thigh") * Vec3::UnitZ(), z2 = q_SB("shank") * Vec3::UnitZ();
  const auto r = rfu::IdentifyJointAxis(g1, g2, {}, z1);  // hint: "to the subject's right"
  EXPECT_EQ(r.status, rfu::JointAxisStatus::kOk);
  // The best-fit axis of the true relative rate is itself ~2 deg from the anatomical Z
  // (measured: 2.1, 2.2 deg).
  EXPECT_LT(std::min(AngleDeg(fit1, z1), AngleDeg(-fit1, z1)), 4.0);
  // Seel's estimate: j2 within 5 deg of that axis (measured 3.0 deg). j1 is looser, 12 deg
  // (measured 9.9 deg from Z, 11.5 deg from the fit): in gait the thigh itself turns mostly about
  // the same sagittal axis, so |gyr1 x j1| barely constrains j1's direction in that plane, and the
  // knee's rotation shifts the optimum. Both signs follow the hint.
  EXPECT_LT(std::min(AngleDeg(r.j2_S2, fit2), AngleDeg(r.j2_S2, -fit2)), 5.0);
  EXPECT_LT(std::min(AngleDeg(r.j1_S1, fit1), AngleDeg(r.j1_S1, -fit1)), 12.5);
  EXPECT_LT(AngleDeg(r.j1_S1, z1), 12.0);
  EXPECT_LT(AngleDeg(r.j2_S2, z2), 12.0);
  EXPECT_LT(r.relative_residual, 0.3);
}

}  // namespace

namespace {

TEST(JointAxis, WithAHintForEachSensorEachAxisTakesItsOwnSign) {
  // A joint whose proximal segment barely turns about the axis while its rate along the axis
  // anti-correlates with the distal one (like the pelvis at the hip): the correlation rule would
  // flip j2, the hints do not.
  const Hinge h = MakeHinge(rfu::QuatFromAxisAngle(Vec3(0, 1, 0), 0.4), Vec3(0, 0, 1));
  const auto r = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1, h.j2);
  EXPECT_LT(AngleDeg(r.j1_S1, h.j1), kExactDeg);
  EXPECT_LT(AngleDeg(r.j2_S2, h.j2), kExactDeg);
  const auto flipped = rfu::IdentifyJointAxis(h.g1, h.g2, {}, h.j1, -h.j2);
  EXPECT_LT(AngleDeg(flipped.j2_S2, -h.j2), kExactDeg);  // the caller's placement knowledge wins
}

}  // namespace
