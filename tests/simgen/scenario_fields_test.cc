// The scenario's field tables (simgen/scenario/scenario_fields.h). Independent answers: values
// planted in a YAML file come back in the struct and in ToJson; values beyond a row's range are
// refused naming the field and the value; docs/scenarios.md holds the tables the code generates
// (set RFULAB_UPDATE_DOCS=1 to rewrite them there).

#include "simgen/scenario/scenario_fields.h"

#include <fmt/format.h>

#include <cstdlib>
#include <functional>

#include "test_util.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// A value inside the row's range that is not its default: the middle of the range for numbers (the
// lower end for the lower bound of a span), the last choice for strings.
template <class T>
std::string Planted(const simgen::FieldDef<T>& f) {
  return std::visit(
      [&](auto m) -> std::string {
        using V = std::remove_reference_t<decltype(std::declval<T&>().*m)>;
        if constexpr (std::is_same_v<V, std::string>) {
          return f.choices.empty() ? "planted_text" : f.choices.back();
        } else if constexpr (std::is_same_v<V, double>) {
          // The lower end of a span's lower bound keeps it below the upper bound's default.
          if (f.key.find("_min") != std::string::npos) return fmt::format("{}", f.lo);
          return fmt::format("{}", 0.5 * (f.lo + f.hi));
        } else {
          return fmt::format("{}", static_cast<long long>(f.lo + (f.hi - f.lo) / 2));
        }
      },
      f.member);
}

// The YAML text of `path` = `value` ("walking.speed_m_s" -> "walking: {speed_m_s: 1.65}").
std::string Yaml(const std::string& path, const std::string& value) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) return path + ": " + value;
  return path.substr(0, dot) + ": {" + Yaml(path.substr(dot + 1), value) + "}";
}

// The JSON value at a dotted path.
const nlohmann::json& At(const nlohmann::json& j, const std::string& path) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) return j.at(path);
  return At(j.at(path.substr(0, dot)), path.substr(dot + 1));
}

template <class T>
void CheckTable(const simgen::FieldTable<T>& table, const std::string& prefix,
                const std::string& head,
                const std::function<const T&(const simgen::Scenario&)>& block) {
  const rfutest::TempDir dir;
  for (const auto& f : table) {
    SCOPED_TRACE(prefix + f.key);
    const std::string value = Planted(f);
    const fs::path file = dir / "s.yaml";
    rfutest::WriteFile(file, head + Yaml(prefix + f.key, value) + "\n");
    const simgen::Scenario sc = simgen::LoadScenario(file);
    // In the struct: the planted value.
    EXPECT_EQ(simgen::FieldText(f, block(sc)), value);
    // In the manifest's scenario block: the same value, under the same key.
    const nlohmann::json manifest = sc.ToJson();
    const nlohmann::json& j = At(manifest, prefix + f.key);
    const std::string text = j.is_string()            ? j.get<std::string>()
                             : j.is_number_unsigned() ? fmt::format("{}", j.get<std::uint64_t>())
                             : j.is_number_integer()  ? fmt::format("{}", j.get<long long>())
                                                      : fmt::format("{}", j.get<double>());
    EXPECT_EQ(text, value);
    // Beyond the range (or outside the choices): refused, naming the field and the value.
    const std::string bad = std::holds_alternative<std::string T::*>(f.member)
                                ? (f.choices.empty() ? "" : "not_a_choice")
                                : fmt::format("{}", f.hi * 2 + 1);
    if (bad.empty()) continue;
    rfutest::WriteFile(file, head + Yaml(prefix + f.key, bad) + "\n");
    try {
      simgen::LoadScenario(file);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const simgen::ScenarioError& e) {
      EXPECT_THAT(e.what(), HasSubstr(fmt::format("field '{}{}'", prefix, f.key)));
      EXPECT_THAT(e.what(), HasSubstr(fmt::format("value '{}'", bad)));
    }
  }
}

TEST(ScenarioFields, PlantedValuesRoundTripAndRangesAreEnforced) {
  using simgen::Scenario;
  CheckTable<Scenario>(simgen::CommonFields(), "", "",
                       [](const Scenario& s) -> const Scenario& { return s; });
  CheckTable<simgen::WalkingSpec>(
      simgen::WalkingSpecFields(), "", "kind: walking\n",
      [](const Scenario& s) -> const simgen::WalkingSpec& { return s.As<simgen::WalkingSpec>(); });
  CheckTable<simgen::WalkingParams>(simgen::WalkingFields(), "walking.", "kind: walking\n",
                                    [](const Scenario& s) -> const simgen::WalkingParams& {
                                      return s.As<simgen::WalkingSpec>().walking;
                                    });
  CheckTable<simgen::EncoderParams>(simgen::EncoderFields(), "encoders.", "",
                                    [](const Scenario& s) -> const simgen::EncoderParams& {
                                      return s.As<simgen::GimbalSpec>().encoders;
                                    });
  CheckTable<simgen::ManualMotionParams>(
      simgen::ManualMotionFields(), "motion.j2.", "duration_s: 86400\n",
      [](const Scenario& s) -> const simgen::ManualMotionParams& {
        return s.As<simgen::GimbalSpec>().motion.j2;
      });
  CheckTable<simgen::EarthFieldParams>(
      simgen::EarthFieldFields(), "field.", "",
      [](const Scenario& s) -> const simgen::EarthFieldParams& { return s.field.earth; });
  CheckTable<simgen::AnalysisScenario>(
      simgen::AnalysisFields(), "analysis.", "duration_s: 86400\n",
      [](const Scenario& s) -> const simgen::AnalysisScenario& { return s.analysis; });
}

// The filters' blocks come from the filter registry: every parameter of every filter is a
// scenario key analysis.<filter>.<key>, reaches the filter's Params, is written under the same key
// in the manifest when that filter is the study's, and is range-checked naming field and value.
TEST(ScenarioFields, EveryFilterParameterIsAScenarioKey) {
  const rfutest::TempDir dir;
  const fs::path file = dir / "s.yaml";
  for (const rfu::FilterInfo& f : rfu::Filters()) {
    for (const rfu::FilterParamDef& d : f.params) {
      const std::string path = "analysis." + f.name + "." + d.key;
      SCOPED_TRACE(path);
      const std::string value =
          d.is_number() ? fmt::format("{}", 0.5 * (d.lo + d.hi)) : d.choices.back();
      auto yaml = [&](const std::string& v) {
        return fmt::format("analysis:\n  filter: {}_6d\n  {}: {{{}: {}}}\n", f.name, f.name, d.key,
                           v);
      };
      rfutest::WriteFile(file, yaml(value));
      const simgen::Scenario sc = simgen::LoadScenario(file);
      rfu::FilterParams planted;
      d.Set(planted, value);
      EXPECT_EQ(d.Shown(sc.analysis.filter_params), d.Shown(planted));
      const nlohmann::json manifest = sc.ToJson();
      const nlohmann::json& j = At(manifest, path);
      EXPECT_EQ(j.is_string() ? j.get<std::string>() : fmt::format("{}", j.get<double>()), value);
      const std::string bad = d.is_number() ? fmt::format("{}", d.hi * 2 + 1) : "not_a_choice";
      rfutest::WriteFile(file, yaml(bad));
      try {
        simgen::LoadScenario(file);
        ADD_FAILURE() << "accepted " << bad;
      } catch (const simgen::ScenarioError& e) {
        EXPECT_THAT(e.what(), HasSubstr(fmt::format("field '{}'", path)));
        EXPECT_THAT(e.what(), HasSubstr(fmt::format("value '{}'", bad)));
      }
    }
  }
  // A combination the filter refuses: one line naming the block and the field.
  rfutest::WriteFile(file, "analysis:\n  yi2018: {k_min: 0.8, k_max: 0.5}\n");
  try {
    simgen::LoadScenario(file);
    ADD_FAILURE() << "accepted k_min > k_max";
  } catch (const simgen::ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field 'analysis.yi2018'"));
    EXPECT_THAT(e.what(), HasSubstr("k_min = 0.8"));
  }
  // Only the study's filter is written to the manifest; truth writes none.
  rfutest::WriteFile(file, "analysis: {filter: truth}\n");
  const nlohmann::json a = simgen::LoadScenario(file).ToJson().at("analysis");
  for (const rfu::FilterInfo& f : rfu::Filters()) EXPECT_FALSE(a.contains(f.name)) << f.name;
}

TEST(ScenarioFields, DefaultsAreTheStructsAndTheKinds) {
  const rfutest::TempDir dir;
  rfutest::WriteFile(dir / "g.yaml", "name: g\n");
  const simgen::Scenario g = simgen::LoadScenario(dir / "g.yaml");
  EXPECT_STREQ(g.kind(), "gimbal");
  EXPECT_EQ(g.duration_s, 120.0);
  EXPECT_EQ(g.As<simgen::GimbalSpec>().motion.j2.amplitude_deg, 45.0);
  EXPECT_EQ(g.As<simgen::GimbalSpec>().motion.j1.amplitude_deg, 15.0);
  EXPECT_EQ(g.model.filename(), "gimbal.xml");
  rfutest::WriteFile(dir / "w.yaml", "kind: walking\n");
  const simgen::Scenario w = simgen::LoadScenario(dir / "w.yaml");
  EXPECT_EQ(w.duration_s, 180.0);
  EXPECT_EQ(w.As<simgen::WalkingSpec>().subjects, 10);
  EXPECT_EQ(w.model.filename(), "lower_limb.xml");
  EXPECT_THROW((void)w.As<simgen::GimbalSpec>(), std::logic_error);
  // Each kind's manifest block holds its own fields only.
  const nlohmann::json gj = g.ToJson(), wj = w.ToJson();
  EXPECT_TRUE(gj.contains("encoders") && gj.contains("motion"));
  EXPECT_FALSE(gj.contains("walking") || gj.contains("subjects"));
  EXPECT_TRUE(wj.contains("walking") && wj.contains("subjects"));
  EXPECT_FALSE(wj.contains("encoders") || wj.contains("motion"));
}

TEST(ScenarioFields, AnotherKindsBlockIsNamedAsSuch) {
  const rfutest::TempDir dir;
  rfutest::WriteFile(dir / "s.yaml", "kind: gimbal\nwalking: {speed_m_s: 1}\n");
  try {
    simgen::LoadScenario(dir / "s.yaml");
    ADD_FAILURE() << "accepted a walking block in a gimbal scenario";
  } catch (const simgen::ScenarioError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field 'walking'"));
    EXPECT_THAT(e.what(), HasSubstr("belongs to kind 'walking'"));
  }
}

TEST(ScenarioFields, SweepKeysAreCheckedAgainstTheTables) {
  using simgen::CheckScenarioKey;
  EXPECT_FALSE(CheckScenarioKey("walking", "walking.speed_m_s"));
  EXPECT_FALSE(CheckScenarioKey("walking", "analysis.complementary.mag_time_constant_s"));
  EXPECT_FALSE(CheckScenarioKey("walking", "analysis.yi2018.c1"));
  EXPECT_EQ(CheckScenarioKey("walking", "analysis.madgwick.betta").value_or(""),
            "unknown key (did you mean 'analysis.madgwick.beta'?)");
  EXPECT_EQ(CheckScenarioKey("walking", "analysis.madgwik.beta").value_or(""),
            "unknown key (did you mean 'analysis.madgwick'?)");
  EXPECT_FALSE(CheckScenarioKey("walking", "field.dipoles[0].p_m"));
  EXPECT_FALSE(CheckScenarioKey("walking", "imu.gyr.noise_density_dps_rthz"));  // by LoadScenario
  EXPECT_FALSE(CheckScenarioKey("gimbal", "motion.j2.amplitude_deg"));
  EXPECT_EQ(CheckScenarioKey("walking", "walking.sped_m_s").value_or(""),
            "unknown key (did you mean 'walking.speed_m_s'?)");
  EXPECT_EQ(CheckScenarioKey("walking", "analysis.complementary.acc_time_constant").value_or(""),
            "unknown key (did you mean 'analysis.complementary.acc_time_constant_s'?)");
  EXPECT_EQ(CheckScenarioKey("walking", "field.earth_strength").value_or(""),
            "unknown key (did you mean 'field.earth_strength_uT'?)");
  EXPECT_THAT(CheckScenarioKey("walking", "encoders.rate_hz").value_or(""),
              HasSubstr("belongs to kind 'gimbal'"));
  EXPECT_THAT(CheckScenarioKey("rig", "subjects").value_or(""),
              HasSubstr("belongs to kind 'walking'"));
  // A rig's calibration protocol (a sweep axis over its timing).
  EXPECT_FALSE(CheckScenarioKey("rig", "calibration.static_s"));
  EXPECT_FALSE(CheckScenarioKey("rig", "calibration.functional.elbow_flexion"));
  EXPECT_EQ(CheckScenarioKey("rig", "calibration.frequncy_hz").value_or(""),
            "unknown key (did you mean 'calibration.frequency_hz'?)");
  EXPECT_THAT(CheckScenarioKey("walking", "calibration.static_s").value_or(""),
              HasSubstr("belongs to kind 'rig'"));
}

// docs/scenarios.md holds every generated table between `<!-- fields: NAME -->` and
// `<!-- end fields -->`.
TEST(ScenarioFields, DocsHoldTheGeneratedTables) {
  const fs::path doc = fs::path(RFULAB_SOURCE_DIR) / "docs" / "scenarios.md";
  std::string text = rfutest::ReadFile(doc);
  const bool update = std::getenv("RFULAB_UPDATE_DOCS") != nullptr;
  for (const std::string& block : simgen::FieldDocBlocks()) {
    SCOPED_TRACE(block);
    const std::string open = "<!-- fields: " + block + " -->\n", close = "<!-- end fields -->";
    const auto a = text.find(open);
    ASSERT_NE(a, std::string::npos) << doc << " has no " << open;
    const auto b = text.find(close, a);
    ASSERT_NE(b, std::string::npos) << doc << ": " << open << " is never closed";
    const std::string want = simgen::FieldDocTable(block);
    const std::string have = text.substr(a + open.size(), b - a - open.size());
    if (update) {
      text.replace(a + open.size(), have.size(), want);
    } else {
      EXPECT_EQ(have, want) << "docs/scenarios.md is out of date: rerun this test with "
                               "RFULAB_UPDATE_DOCS=1";
    }
  }
  if (update) rfutest::WriteFile(doc, text);
}

TEST(ScenarioFields, FilterDocsHoldTheGeneratedTable) {
  const fs::path doc = fs::path(RFULAB_SOURCE_DIR) / "docs" / "filters.md";
  std::string text = rfutest::ReadFile(doc);
  const std::string open = "<!-- filters -->\n", close = "<!-- end filters -->";
  const auto a = text.find(open);
  ASSERT_NE(a, std::string::npos) << doc << " has no " << open;
  const auto b = text.find(close, a);
  ASSERT_NE(b, std::string::npos) << doc << ": " << open << " is never closed";
  const std::string want = simgen::FilterDocTable();
  const std::string have = text.substr(a + open.size(), b - a - open.size());
  if (std::getenv("RFULAB_UPDATE_DOCS") != nullptr) {
    text.replace(a + open.size(), have.size(), want);
    rfutest::WriteFile(doc, text);
  } else {
    EXPECT_EQ(have, want) << "docs/filters.md is out of date: rerun this test with "
                             "RFULAB_UPDATE_DOCS=1";
  }
}

}  // namespace
