// A user's OpenSim .mot, reproduced exactly and never silently wrong (docs/walking.md, "Your own
// motion file"): the walking phase is the file, value for value at its rows; the transitions from
// and to standing lie outside it; the header's counts and units are checked; a flipped sign or
// radians read as degrees are refused naming the column and the cause, or converted as declared;
// a rig's column map lists every unmapped column at once. Known answers: the file's own numbers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "dataset/dataset.h"
#include "finite_difference.h"
#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/motion/walking_motion.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A 3-s, 100-Hz file: hip flexion, knee (gait2392: negative = flexion) and ankle, in the unit and
// with the header lines asked for.
struct MotSpec {
  bool degrees = true;
  bool in_degrees_line = true;
  double knee_sign = -1.0;  // gait2392
  int declared_rows = 301;
  double knee_peak_deg = 60.0;
};
double Hip(double t) { return 20 * std::sin(2 * M_PI * t) + 5 * std::sin(2 * M_PI * 2.3 * t); }
double Knee(double t, double peak) { return 0.5 * peak * (1 - std::cos(2 * M_PI * t)); }
double Ankle(double t) { return 10 * std::sin(2 * M_PI * t + 0.4); }

void WriteMot(const fs::path& file, const MotSpec& m) {
  std::ofstream out(file);
  out << "walk\nversion=1\nnRows=" << m.declared_rows << "\nnColumns=4\n";
  if (m.in_degrees_line) out << "inDegrees=" << (m.degrees ? "yes" : "no") << "\n";
  out << "endheader\ntime\thip_flexion_r\tknee_angle_r\tankle_angle_r\n";
  const double k = m.degrees ? 1.0 : rfu::kRadPerDeg;
  out.precision(17);
  for (int i = 0; i <= 300; ++i) {
    const double t = 0.5 + 0.01 * i;  // the file's clock starts at 0.5 s
    const double tau = 0.01 * i;
    out << t << '\t' << k * Hip(tau) << '\t' << k * m.knee_sign * Knee(tau, m.knee_peak_deg) << '\t'
        << k * Ankle(tau) << '\n';
  }
}

// A walking scenario on `mot`, sampled every 10 ms with every phase a multiple of it, so that IMU
// instants fall on the file's rows.
fs::path Scenario(const fs::path& dir, const std::string& walking_extra = "",
                  const std::string& extra = "") {
  std::ofstream(dir / "w.yaml") << "kind: walking\nseed: 2\nsubjects: 1\ntrials: 1\n"
                                   "imu: {preset: ideal, sample_period_ms: 10}\n"
                                   "walking: {static_s: 2, functional_s: 3, hip_abduction_s: 3, "
                                   "transition_s: 1, motion_file: walk.mot"
                                << walking_extra << "}\n"
                                << extra;
  return dir / "w.yaml";
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

const dataset::Phase& PhaseOf(const dataset::TrialData& t, const std::string& label) {
  return *std::find_if(t.phases.begin(), t.phases.end(),
                       [&](const dataset::Phase& p) { return p.label == label; });
}

// Every row of the file is in the walking phase, at its own value (1e-9 deg), and the transitions
// from and to standing lie outside it, never labelled walking.
void ExpectReproduced(const fs::path& dataset, double knee_peak_deg) {
  const auto m = dataset::ReadManifest(dataset);
  const auto trial = dataset::ReadTrial(m, m.trials[0]);
  const dataset::Phase& walk = PhaseOf(trial, "walking");
  EXPECT_NEAR(walk.t_end_s - walk.t_start_s, 3.0, 1e-12);  // the file's length
  const dataset::Phase& in = PhaseOf(trial, "to_motion");
  const dataset::Phase& out = PhaseOf(trial, "from_motion");
  EXPECT_NEAR(in.t_end_s, walk.t_start_s, 1e-12);
  EXPECT_NEAR(out.t_start_s, walk.t_end_s, 1e-12);
  EXPECT_NEAR(in.t_end_s - in.t_start_s, 2.0, 1e-12);  // motion_transition_s
  const auto& t = trial.angles.Col("t_s");
  int rows = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double tau = t[i] - walk.t_start_s;
    if (tau < -1e-9 || tau > 3.0 + 1e-9) continue;
    ++rows;
    worst = std::max({worst, std::abs(trial.angles.Col("hip_flexion_deg")[i] - Hip(tau)),
                      std::abs(trial.angles.Col("knee_flexion_deg")[i] - Knee(tau, knee_peak_deg)),
                      std::abs(trial.angles.Col("ankle_flexion_deg")[i] - Ankle(tau))});
  }
  EXPECT_EQ(rows, 301);  // the whole file, first row to last
  EXPECT_LT(worst, 1e-9);
}

TEST(MotionFile, IsReproducedExactlyOverItsWholeLengthWithTheTransitionsOutsideIt) {
  rfutest::TempDir dir;
  WriteMot(dir / "walk.mot", {});
  simgen::GenerateDataset(simgen::LoadScenario(Scenario(dir.path())), dir / "d");
  ExpectReproduced(dir / "d", 60.0);
  // The manifest says how the file was read.
  std::ifstream in(dir / "d" / "manifest.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& mf = j.at("motion_file");
  EXPECT_EQ(mf.at("file"), "walk.mot");
  EXPECT_EQ(mf.at("rows"), 301);
  EXPECT_EQ(mf.at("in_degrees"), true);
  EXPECT_EQ(mf.at("in_degrees_from"), "header");
  EXPECT_EQ(mf.at("columns_used").size(), 3u);
}

TEST(MotionFile, TheDurationIsTheFilesAndAnotherIsRefused) {
  rfutest::TempDir dir;
  WriteMot(dir / "walk.mot", {});
  EXPECT_NEAR(simgen::LoadScenario(Scenario(dir.path())).duration_s, 3.0, 1e-12);
  const std::string msg =
      ErrorOf([&] { simgen::LoadScenario(Scenario(dir.path(), "", "duration_s: 10\n")); });
  EXPECT_THAT(msg, HasSubstr("field 'duration_s'"));
  EXPECT_THAT(msg, HasSubstr("value '10'"));
  EXPECT_THAT(msg, HasSubstr("walk.mot"));
}

TEST(MotionFile, HeaderCountsThatDisagreeAreRefusedNamingTheLine) {
  rfutest::TempDir dir;
  MotSpec m;
  m.declared_rows = 300;  // 301 present
  WriteMot(dir / "walk.mot", m);
  const std::string msg = ErrorOf([&] { simgen::LoadScenario(Scenario(dir.path())); });
  EXPECT_THAT(msg, HasSubstr("walk.mot:3: header 'nRows': value 300"));
  EXPECT_THAT(msg, HasSubstr("301 data rows"));
}

TEST(MotionFile, UnitsComeFromTheHeaderOrTheScenarioAndAreNeverGuessed) {
  rfutest::TempDir dir;
  MotSpec m;
  m.in_degrees_line = false;
  m.degrees = false;  // radians, and the header does not say
  WriteMot(dir / "walk.mot", m);
  const std::string msg = ErrorOf([&] { simgen::LoadScenario(Scenario(dir.path())); });
  EXPECT_THAT(msg, HasSubstr("no 'inDegrees' line"));
  EXPECT_THAT(msg, HasSubstr("walking.motion_in_degrees"));
  // Declared in the scenario: converted, and reproduced in degrees.
  simgen::GenerateDataset(simgen::LoadScenario(Scenario(dir.path(), ", motion_in_degrees: \"no\"")),
                          dir / "d");
  ExpectReproduced(dir / "d", 60.0);
  std::ifstream in(dir / "d" / "manifest.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("motion_file").at("in_degrees"), false);
  EXPECT_EQ(j.at("motion_file").at("in_degrees_from"), "scenario");
}

TEST(MotionFile, RadiansReadAsDegreesAreRefusedNamingTheCause) {
  rfutest::TempDir dir;
  MotSpec m;
  m.degrees = false;  // radians values ...
  WriteMot(dir / "walk.mot", m);
  // ... under an inDegrees=no line are right; the same values declared degrees are not.
  std::string text;
  {
    std::ifstream in(dir / "walk.mot");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  text.replace(text.find("inDegrees=no"), 12, "inDegrees=yes");
  std::ofstream(dir / "walk.mot") << text;
  const std::string msg = ErrorOf([&] { simgen::LoadScenario(Scenario(dir.path())); });
  EXPECT_THAT(msg, HasSubstr("radians read as degrees"));
  EXPECT_THAT(msg, HasSubstr("walking.motion_in_degrees: no"));
  EXPECT_THAT(msg, HasSubstr("walking.allow_implausible"));
}

TEST(MotionFile, AFlippedKneeSignIsRefusedOrConvertedAsDeclared) {
  rfutest::TempDir dir;
  MotSpec m;
  m.knee_sign = 1.0;  // flexion positive (Rajagopal2015, OpenCap's LaiUhlrich2022)
  m.knee_peak_deg = 100.0;
  WriteMot(dir / "walk.mot", m);
  const std::string msg = ErrorOf([&] { simgen::LoadScenario(Scenario(dir.path())); });
  EXPECT_THAT(msg, HasSubstr("column 'knee_angle_r'"));
  EXPECT_THAT(msg, HasSubstr("knee flexion from -100.0 to 0.0 deg"));
  EXPECT_THAT(msg, HasSubstr("walking.motion_signs: {knee_angle_r: -1}"));
  // Declared: the file's sign is turned and its motion reproduced.
  simgen::GenerateDataset(
      simgen::LoadScenario(Scenario(dir.path(), ", motion_signs: {knee_angle_r: -1}")), dir / "d");
  ExpectReproduced(dir / "d", 100.0);
  // The escape takes the file as it is (a knee that bends backwards: the user's call).
  EXPECT_NO_THROW(simgen::LoadScenario(Scenario(dir.path(), ", allow_implausible: \"yes\"")));
  // A sign for a column the file does not have is refused.
  const std::string none = ErrorOf(
      [&] { simgen::LoadScenario(Scenario(dir.path(), ", motion_signs: {knee_angle_l: -1}")); });
  EXPECT_THAT(none, HasSubstr("no column 'knee_angle_l'"));
  // The conventions without a file mean nothing.
  std::ofstream(dir / "n.yaml") << "kind: walking\nwalking: {motion_signs: {knee_angle_r: -1}}\n";
  EXPECT_THAT(ErrorOf([&] { simgen::LoadScenario(dir / "n.yaml"); }),
              HasSubstr("needs walking.motion_file"));
}

// A rig driven by a full .mot: every unmapped column named at once, with the ignore line to paste;
// an ignore name the file does not have is refused.
std::string RigYaml(const std::string& ignore) {
  return "kind: rig\nmodel: " + (fs::path(rfulab::kModelsDir) / "arm.xml").string() +
         "\ntrials: 1\nimu: {preset: ideal, sample_period_ms: 10}\n"
         "motion:\n  mot: arm.mot\n  columns: {r_elbow_flex: elbow_flexion}\n" +
         ignore +
         "imus:\n  - {name: upper, site: imu_upper}\n  - {name: fore, site: imu_fore}\n"
         "pairs:\n  - {joint: elbow, proximal: upper, distal: fore}\n";
}

TEST(MotionFile, ARigsColumnMapListsEveryUnmappedColumnAtOnce) {
  rfutest::TempDir dir;
  {
    std::ofstream mot(dir / "arm.mot");
    mot << "arm\nnRows=5\nnColumns=5\ninDegrees=yes\nendheader\n"
           "time\tpelvis_tx\tr_elbow_flex\tpro_sup\twrist_flex\n";
    for (int i = 0; i < 5; ++i) mot << 0.1 * i << "\t0\t" << 10 * i << "\t0\t0\n";
  }
  std::ofstream(dir / "r.yaml") << RigYaml("");
  const std::string msg = ErrorOf([&] { simgen::LoadScenario(dir / "r.yaml"); });
  EXPECT_THAT(msg, HasSubstr("3 columns of arm.mot"));
  EXPECT_THAT(msg, HasSubstr("pelvis_tx, pro_sup, wrist_flex"));
  EXPECT_THAT(msg, HasSubstr("`ignore: [pelvis_tx, pro_sup, wrist_flex]`"));
  std::ofstream(dir / "r.yaml") << RigYaml("  ignore: [pelvis_tx, pro_sup, wrist_flex, nope]\n");
  const std::string bad = ErrorOf([&] { simgen::LoadScenario(dir / "r.yaml"); });
  EXPECT_THAT(bad, HasSubstr("field 'motion.ignore[3]'"));
  EXPECT_THAT(bad, HasSubstr("value 'nope'"));
  std::ofstream(dir / "r.yaml") << RigYaml("  ignore: [pelvis_tx, pro_sup, wrist_flex]\n");
  EXPECT_NO_THROW(simgen::LoadScenario(dir / "r.yaml"));
}

// The transitions from standing to the file and back: the limb's q, qd and qdd are one motion
// (finite differences of q give qd, of qd give qdd) and continuous where the file begins and ends.
TEST(MotionFile, TheTransitionsAreSmoothIntoAndOutOfTheFile) {
  rfutest::TempDir dir;
  WriteMot(dir / "walk.mot", {});
  simgen::WalkingParams p;
  p.motion_file = dir / "walk.mot";
  p.transition_s = 1;
  const simgen::WalkingMotion motion(simgen::MakePopulation(1, p, 1)[0], p, 0, 1);
  const auto& phases = motion.phases();
  const auto walk = std::find_if(phases.begin(), phases.end(),
                                 [](const auto& ph) { return ph.label == "walking"; });
  ASSERT_NE(walk, phases.end());
  ASSERT_EQ(std::prev(walk)->label, "to_motion");
  ASSERT_EQ(std::next(walk)->label, "from_motion");
  constexpr std::size_t kN = simgen::kLimbDofs.size();
  auto at = [&](double t, int which) {
    std::array<double, kN> q{}, qd{}, qdd{};
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    const auto& v = which == 0 ? q : which == 1 ? qd : qdd;
    return Eigen::Matrix<double, kN, 1>(Eigen::Map<const Eigen::Matrix<double, kN, 1>>(v.data()));
  };
  const double a = walk->t_start_s, b = walk->t_end_s;
  const double in0 = std::prev(walk)->t_start_s, out1 = std::next(walk)->t_end_s;
  double worst_d1 = 0, worst_d2 = 0;
  for (double t = in0 + 0.01; t < out1 - 0.01; t += 0.0371) {
    // Inside the file, stencils that straddle one of the spline's knots (every 10 ms) are left out:
    // its third derivative jumps there.
    const double k = (t - a) / 0.01;
    if (t > a - 0.003 && t < b + 0.003 && std::abs(k - std::round(k)) < 0.3) continue;
    worst_d1 = std::max(
        worst_d1,
        (rfutest::D1([&](double x) { return at(x, 0); }, t) - at(t, 1)).cwiseAbs().maxCoeff());
    worst_d2 = std::max(
        worst_d2,
        (rfutest::D1([&](double x) { return at(x, 1); }, t) - at(t, 2)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_d1, 1e-6);  // rad/s
  EXPECT_LT(worst_d2, 1e-3);  // rad/s^2: cubic splines' third derivative jumps at the knots
  for (const double edge : {a, b}) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT((at(edge - 1e-11, k) - at(edge + 1e-11, k)).cwiseAbs().maxCoeff(), 1e-6)
          << "derivative " << k << " at " << edge;
    }
  }
  // Standing before and after (all angles 0).
  EXPECT_LT(at(in0, 0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(at(out1, 0).cwiseAbs().maxCoeff(), 1e-12);
}

// The activity's own figures: the progression speed from pelvis_tx, the stride from the period at
// which the hip repeats; none where the file does not repeat. The manifest's subjects carry them.
TEST(MotionFile, SpeedAndStrideComeFromTheFileItself) {
  rfutest::TempDir dir;
  auto write = [&](bool cyclic) {
    std::ofstream mot(dir / "walk.mot");
    mot << "w\nnRows=401\nnColumns=3\ninDegrees=yes\nendheader\ntime\tpelvis_tx\thip_flexion_r\n";
    mot.precision(17);
    for (int i = 0; i <= 400; ++i) {
      const double t = 0.01 * i;  // 4 s
      const double hip = cyclic
                             ? 20 * std::sin(2 * M_PI * 1.25 * t) + 4 * std::sin(2 * M_PI * 2.5 * t)
                             : 10 * t;  // a ramp: no period
      mot << t << '\t' << 1.3 * t + 0.01 * std::sin(2 * M_PI * 2.5 * t) << '\t' << hip << '\n';
    }
  };
  write(true);
  const simgen::MotFile cyclic(dir / "walk.mot", {}, "walking.motion_in_degrees");
  const simgen::MotActivity a = simgen::MotionActivity(cyclic);
  ASSERT_TRUE(a.speed_m_s.has_value());
  EXPECT_NEAR(*a.speed_m_s, 1.3, 1e-9);  // 10 full periods of the bob: the mean velocity exactly
  ASSERT_TRUE(a.stride_hz.has_value());
  EXPECT_NEAR(*a.stride_hz, 1.25, 0.02);  // the period to the 10-ms grid
  simgen::GenerateDataset(simgen::LoadScenario(Scenario(dir.path())), dir / "d");
  std::ifstream in(dir / "d" / "manifest.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j.at("subjects")[0].at("speed_m_s").get<double>(), 1.3, 1e-9);
  EXPECT_NEAR(j.at("subjects")[0].at("stride_hz").get<double>(), 1.25, 0.02);
  EXPECT_NEAR(j.at("motion_file").at("stride_hz").get<double>(), 1.25, 0.02);
  write(false);
  const simgen::MotFile ramp(dir / "walk.mot", {}, "walking.motion_in_degrees");
  EXPECT_FALSE(simgen::MotionActivity(ramp).stride_hz.has_value());
}

// A rig's .mot translations are the file's own by default, or relative to its first row with
// motion.translations: relative (an OpenSim pelvis height then does not lift the model): the IMU's
// simulated position differs by exactly the first row's value.
TEST(MotionFile, ARigsTranslationsAreAbsoluteOrRelativeToTheFirstRow) {
  rfutest::TempDir dir;
  {
    std::ofstream mot(dir / "leg.mot");
    mot << "leg\nnRows=101\nnColumns=3\ninDegrees=yes\nendheader\ntime\tpelvis_tx\thip_flexion_r\n";
    mot.precision(17);
    for (int i = 0; i <= 100; ++i) {
      const double t = 0.01 * i;
      mot << t << '\t' << 0.5 + 0.2 * t << '\t' << 20 * std::sin(2 * M_PI * t) << '\n';
    }
  }
  auto yaml = [&](const std::string& extra) {
    return "kind: rig\nmodel: " + (fs::path(rfulab::kModelsDir) / "lower_limb.xml").string() +
           "\ntrials: 1\nimu: {preset: ideal, sample_period_ms: 10}\n"
           "motion:\n  mot: leg.mot\n  columns: {pelvis_tx: pelvis_tx, hip_flexion_r: "
           "hip_flexion}\n" +
           extra +
           "imus:\n  - {name: pelvis, site: pelvis_imu}\n  - {name: thigh, site: thigh_imu}\n"
           "pairs:\n  - {joint: hip, proximal: pelvis, distal: thigh, sequence: ZXY}\n";
  };
  auto positions = [&](const std::string& name, const std::string& extra) {
    rfutest::WriteFile(dir / (name + ".yaml"), yaml(extra));
    simgen::GenerateDataset(simgen::LoadScenario(dir / (name + ".yaml")), dir / name);
    const auto m = dataset::ReadManifest(dir / name);
    return dataset::ReadTrial(m, m.trials[0]).truth.at("pelvis").Col("p_WS_W_x_m");
  };
  const std::vector<double> rel = positions("rel", "  translations: relative\n");
  const std::vector<double> abs = positions("abs", "");
  ASSERT_EQ(rel.size(), abs.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < rel.size(); ++i)
    worst = std::max(worst, std::abs(abs[i] - rel[i] - 0.5));
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(rel.back() - rel.front(), 0.2 * 1.0, 1e-6);  // the file's progression either way
}

}  // namespace
