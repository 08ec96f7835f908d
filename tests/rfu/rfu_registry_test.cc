// The registry of RFU methods (rfu/rfu_method.h): the names and their order, what each entry says
// about itself, the status names and the parameter checks. The methods' answers are checked in
// rfu_methods_test.cc against planted corrections.

#include <cmath>
#include <map>
#include <set>

#include "rfu/rfu_methods.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

TEST(RfuRegistry, TheElevenMethodsInTheOrderTheyAreRun) {
  const std::vector<std::string> expected = {"none",
                                             "static",
                                             "linear",
                                             "joint_axis",
                                             "gravity",
                                             "fixed_fusion",
                                             "heading",
                                             "yi2021",
                                             "yi2021_jc",
                                             "multi_vector",
                                             "multi_vector_smooth"};
  std::vector<std::string> names;
  for (const rfu::RfuMethodInfo& m : rfu::RfuMethods()) {
    names.push_back(m.name);
    EXPECT_FALSE(m.summary.empty()) << m.name;
    EXPECT_NE(m.make, nullptr) << m.name;
    // A causal method has no batch of its own: the batch is its stream over the series.
    EXPECT_EQ(m.causal, m.batch == nullptr) << m.name;
  }
  EXPECT_EQ(names, expected);
  EXPECT_EQ(rfu::RfuMethodNames(), expected);
  EXPECT_EQ(&rfu::FindRfuMethod("heading"), &rfu::RfuMethods()[6]);
}

TEST(RfuRegistry, AnUnknownNameIsRejectedNamingTheKnownOnes) {
  try {
    rfu::FindRfuMethod("gravty");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'gravty'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("none, static, linear, joint_axis, gravity"));
  }
  EXPECT_THROW(rfu::RfuStream("gravty", Vec3::UnitZ(), Vec3::UnitZ()), std::invalid_argument);
  EXPECT_FALSE(rfu::UsesJointCentre("gravty", {}));
}

TEST(RfuRegistry, WhatEachMethodSaysAboutItself) {
  const std::set<std::string> non_causal = {"static", "linear", "joint_axis",
                                            "multi_vector_smooth"};
  const std::set<std::string> hinge = {"joint_axis", "heading", "yi2021", "yi2021_jc"};
  rfu::RfuParams raw;
  raw.gravity.acc_source = "raw";
  for (const rfu::RfuMethodInfo& m : rfu::RfuMethods()) {
    EXPECT_EQ(m.causal, !non_causal.count(m.name)) << m.name;
    EXPECT_EQ(m.needs_hinge, hinge.count(m.name) == 1) << m.name;
    const bool always =
        m.name == "yi2021_jc" || m.name == "multi_vector" || m.name == "multi_vector_smooth";
    EXPECT_EQ(rfu::UsesJointCentre(m.name, {}), always || m.name == "gravity") << m.name;
    EXPECT_EQ(rfu::UsesJointCentre(m.name, raw), always) << m.name;
    // Only yi2021's stream has a weight (its initial one before any fit).
    const auto stream = m.make({}, {});
    if (m.name == "yi2021" || m.name == "yi2021_jc") {
      EXPECT_EQ(stream->weight(), 0.5) << m.name;
    } else {
      EXPECT_TRUE(std::isnan(stream->weight())) << m.name;
    }
  }
}

TEST(RfuRegistry, ParameterKeysAreUniquePerMethodAndNameTheFlatSweepKeys) {
  std::map<std::string, std::vector<std::string>> expected = {
      {"none", {}},
      {"static", {}},
      {"linear", {}},
      {"joint_axis", {"joint_axis_min_rate_rad_s", "joint_axis_smoothing_time_s"}},
      {"gravity", {"gravity_smoothing_time_s", "gravity_acc_source"}},
      {"fixed_fusion", {"fixed_weight"}},
      {"heading", {"heading_window_s", "heading_time_constant_s"}},
      {"yi2021", {"yi_window", "yi_interval", "yi_initial_weight", "yi_smoothing_time_s"}},
      {"yi2021_jc", {"yi_window", "yi_interval", "yi_initial_weight", "yi_smoothing_time_s"}}};
  const std::vector<std::string> mv = {
      "multi_vector_tilt_walk_rad_sqrt_s", "multi_vector_heading_walk_rad_sqrt_s",
      "multi_vector_initial_std_rad",      "multi_vector_acc_noise_m_s2",
      "multi_vector_mag_noise_rad",        "multi_vector_axis_noise_rad",
      "multi_vector_mag_norm_tolerance",   "multi_vector_mag_dip_tolerance_rad",
      "multi_vector_robust_scale",         "multi_vector_observability_window_s"};
  expected["multi_vector"] = mv;
  expected["multi_vector_smooth"] = mv;
  for (const rfu::RfuMethodInfo& m : rfu::RfuMethods()) EXPECT_EQ(m.param_keys, expected[m.name]);
}

TEST(RfuRegistry, StatusNames) {
  EXPECT_EQ(rfu::ToString(rfu::RfuStatus::kOk), "ok");
  EXPECT_EQ(rfu::ToString(rfu::RfuStatus::kNoCalibration), "no_calibration");
  EXPECT_EQ(rfu::ToString(rfu::RfuStatus::kOneCalibration), "one_calibration");
  EXPECT_EQ(rfu::ToString(rfu::RfuStatus::kDegenerate), "degenerate");
  EXPECT_EQ(rfu::ToString(rfu::RfuStatus::kNoMagnetometer), "no_magnetometer");
}

TEST(RfuParams, ValidateNamesTheFieldAndTheValue) {
  auto message = [](const rfu::RfuParams& p) {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({}), "no error");
  rfu::RfuParams p;
  p.yi.window = 1;
  EXPECT_EQ(message(p), "RfuParams.yi.window = 1: must be >= 2");
  p = {};
  p.yi.interval = 0;
  EXPECT_EQ(message(p), "RfuParams.yi.interval = 0: must be >= 1");
  p = {};
  p.gravity.smoothing_time_s = 0.0;
  EXPECT_EQ(message(p), "RfuParams.gravity.smoothing_time_s = 0.000000: must be > 0");
  p = {};
  p.gravity.acc_source = "centre";
  EXPECT_EQ(message(p), "RfuParams.gravity.acc_source = 'centre': must be joint_centre or raw");
  p = {};
  p.joint_axis.smoothing_time_s = -1.0;
  EXPECT_THAT(message(p), ::testing::HasSubstr("RfuParams.joint_axis.smoothing_time_s = -1"));
  p = {};
  p.joint_axis.min_rate_rad_s = std::nan("");
  EXPECT_THAT(message(p), ::testing::HasSubstr("RfuParams.joint_axis.min_rate_rad_s = nan"));
  p = {};
  p.heading.window_s = 0.0;
  EXPECT_THAT(message(p), ::testing::HasSubstr("RfuParams.heading.window_s"));
  p = {};
  p.heading.time_constant_s = 0.0;
  EXPECT_THAT(message(p), ::testing::HasSubstr("RfuParams.heading.time_constant_s"));
  p = {};
  p.fixed_fusion.weight = 1.5;
  EXPECT_EQ(message(p), "RfuParams.fixed_fusion.weight = 1.500000: must be in [0, 1]");
  p = {};
  p.yi.initial_weight = -0.1;
  EXPECT_THAT(message(p), ::testing::HasSubstr("RfuParams.yi.initial_weight = -0.1"));
  p = {};
  p.yi.smoothing_time_s = -1.0;
  EXPECT_THAT(message(p), ::testing::HasSubstr("RfuParams.yi.smoothing_time_s = -1"));
  // The stream and the batch check them too.
  p = {};
  p.heading.window_s = 0.0;
  EXPECT_THROW(rfu::RfuStream("heading", Vec3::UnitZ(), Vec3::UnitZ(), p), std::invalid_argument);
  EXPECT_THROW(rfu::EstimateCorrection("none", {}, p), std::invalid_argument);
}

}  // namespace
