#include "simgen/scenario_fields.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <stdexcept>

#include "rfu/filter.h"

namespace simgen {
namespace {

constexpr double kMaxSeed = 4611686018427387904.0;  // 2^62

template <class T>
std::vector<std::string> Keys(const FieldTable<T>& table) {
  std::vector<std::string> out;
  for (const auto& f : table) out.push_back(f.key);
  return out;
}

template <class T>
std::string Rows(const FieldTable<T>& table, const std::string& prefix, const T& defaults) {
  std::string md;
  for (const auto& f : table) {
    const std::string unit = f.unit.empty() ? "" : fmt::format(" [{}]", f.unit);
    md += fmt::format("| `{}{}` | `{}` | {} | {}{} |\n", prefix, f.key, FieldText(f, defaults),
                      FieldRangeText(f), f.doc, unit);
  }
  return md;
}

constexpr const char* kHeader = "| field | default | accepted | meaning |\n|---|---|---|---|\n";

// Keys of each kind's own top-level blocks, and the blocks every kind has.
const std::map<std::string, std::vector<std::string>>& KindKeys() {
  static const std::map<std::string, std::vector<std::string>> keys = {
      {GimbalSpec::kKind, {"encoders", "motion"}},
      {WalkingSpec::kKind, {"subjects", "walking"}},
      {RigSpec::kKind, {"imus", "motion", "pairs", "phases", "score_phases"}}};
  return keys;
}
const std::vector<std::string> kCommonKeys = {"name",       "kind", "model", "seed",    "trials",
                                              "duration_s", "imu",  "field", "analysis"};

std::optional<std::string> Unknown(const std::string& prefix, const std::string& key,
                                   const std::vector<std::string>& valid) {
  if (std::find(valid.begin(), valid.end(), key) != valid.end()) return std::nullopt;
  const std::string best = ClosestName(key, valid);
  return best.empty() ? "unknown key"
                      : fmt::format("unknown key (did you mean '{}{}'?)", prefix, best);
}

}  // namespace

const FieldTable<Scenario>& CommonFields() {
  static const FieldTable<Scenario> t = {
      {"seed",
       &Scenario::seed,
       0.0,
       kMaxSeed,
       {},
       "",
       "every random stream derives from it (`--seed` overrides)"},
      {"trials", &Scenario::trials, 1, 10000, {}, "", "number of trials (walking: per subject)"},
  };
  return t;
}

const FieldTable<WalkingSpec>& WalkingSpecFields() {
  static const FieldTable<WalkingSpec> t = {
      {"subjects",
       &WalkingSpec::subjects,
       1,
       10000,
       {},
       "",
       "kind `walking`: number of virtual subjects (70 % male)"},
  };
  return t;
}

const FieldTable<WalkingParams>& WalkingFields() {
  using W = WalkingParams;
  static const FieldTable<W> t = {
      {"mode",
       &W::mode,
       0,
       0,
       {"treadmill", "overground"},
       "",
       "`treadmill` (the pelvis oscillates about a fixed point) or `overground` (progression along "
       "+x)"},
      {"speed_m_s", &W::speed_m_s, 0.3, 3.0, {}, "m/s", "population mean walking speed"},
      {"speed_sd_m_s", &W::speed_sd_m_s, 0.0, 1.0, {}, "m/s", "between-subject SD of the speed"},
      {"stride_variability_pct",
       &W::stride_variability_pct,
       0.0,
       20.0,
       {},
       "%",
       "stride-to-stride variation of the stride frequency, RMS"},
      {"amplitude_sd_pct",
       &W::amplitude_sd_pct,
       0.0,
       40.0,
       {},
       "%",
       "between-subject SD of each joint's range"},
      {"offset_sd_deg",
       &W::offset_sd_deg,
       0.0,
       20.0,
       {},
       "°",
       "between-subject SD of each joint angle's offset"},
      {"misalignment_min_deg",
       &W::misalignment_min_deg,
       0.0,
       90.0,
       {},
       "°",
       "IMU mounting misalignment per subject, drawn uniformly from [min, max]"},
      {"misalignment_max_deg",
       &W::misalignment_max_deg,
       0.0,
       90.0,
       {},
       "°",
       "upper end of the misalignment, at least `misalignment_min_deg`"},
      {"static_s", &W::static_s, 0.5, 600.0, {}, "s", "static pose phases of the protocol"},
      {"functional_s", &W::functional_s, 2.0, 600.0, {}, "s", "functional calibration phases"},
      {"hip_abduction_s", &W::hip_abduction_s, 2.0, 600.0, {}, "s", "hip abduction phases"},
      {"transition_s", &W::transition_s, 0.0, 600.0, {}, "s", "transitions between phases"},
  };
  return t;
}

const FieldTable<EncoderParams>& EncoderFields() {
  using E = EncoderParams;
  static const FieldTable<E> t = {
      {"rate_hz", &E::rate_hz, 1.0, 100000.0, {}, "Hz", "Hall encoder rate (the paper: 500 Hz)"},
      {"resolution_bits",
       &E::resolution_bits,
       1,
       32,
       {},
       "",
       "counts per turn = 2^bits (AS5048-class magnetic encoder, 14 bits: 0.022°)"},
      {"noise_deg", &E::noise_deg, 0.0, 10.0, {}, "°", "white noise before quantisation, 1σ"},
  };
  return t;
}

const FieldTable<ManualMotionParams>& ManualMotionFields() {
  using M = ManualMotionParams;
  static const FieldTable<M> t = {
      {"amplitude_deg",
       &M::amplitude_deg,
       0.0,
       170.0,
       {},
       "°",
       "amplitude of an equivalent sinusoid during activity"},
      {"f_min_hz", &M::f_min_hz, 1e-3, 20.0, {}, "Hz", "lower end of the random signal's band"},
      {"f_max_hz", &M::f_max_hz, 1e-3, 20.0, {}, "Hz", "upper end, at least `f_min_hz`"},
      {"components", &M::components, 1, 100, {}, "", "number of sinusoids"},
      {"rest_start_s",
       &M::rest_start_s,
       0.0,
       1e6,
       {},
       "s",
       "still at the start (the filters initialise here)"},
      {"active_min_s",
       &M::active_min_s,
       1e-3,
       1e6,
       {},
       "s",
       "shortest active span (spans are drawn uniformly)"},
      {"active_max_s",
       &M::active_max_s,
       1e-3,
       1e6,
       {},
       "s",
       "longest active span, at least `active_min_s`"},
      {"pause_min_s", &M::pause_min_s, 0.0, 1e6, {}, "s", "shortest pause"},
      {"pause_max_s", &M::pause_max_s, 0.0, 1e6, {}, "s", "longest pause, at least `pause_min_s`"},
      {"ramp_s", &M::ramp_s, 1e-3, 1e3, {}, "s", "envelope transition time"},
  };
  return t;
}

const FieldTable<EarthFieldParams>& EarthFieldFields() {
  using F = EarthFieldParams;
  static const FieldTable<F> t = {
      {"earth_strength_uT", &F::strength_uT, 0.0, 1000.0, {}, "µT", "Earth field intensity"},
      {"earth_inclination_deg", &F::inclination_deg, -90.0, 90.0, {}, "°", "dip, positive down"},
      {"earth_declination_deg",
       &F::declination_deg,
       -180.0,
       180.0,
       {},
       "°",
       "horizontal field East of the world's +y"},
  };
  return t;
}

const FieldTable<AnalysisScenario>& AnalysisFields() {
  using A = AnalysisScenario;
  static const FieldTable<A> t = {
      {"filter", &A::filter, 0, 0, rfu::AnalysisFilterNames(), "",
       "orientation filter of the study (docs/filters.md; `truth`: the simulated orientation): "
       "the names `--filter` accepts"},
      {"subset_s",
       &A::subset_s,
       0.1,
       86400.0,
       {},
       "s",
       "subset length of the gimbal's deviation analysis, at most `duration_s`"},
  };
  return t;
}

const FieldTable<rfu::ComplementaryParams>& ComplementaryFields() {
  using C = rfu::ComplementaryParams;
  static const FieldTable<C> t = {
      {"acc_time_constant_s",
       &C::acc_time_constant_s,
       1e-3,
       1e6,
       {},
       "s",
       "inclination correction time constant"},
      {"mag_time_constant_s",
       &C::mag_time_constant_s,
       1e-3,
       1e6,
       {},
       "s",
       "heading correction time constant"},
      {"acc_norm_tolerance",
       &C::acc_norm_tolerance,
       1e-6,
       100.0,
       {},
       "",
       "relative \\|acc\\| deviation at which the acc weight reaches 0"},
      {"mag_norm_tolerance",
       &C::mag_norm_tolerance,
       1e-6,
       100.0,
       {},
       "",
       "relative \\|mag\\| deviation at which the mag weight reaches 0"},
      {"mag_dip_tolerance_deg",
       &C::mag_dip_tolerance_deg,
       1e-6,
       180.0,
       {},
       "°",
       "dip deviation at which the mag weight reaches 0"},
  };
  return t;
}

std::vector<std::string> FieldDocBlocks() {
  return {"common", "walking", "encoders", "motion", "field", "analysis"};
}

std::string FieldDocTable(const std::string& block) {
  std::string md = kHeader;
  if (block == "common") {
    const Scenario defaults;
    const WalkingSpec walking;
    md += Rows(CommonFields(), "", defaults);
    md += Rows(WalkingSpecFields(), "", walking);
  } else if (block == "walking") {
    md += Rows(WalkingFields(), "walking.", WalkingParams{});
  } else if (block == "encoders") {
    md += Rows(EncoderFields(), "encoders.", EncoderParams{});
  } else if (block == "motion") {
    // One column of defaults per hinge.
    const GimbalMotionScenario d;
    md = "| field | default (j1, j2, j3) | accepted | meaning |\n|---|---|---|---|\n";
    for (const auto& f : ManualMotionFields()) {
      const std::string unit = f.unit.empty() ? "" : fmt::format(" [{}]", f.unit);
      md += fmt::format("| `{}` | {}, {}, {} | {} | {}{} |\n", f.key, FieldText(f, d.j1),
                        FieldText(f, d.j2), FieldText(f, d.j3), FieldRangeText(f), f.doc, unit);
    }
  } else if (block == "field") {
    md += Rows(EarthFieldFields(), "field.", EarthFieldParams{});
  } else if (block == "analysis") {
    md += Rows(AnalysisFields(), "analysis.", AnalysisScenario{});
    md += Rows(ComplementaryFields(), "analysis.complementary.", rfu::ComplementaryParams{});
  } else {
    throw std::invalid_argument("no field docs block '" + block + "'");
  }
  return md;
}

std::optional<std::string> CheckScenarioKey(const std::string& kind, const std::string& key) {
  // The path's names, without list indices ("field.dipoles[0].p_m" -> field, dipoles, p_m).
  std::vector<std::string> names;
  std::size_t i = 0;
  while (i <= key.size()) {
    const std::size_t end = std::min(key.find('.', i), key.size());
    std::string part = key.substr(i, end - i);
    part = part.substr(0, part.find('['));
    names.push_back(part);
    i = end + 1;
  }
  const auto& kinds = KindKeys();
  const auto own = kinds.find(kind);
  if (own == kinds.end()) return fmt::format("no kind '{}'", kind);
  std::vector<std::string> top = kCommonKeys;
  top.insert(top.end(), own->second.begin(), own->second.end());
  if (std::find(top.begin(), top.end(), names[0]) == top.end()) {
    for (const auto& [other, keys] : kinds) {
      if (std::find(keys.begin(), keys.end(), names[0]) != keys.end())
        return fmt::format("belongs to kind '{}' (this scenario is kind '{}')", other, kind);
    }
    return Unknown("", names[0], top);
  }
  if (names.size() < 2) return std::nullopt;
  const std::string& block = names[0];
  const std::string& sub = names[1];
  if (block == "walking") {
    std::vector<std::string> valid = Keys(WalkingFields());
    valid.push_back("motion_file");
    return Unknown("walking.", sub, valid);
  }
  if (block == "encoders") return Unknown("encoders.", sub, Keys(EncoderFields()));
  if (block == "motion" && kind == GimbalSpec::kKind) {
    if (auto e = Unknown("motion.", sub, {"j1", "j2", "j3"})) return e;
    if (names.size() > 2)
      return Unknown("motion." + sub + ".", names[2], Keys(ManualMotionFields()));
    return std::nullopt;
  }
  if (block == "analysis") {
    std::vector<std::string> valid = Keys(AnalysisFields());
    valid.push_back("complementary");
    if (auto e = Unknown("analysis.", sub, valid)) return e;
    if (sub == "complementary" && names.size() > 2)
      return Unknown("analysis.complementary.", names[2], Keys(ComplementaryFields()));
    return std::nullopt;
  }
  if (block == "field") {
    std::vector<std::string> valid = Keys(EarthFieldFields());
    for (const char* k :
         {"preset", "dipoles", "gradient_uT_per_m", "gradient_origin_m", "heading_zones"})
      valid.push_back(k);
    return Unknown("field.", sub, valid);
  }
  return std::nullopt;  // imu.*, a rig's blocks: checked by LoadScenario
}

}  // namespace simgen
