// models/gimbal.xml against the paper's geometry (Yi et al. 2021, Eq. 3 and 4) and MuJoCo's signals
// against finite differences of the simulated poses.

#include <array>
#include <cmath>
#include <fstream>

#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/kinds/gimbal.h"
#include "simgen/motion/motion.h"
#include "test_util.h"

namespace {

using rfu::Mat3;
using rfu::Quat;
using rfu::Vec3;
using rfutest::SameRotation;
using rfutest::VecNear;

const std::filesystem::path kModel = std::filesystem::path(rfulab::kModelsDir) / "gimbal.xml";

// Eq. 3: T maps IMU2 axes to IMU3 axes at the null position, v_S3 = T v_S2.
Mat3 PaperT() {
  Mat3 T;
  T << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return T;
}

// Eq. 4: the rotation by theta about j2, as printed.
Mat3 PaperR(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Mat3 R;
  R << c, 0, -s, 0, 1, 0, s, 0, c;
  return R;
}

class GimbalModel : public ::testing::Test {
 protected:
  GimbalModel()
      : model_(simgen::LoadModel(kModel)),
        ks_(model_.get(), kModel,
            {std::begin(simgen::kGimbalImus), std::end(simgen::kGimbalImus)}) {}
  void Pose(double j1, double j2, double j3) {
    const std::array<double, 3> q = {j1, j2, j3}, z = {0, 0, 0};
    ks_.Evaluate(q.data(), z.data(), z.data());
  }
  simgen::MjModelPtr model_;
  simgen::KinematicSensors ks_;
};

// Exact up to rounding of MuJoCo's own quaternion arithmetic.
constexpr double kGeometryTol = 1e-12;

TEST_F(GimbalModel, NullPositionMatchesEq3) {
  Pose(0, 0, 0);
  const Mat3 R_WS2 = ks_.Site(1).q_WS.toRotationMatrix();
  const Mat3 R_WS3 = ks_.Site(2).q_WS.toRotationMatrix();
  const Mat3 R_S3S2 = R_WS3.transpose() * R_WS2;
  EXPECT_LT((R_S3S2 - PaperT()).cwiseAbs().maxCoeff(), kGeometryTol) << R_S3S2;
  // IMU2's Z and IMU3's Y lie along j2 (+x_W at the null position).
  EXPECT_TRUE(VecNear(R_WS2.col(2), Vec3::UnitX(), kGeometryTol));
  EXPECT_TRUE(VecNear(R_WS3.col(1), Vec3::UnitX(), kGeometryTol));
  // IMU2's X-Z plane is IMU3's Y-Z plane: both planes have the same normal (up to sign).
  EXPECT_NEAR(std::abs(R_WS2.col(1).dot(R_WS3.col(0))), 1.0, kGeometryTol);
}

TEST_F(GimbalModel, RotationAboutJ2MatchesEq4ForAnyPoseOfTheOtherAxes) {
  for (const double theta : {-1.2, -0.3, 0.0, 0.4, 1.0, 2.5}) {
    for (const auto& [j1, j3] : {std::pair{0.0, 0.0}, std::pair{0.7, -0.4}, std::pair{-1.1, 1.3}}) {
      Pose(j1, theta, j3);
      const Mat3 R_S3S2 =
          ks_.Site(2).q_WS.toRotationMatrix().transpose() * ks_.Site(1).q_WS.toRotationMatrix();
      EXPECT_LT((R_S3S2 - PaperR(theta) * PaperT()).cwiseAbs().maxCoeff(), kGeometryTol)
          << "theta " << theta << " j1 " << j1 << " j3 " << j3;
    }
  }
}

TEST_F(GimbalModel, StaticAccelerometerReadsPlusGravityAlongUp) {
  Pose(0, 0, 0);
  // IMU1: y_S1 = up; IMU2: y_S2 = up; IMU3: x_S3 = up (conventions: at rest a z-up sensor reads
  // +9.81).
  EXPECT_TRUE(VecNear(ks_.Site(0).acc, Vec3(0, 9.81, 0), 1e-12));
  EXPECT_TRUE(VecNear(ks_.Site(1).acc, Vec3(0, 9.81, 0), 1e-12));
  EXPECT_TRUE(VecNear(ks_.Site(2).acc, Vec3(9.81, 0, 0), 1e-12));
  EXPECT_TRUE(VecNear(ks_.Site(2).gyr, Vec3::Zero(), 0.0));
}

// Central differences with h = 1e-4 s: truncation ~ h^2 * (third derivative), rounding ~ eps * |p|
// / h^2; both well below these bounds for the trajectories here (deg-scale motion at < 1 Hz).
constexpr double kFdStep = 1e-4;
constexpr double kGyroFdTol = 1e-6;  // rad/s
constexpr double kAccFdTol = 1e-4;   // m/s^2

TEST_F(GimbalModel, GyroAndAccelerometerMatchFiniteDifferencesOfPoses) {
  simgen::ManualMotionParams p;
  p.rest_start_s = 0.5;
  p.amplitude_deg = 60;
  p.f_max_hz = 1.0;
  const std::array<simgen::ManualMotion, 3> motion = {simgen::ManualMotion(p, 30, 1),
                                                      simgen::ManualMotion(p, 30, 2),
                                                      simgen::ManualMotion(p, 30, 3)};
  auto eval_at = [&](double t) {
    std::array<double, 3> q{}, qd{}, qdd{};
    for (std::size_t j = 0; j < 3; ++j) {
      const auto k = motion[j].Eval(t);
      q[j] = k.q;
      qd[j] = k.qd;
      qdd[j] = k.qdd;
    }
    ks_.Evaluate(q.data(), qd.data(), qdd.data());
  };
  double max_gyr = 0, max_acc_dyn = 0;
  for (const double t : {1.3, 4.7, 9.1, 13.37, 21.0}) {
    for (std::size_t i = 0; i < ks_.num_sites(); ++i) {
      eval_at(t - kFdStep);
      const auto before = ks_.Site(i);
      eval_at(t + kFdStep);
      const auto after = ks_.Site(i);
      eval_at(t);
      const auto now = ks_.Site(i);
      const auto before_p = before.p_WS_W, after_p = after.p_WS_W;
      // Gyro: w_WS_S from q_WS(t-h)* q_WS(t+h) = exp(w_S * 2h) (body-frame increment).
      const Vec3 w_fd = rfu::RotationVector(before.q_WS.conjugate() * after.q_WS) / (2 * kFdStep);
      EXPECT_TRUE(VecNear(now.gyr, w_fd, kGyroFdTol)) << "site " << i << " t " << t;
      // Accelerometer: q_WS* (a_W - g_W), a_W from the second difference of the site position.
      eval_at(t);
      const Vec3 a_W = (after_p - 2 * now.p_WS_W + before_p) / (kFdStep * kFdStep);
      const Vec3 f_S = now.q_WS.conjugate() * (a_W - Vec3(0, 0, -9.81));
      EXPECT_TRUE(VecNear(now.acc, f_S, kAccFdTol)) << "site " << i << " t " << t;
      max_gyr = std::max(max_gyr, now.gyr.norm());
      max_acc_dyn = std::max(max_acc_dyn, a_W.norm());
    }
  }
  // The check is only meaningful if the motion is not trivial.
  EXPECT_GT(max_gyr, 0.3);
  EXPECT_GT(max_acc_dyn, 0.1);
}

TEST(GimbalModelLoad, MissingAndBrokenModelsNameTheFile) {
  rfutest::TempDir dir;
  try {
    simgen::LoadModel(dir / "nope.xml");
    FAIL() << "no exception";
  } catch (const simgen::ModelError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("nope.xml"));
  }
  {
    std::ofstream(dir / "broken.xml")
        << "<mujoco><worldbody><body><geom type='sphere'/></body></worldbod></mujoco>";
  }
  try {
    simgen::LoadModel(dir / "broken.xml");
    FAIL() << "no exception";
  } catch (const simgen::ModelError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("broken.xml"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("MuJoCo"));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

// A site without sensors is read through mj_objectVelocity / mj_objectAcceleration (rig models need
// no <sensor> block; tests/simgen/rig_test.cc checks those signals against finite differences and
// MuJoCo's sensors); a site that does not exist is still refused by name.
TEST(GimbalModelLoad, SiteWithoutSensorsGetsItsSignalsAndAMissingSiteIsRejected) {
  rfutest::TempDir dir;
  std::ofstream(dir / "m.xml")
      << "<mujoco><worldbody><body><joint type='hinge'/><geom type='sphere' size='0.1'/>"
         "<site name='imu1'/></body></worldbody></mujoco>";
  const auto m = simgen::LoadModel(dir / "m.xml");
  simgen::KinematicSensors ks(m.get(), dir / "m.xml", {"imu1"});
  const double q = 0.3, qd = 0.0, qdd = 0.0;
  ks.Evaluate(&q, &qd, &qdd);
  // At rest the specific force is -g seen in the site frame: |a| = 9.81 (MuJoCo's default gravity).
  EXPECT_NEAR(ks.Site(0).acc.norm(), 9.81, 1e-12);
  EXPECT_NEAR(ks.Site(0).gyr.norm(), 0.0, 1e-15);
  try {
    simgen::KinematicSensors bad(m.get(), dir / "m.xml", {"imu9"});
    FAIL() << "no exception";
  } catch (const simgen::ModelError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("imu9"));
  }
}

}  // namespace
