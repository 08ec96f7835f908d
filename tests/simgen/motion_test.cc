// Prescribed motion: derivatives are the derivatives (finite differences), continuous, and seeded.

#include "simgen/motion/motion.h"

#include <cmath>

#include "test_util.h"

namespace {

using simgen::ManualMotion;
using simgen::ManualMotionParams;

TEST(ManualMotion, VelocityAndAccelerationAreTheDerivativesOfPosition) {
  ManualMotionParams p;
  p.rest_start_s = 1.0;
  const ManualMotion m(p, 120, 42);
  constexpr double h = 1e-5;
  // Central differences: errors ~ h^2 * |q'''| << these bounds for sub-Hz motion of tens of
  // degrees.
  constexpr double kVelTol = 1e-8, kAccTol = 1e-4;
  for (double t = 0.0; t < 120.0; t += 0.37) {
    const auto a = m.Eval(t - h), b = m.Eval(t), c = m.Eval(t + h);
    EXPECT_NEAR(b.qd, (c.q - a.q) / (2 * h), kVelTol) << t;
    EXPECT_NEAR(b.qdd, (c.qd - a.qd) / (2 * h), kAccTol) << t;
  }
}

TEST(ManualMotion, RestsAtTheStartAndIsContinuousThroughTheEnvelopeTransitions) {
  ManualMotionParams p;
  p.rest_start_s = 5.0;
  const ManualMotion m(p, 120, 3);
  for (double t = 0; t < 5.0; t += 0.1) {
    const auto k = m.Eval(t);
    EXPECT_EQ(k.q, 0.0);
    EXPECT_EQ(k.qd, 0.0);
    EXPECT_EQ(k.qdd, 0.0);
  }
  // Acceleration continuous across every transition start and end (quintic smootherstep).
  constexpr double eps = 1e-9;
  for (const auto& knot : m.envelope().knots()) {
    for (const double tk : {knot.t_s, knot.t_s + m.envelope().ramp_s()}) {
      EXPECT_NEAR(m.Eval(tk - eps).qdd, m.Eval(tk + eps).qdd, 1e-6) << tk;
      EXPECT_NEAR(m.Eval(tk - eps).qd, m.Eval(tk + eps).qd, 1e-8) << tk;
    }
  }
  EXPECT_GE(m.envelope().knots().size(), 4u);  // activity and pauses alternate over 120 s
}

TEST(ManualMotion, AmplitudeIsThatOfAnEquivalentSinusoid) {
  // Fully active signal: RMS = A / sqrt(2) exactly in expectation over long times (incommensurate
  // tones).
  ManualMotionParams p;
  p.rest_start_s = 0.0;
  p.active_min_s = p.active_max_s = 1e5;
  p.amplitude_deg = 30;
  p.ramp_s = 1e-3;
  const ManualMotion m(p, 2e4, 9);
  double s2 = 0;
  int n = 0;
  for (double t = 10; t < 2e4; t += 0.05, ++n) s2 += m.Eval(t).q * m.Eval(t).q;
  const double rms_deg = rfu::RadToDeg(std::sqrt(s2 / n));
  EXPECT_NEAR(rms_deg, 30 / std::sqrt(2.0),
              0.05 * 30 / std::sqrt(2.0));  // 5%: finite-time cross terms
}

TEST(ManualMotion, SameSeedSameProfileOtherSeedOther) {
  ManualMotionParams p;
  const ManualMotion a(p, 60, 5), b(p, 60, 5), c(p, 60, 6);
  EXPECT_EQ(a.Eval(33.3).q, b.Eval(33.3).q);
  EXPECT_NE(a.Eval(33.3).q, c.Eval(33.3).q);
}

TEST(ManualMotion, ValidateNamesTheField) {
  ManualMotionParams p;
  p.f_max_hz = 0.01;
  p.f_min_hz = 0.1;
  try {
    p.Validate("motion.j2");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("motion.j2.f_max_hz"));
  }
}

}  // namespace
