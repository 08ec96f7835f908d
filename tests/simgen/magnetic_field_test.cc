// The magnetic field model against the closed-form dipole field.

#include "simgen/magnetic_field.h"

#include <cmath>

#include "rfu/units.h"
#include "test_util.h"

namespace {

using rfu::Vec3;
using simgen::DipoleField_uT;
using simgen::FieldParams;
using simgen::MagneticField;

TEST(MagneticField, DipoleOnAndOffAxisMatchesTheClosedForm) {
  // On axis: |B| = mu0/(4 pi) 2 m / r^3 = 2e-7 m / r^3 T; 1 A m^2 at 0.1 m -> 200 uT
  // (docs/simulation_design.md, "Magnetic dipole field").
  const Vec3 m(0, 0, 1.0);
  EXPECT_TRUE(rfutest::VecNear(DipoleField_uT(m, Vec3(0, 0, 0.1)), Vec3(0, 0, 200.0), 1e-9));
  EXPECT_TRUE(rfutest::VecNear(DipoleField_uT(m, Vec3(0, 0, -0.2)), Vec3(0, 0, 25.0), 1e-9));
  // Equatorial plane: B = -mu0/(4 pi) m / r^3 (half the on-axis value, antiparallel to m).
  EXPECT_TRUE(rfutest::VecNear(DipoleField_uT(m, Vec3(0.1, 0, 0)), Vec3(0, 0, -100.0), 1e-9));
  // At 45 deg: B = 1e-7/r^3 (3 cos(th) r^ - m^): r^ = (1,0,1)/sqrt2, m.r^ = 1/sqrt2.
  const double r = 0.3;
  const Vec3 u = Vec3(1, 0, 1).normalized();
  const Vec3 expected = 1e-7 / (r * r * r) * (3 * (1 / std::sqrt(2.0)) * u - m) * 1e6;
  EXPECT_TRUE(rfutest::VecNear(DipoleField_uT(m, r * u), expected, 1e-9));
  EXPECT_EQ(DipoleField_uT(m, Vec3::Zero()), Vec3::Zero());
}

TEST(MagneticField, DipoleDecaysAsInverseCubeAndTendsToTheEarthField) {
  const Vec3 m(0.3, -0.5, 1.0);
  const Vec3 dir = Vec3(0.2, 0.9, -0.4).normalized();
  for (const double r : {0.1, 0.3, 1.0}) {
    const double ratio = DipoleField_uT(m, r * dir).norm() / DipoleField_uT(m, 2 * r * dir).norm();
    EXPECT_NEAR(ratio, 8.0, 1e-9);
  }
  FieldParams f;
  f.dipoles.push_back({Vec3(1, 2, 0), m});
  const MagneticField field(f);
  const Vec3 earth = simgen::EarthFieldW(f.earth);
  EXPECT_LT((field.Eval(Vec3(1, 2, 0) + 100 * dir) - earth).norm(), 1e-6);
  EXPECT_GT((field.Eval(Vec3(1, 2, 0) + 0.2 * dir) - earth).norm(), 1.0);
}

TEST(MagneticField, EarthFieldFollowsTheConventions) {
  const Vec3 e = simgen::EarthFieldW({});
  // 50 uT, inclination 60 deg down, declination 0: (0, 25, -43.30) uT.
  EXPECT_TRUE(rfutest::VecNear(e, Vec3(0, 25.0, -50.0 * std::sin(M_PI / 3)), 1e-12));
  simgen::EarthFieldParams east;
  east.declination_deg = 90;
  EXPECT_GT(simgen::EarthFieldW(east).x(), 24.9);
}

TEST(MagneticField, GradientIsLinearAboutItsOrigin) {
  FieldParams f;
  f.gradient_uT_per_m << 0, 0, 2, 0, 0, 1, 2, 1, 0;
  f.gradient_origin_W = Vec3(0.5, 0, 0);
  const MagneticField field(f);
  const Vec3 earth = simgen::EarthFieldW(f.earth);
  EXPECT_TRUE(rfutest::VecNear(field.Eval(Vec3(0.5, 0, 0)), earth, 1e-12));
  EXPECT_TRUE(rfutest::VecNear(field.Eval(Vec3(0.5, 0, 0.3)), earth + Vec3(0.6, 0.3, 0), 1e-12));
}

TEST(MagneticField, HeadingZoneTurnsDirectionOnlyKeepingNormAndDip) {
  FieldParams f = FieldParams::Preset("direction_only", {});
  const MagneticField field(f);
  const auto& z = f.heading_zones.front();
  const Vec3 earth = simgen::EarthFieldW(f.earth);
  const Vec3 at_centre = field.Eval(z.center_W);
  EXPECT_NEAR(at_centre.norm(), earth.norm(), 1e-9);
  EXPECT_NEAR(at_centre.z(), earth.z(), 1e-9);  // same dip
  const double heading_change =
      std::atan2(-at_centre.x(), at_centre.y()) - std::atan2(-earth.x(), earth.y());
  EXPECT_NEAR(rfu::RadToDeg(heading_change), z.rotation_deg, 1e-9);
  EXPECT_TRUE(rfutest::VecNear(field.Eval(z.center_W + Vec3(10, 0, 0)), earth, 1e-6));
}

TEST(MagneticField, ASensorMovingPastADipoleSeesTheFieldInItsOwnFrame) {
  // A sensor translates along x past a dipole at the origin while yawing: its reading is
  // q_WS* (earth + dipole(p)) and, at closest approach with its x axis turned 90 deg to W's y, the
  // on-axis dipole field appears on the sensor's -x... computed independently here from the closed
  // form.
  FieldParams f;
  f.dipoles.push_back({Vec3::Zero(), Vec3(0, 1.0, 0)});
  const MagneticField field(f);
  const Vec3 earth = simgen::EarthFieldW(f.earth);
  for (const double x : {-1.0, -0.3, 0.0, 0.3, 1.0}) {
    const Vec3 p(x, 0.2, 0.0);  // 0.2 m from the dipole along its moment at x = 0
    const rfu::Quat q_WS =
        rfu::QuatFromAxisAngle(Vec3::UnitZ(), M_PI / 2);  // x_S = +y_W, y_S = -x_W
    const Vec3 m_S = q_WS.conjugate() * field.Eval(p);
    const Vec3 r = p;
    const double rn = r.norm();
    const Vec3 B =
        1e-7 * (3 * Vec3(0, 1, 0).dot(r / rn) * r / rn - Vec3(0, 1, 0)) / (rn * rn * rn) * 1e6;
    const Vec3 m_W = earth + B;
    EXPECT_TRUE(rfutest::VecNear(m_S, Vec3(m_W.y(), -m_W.x(), m_W.z()), 1e-9)) << x;
  }
  // At x = 0 the dipole adds 2e-7 / 0.2^3 T = 25 uT along the moment (+y_W = +x_S).
  const Vec3 at0 =
      rfu::QuatFromAxisAngle(Vec3::UnitZ(), M_PI / 2).conjugate() * field.Eval(Vec3(0, 0.2, 0));
  EXPECT_NEAR(at0.x(), earth.y() + 25.0, 1e-9);
}

TEST(MagneticField, PresetsValidateAndUnknownNamesAreRejected) {
  for (const auto& n : FieldParams::PresetNames())
    EXPECT_NO_THROW(MagneticField(FieldParams::Preset(n, {}))) << n;
  EXPECT_THROW(FieldParams::Preset("nope", {}), std::invalid_argument);
}

}  // namespace
