// Scenario parsing: defaults, overrides, and one-line errors naming the file, field and value.

#include <fstream>

#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/scenario.h"
#include "test_util.h"

namespace {

using ::testing::HasSubstr;

std::filesystem::path Write(const rfutest::TempDir& dir, const std::string& text) {
  const auto p = dir / "s.yaml";
  std::ofstream(p) << text;
  return p;
}

std::string ErrorOf(const std::filesystem::path& p) {
  try {
    simgen::LoadScenario(p);
  } catch (const simgen::ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "no error for " << p;
  return "";
}

TEST(Scenario, ShippedScenariosLoad) {
  for (const char* name : {"paper_gimbal.yaml", "quick_gimbal.yaml"}) {
    const auto s = simgen::LoadScenario(std::filesystem::path(RFULAB_SOURCE_DIR) / "simgen/scenarios" / name);
    EXPECT_TRUE(std::filesystem::exists(s.model)) << s.model;
    EXPECT_EQ(s.kind, "gimbal");
  }
  const auto paper = simgen::LoadScenario(std::filesystem::path(RFULAB_SOURCE_DIR) / "simgen/scenarios/paper_gimbal.yaml");
  EXPECT_EQ(paper.trials, 5);                 // the paper: five trials of 120 s, 40-s subsets, 13.5 ms
  EXPECT_EQ(paper.duration_s, 120.0);
  EXPECT_EQ(paper.analysis.subset_s, 40.0);
  EXPECT_EQ(paper.imu.sample_period_ms, 13.5);
}

TEST(Scenario, DefaultsAndOverridesInUserUnits) {
  rfutest::TempDir dir;
  const auto s = simgen::LoadScenario(Write(dir, "seed: 3\nimu:\n  preset: mpu9250\n  gyr_noise_density_dps_rthz: 0.02\n"
                                                 "  acc_bias_sigma_mg: [1, 2, 3]\n"));
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.trials, 5);
  EXPECT_NEAR(s.imu.errors.gyr_noise_density, rfu::DegToRad(0.02), 1e-15);
  EXPECT_NEAR(s.imu.errors.acc_bias_sigma.z(), 3e-3 * 9.80665, 1e-15);
  EXPECT_EQ(s.imu.errors.mag_noise_rms_uT, simgen::ImuErrorParams::Mpu9250().mag_noise_rms_uT);
  EXPECT_EQ(s.model, std::filesystem::path(rfulab::kModelsDir) / "gimbal.xml");
  EXPECT_EQ(s.field.inclination_deg, 60.0);  // conventions: 50 uT, 60 deg down, declination 0
}

TEST(Scenario, UnknownKeySuggestsTheClosestValidKey) {
  rfutest::TempDir dir;
  const std::string msg = ErrorOf(Write(dir, "imu:\n  sampel_period_ms: 10\n"));
  EXPECT_THAT(msg, HasSubstr("s.yaml:2"));
  EXPECT_THAT(msg, HasSubstr("imu.sampel_period_ms"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'imu.sample_period_ms'"));
  EXPECT_THAT(ErrorOf(Write(dir, "trails: 3\n")), HasSubstr("did you mean 'trials'"));
}

TEST(Scenario, BadValuesNameFieldAndValue) {
  rfutest::TempDir dir;
  std::string msg = ErrorOf(Write(dir, "imu:\n  sample_period_ms: -4\n"));
  EXPECT_THAT(msg, HasSubstr("imu.sample_period_ms"));
  EXPECT_THAT(msg, HasSubstr("'-4'"));
  msg = ErrorOf(Write(dir, "duration_s: abc\n"));
  EXPECT_THAT(msg, HasSubstr("duration_s"));
  EXPECT_THAT(msg, HasSubstr("'abc'"));
  EXPECT_THAT(msg, HasSubstr("number"));
  msg = ErrorOf(Write(dir, "duration_s: .nan\n"));
  EXPECT_THAT(msg, HasSubstr("finite"));
  msg = ErrorOf(Write(dir, "imu:\n  preset: nope\n"));
  EXPECT_THAT(msg, HasSubstr("imu.preset"));
  EXPECT_THAT(msg, HasSubstr("mpu9250"));
  msg = ErrorOf(Write(dir, "trials: 2.5\n"));
  EXPECT_THAT(msg, HasSubstr("integer"));
  msg = ErrorOf(Write(dir, "motion:\n  j2:\n    f_min_hz: 2\n    f_max_hz: 1\n"));
  EXPECT_THAT(msg, HasSubstr("motion.j2.f_max_hz"));
  msg = ErrorOf(Write(dir, "duration_s: 20\nanalysis: {subset_s: 40}\n"));
  EXPECT_THAT(msg, HasSubstr("analysis.subset_s"));
  msg = ErrorOf(Write(dir, "imu: 5\n"));
  EXPECT_THAT(msg, HasSubstr("imu"));
}

TEST(Scenario, MalformedYamlAndMissingFile) {
  rfutest::TempDir dir;
  const std::string msg = ErrorOf(Write(dir, "imu:\n  preset: [mpu9250\n  x: 1\n"));
  EXPECT_THAT(msg, HasSubstr("malformed YAML"));
  EXPECT_THAT(msg, HasSubstr("s.yaml:"));
  EXPECT_THAT(ErrorOf(dir / "absent.yaml"), HasSubstr("absent.yaml"));
  EXPECT_THAT(ErrorOf(Write(dir, "")), HasSubstr("empty"));
}

TEST(Scenario, ModelPathsResolveRelativeToTheScenario) {
  rfutest::TempDir dir;
  const auto s = simgen::LoadScenario(Write(dir, "model: ../models/mine.xml\n"));
  EXPECT_EQ(s.model, dir.path() / "../models/mine.xml");
}

}  // namespace
