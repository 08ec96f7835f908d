#include "simgen/scenario.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "rfu/units.h"
#include "rfulab/version.h"

namespace simgen {
namespace fs = std::filesystem;
namespace {

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// A YAML mapping whose keys are checked: every key read is remembered, Finish() rejects the rest.
class Fields {
 public:
  Fields(YAML::Node node, const fs::path& file, std::string prefix)
      : node_(std::move(node)), file_(file), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) Fail(prefix_.empty() ? "(top level)" : prefix_, "", "must be a mapping");
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& value, const std::string& what) const {
    const std::string v = value.empty() ? "" : fmt::format(": value '{}'", value);
    throw ScenarioError(fmt::format("{}: field '{}'{}: {}", file_.string(), field, v, what));
  }

  std::string Path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

  YAML::Node Get(const std::string& key) {
    known_.insert(key);
    if (!node_ || !node_.IsMap()) return YAML::Node();
    return node_[key];
  }

  double Number(const std::string& key, double def, double lo, double hi) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    double v = 0.0;
    const std::string text = n.IsScalar() ? n.Scalar() : "";
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) Fail(Path(key), text, "must be a number");
    if (!std::isfinite(v)) Fail(Path(key), text, "must be finite");
    if (!(v >= lo && v <= hi)) Fail(Path(key), text, fmt::format("must be within [{}, {}]", lo, hi));
    return v;
  }

  long long Integer(const std::string& key, long long def, long long lo, long long hi) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    long long v = 0;
    const std::string text = n.IsScalar() ? n.Scalar() : "";
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) Fail(Path(key), text, "must be an integer");
    if (v < lo || v > hi) Fail(Path(key), text, fmt::format("must be within [{}, {}]", lo, hi));
    return v;
  }

  std::string String(const std::string& key, const std::string& def, const std::vector<std::string>& allowed = {}) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    if (!n.IsScalar()) Fail(Path(key), "", "must be a string");
    const std::string v = n.Scalar();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(Path(key), v, "must be one of: " + list);
    }
    return v;
  }

  rfu::Vec3 Vector(const std::string& key, const rfu::Vec3& def, double lo, double hi) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    if (n.IsScalar()) {
      const double v = Number(key, 0.0, lo, hi);
      return rfu::Vec3::Constant(v);
    }
    if (!n.IsSequence() || n.size() != 3) Fail(Path(key), "", "must be a number or a list of 3 numbers");
    rfu::Vec3 out;
    for (std::size_t i = 0; i < 3; ++i) {
      double v = 0.0;
      const std::string text = n[i].IsScalar() ? n[i].Scalar() : "";
      if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
        Fail(fmt::format("{}[{}]", Path(key), i), text, "must be a finite number");
      }
      if (!(v >= lo && v <= hi)) Fail(fmt::format("{}[{}]", Path(key), i), text, fmt::format("must be within [{}, {}]", lo, hi));
      out[static_cast<Eigen::Index>(i)] = v;
    }
    return out;
  }

  Fields Sub(const std::string& key) { return Fields(Get(key), file_, Path(key)); }

  void Finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (known_.count(key)) continue;
      std::string best;
      std::size_t best_d = 1000;
      for (const auto& k : known_) {
        const std::size_t d = EditDistance(key, k);
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      const std::string hint = best_d <= std::max<std::size_t>(3, key.size() / 2)
                                   ? fmt::format(" (did you mean '{}'?)", Path(best))
                                   : "";
      throw ScenarioError(fmt::format("{}:{}: unknown key '{}'{}", file_.string(), kv.first.Mark().line + 1,
                                      Path(key), hint));
    }
  }

 private:
  YAML::Node node_;
  fs::path file_;
  std::string prefix_;
  std::set<std::string> known_;
};

ManualMotionParams ReadMotion(Fields f, const ManualMotionParams& def) {
  ManualMotionParams p;
  p.amplitude_deg = f.Number("amplitude_deg", def.amplitude_deg, 0.0, 170.0);
  p.f_min_hz = f.Number("f_min_hz", def.f_min_hz, 1e-3, 20.0);
  p.f_max_hz = f.Number("f_max_hz", def.f_max_hz, 1e-3, 20.0);
  p.components = static_cast<int>(f.Integer("components", def.components, 1, 100));
  p.rest_start_s = f.Number("rest_start_s", def.rest_start_s, 0.0, 1e6);
  p.active_min_s = f.Number("active_min_s", def.active_min_s, 1e-3, 1e6);
  p.active_max_s = f.Number("active_max_s", def.active_max_s, 1e-3, 1e6);
  p.pause_min_s = f.Number("pause_min_s", def.pause_min_s, 0.0, 1e6);
  p.pause_max_s = f.Number("pause_max_s", def.pause_max_s, 0.0, 1e6);
  p.ramp_s = f.Number("ramp_s", def.ramp_s, 1e-3, 1e3);
  f.Finish();
  if (p.f_max_hz < p.f_min_hz) f.Fail(f.Path("f_max_hz"), fmt::format("{}", p.f_max_hz), "must be >= f_min_hz");
  if (p.active_max_s < p.active_min_s) f.Fail(f.Path("active_max_s"), fmt::format("{}", p.active_max_s), "must be >= active_min_s");
  if (p.pause_max_s < p.pause_min_s) f.Fail(f.Path("pause_max_s"), fmt::format("{}", p.pause_max_s), "must be >= pause_min_s");
  return p;
}

nlohmann::json MotionJson(const ManualMotionParams& p) {
  return {{"amplitude_deg", p.amplitude_deg}, {"f_min_hz", p.f_min_hz},         {"f_max_hz", p.f_max_hz},
          {"components", p.components},       {"rest_start_s", p.rest_start_s}, {"active_min_s", p.active_min_s},
          {"active_max_s", p.active_max_s},   {"pause_min_s", p.pause_min_s},   {"pause_max_s", p.pause_max_s},
          {"ramp_s", p.ramp_s}};
}

nlohmann::json VecJson(const rfu::Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Scenario LoadScenario(const fs::path& file) {
  if (!fs::exists(file)) throw ScenarioError(fmt::format("{}: scenario file does not exist", file.string()));
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw ScenarioError(fmt::format("{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1, e.msg));
  }
  if (!root || root.IsNull()) throw ScenarioError(fmt::format("{}: empty scenario", file.string()));
  Scenario s;
  s.file = file;
  Fields top(root, file, "");
  s.name = top.String("name", file.stem().string());
  s.kind = top.String("kind", "gimbal", {"gimbal"});
  const std::string model = top.String("model", "gimbal");
  // A bare name is a shipped model (models/<name>.xml); anything else is a path relative to the scenario.
  if (model.find('/') == std::string::npos && model.find(".xml") == std::string::npos) {
    s.model = fs::path(rfulab::kModelsDir) / (model + ".xml");
  } else {
    const fs::path p(model);
    s.model = p.is_absolute() ? p : fs::absolute(file).parent_path() / p;
  }
  s.seed = static_cast<std::uint64_t>(top.Integer("seed", 1, 0, (1LL << 62)));
  s.trials = static_cast<int>(top.Integer("trials", 5, 1, 10000));
  s.duration_s = top.Number("duration_s", 120.0, 1.0, 86400.0);

  {
    Fields f = top.Sub("imu");
    s.imu.sample_period_ms = f.Number("sample_period_ms", 13.5, 0.1, 1000.0);
    s.imu.preset = f.String("preset", "mpu9250", ImuErrorParams::PresetNames());
    ImuErrorParams e = ImuErrorParams::Preset(s.imu.preset);
    // Overrides, in user units (deg, dps, mg): converted once here.
    constexpr double kG = 9.80665;
    e.gyr_noise_density = rfu::DegToRad(f.Number("gyr_noise_density_dps_rthz", rfu::RadToDeg(e.gyr_noise_density), 0.0, 10.0));
    e.acc_noise_density = 1e-6 * kG * f.Number("acc_noise_density_ug_rthz", e.acc_noise_density / (1e-6 * kG), 0.0, 1e5);
    e.mag_noise_rms_uT = f.Number("mag_noise_rms_uT", e.mag_noise_rms_uT, 0.0, 100.0);
    e.gyr_bias_sigma = rfu::kRadPerDeg * f.Vector("gyr_bias_sigma_dps", e.gyr_bias_sigma * rfu::kDegPerRad, 0.0, 100.0);
    e.acc_bias_sigma = 1e-3 * kG * f.Vector("acc_bias_sigma_mg", e.acc_bias_sigma / (1e-3 * kG), 0.0, 1000.0);
    e.mag_hard_iron_sigma_uT = f.Vector("mag_hard_iron_sigma_uT", e.mag_hard_iron_sigma_uT, 0.0, 1000.0);
    s.imu.errors = e;
    f.Finish();
  }
  {
    Fields f = top.Sub("encoders");
    s.encoders.rate_hz = f.Number("rate_hz", 500.0, 1.0, 100000.0);
    s.encoders.resolution_bits = static_cast<int>(f.Integer("resolution_bits", 14, 1, 32));
    s.encoders.noise_deg = f.Number("noise_deg", 0.0, 0.0, 10.0);
    f.Finish();
  }
  {
    Fields f = top.Sub("field");
    s.field.strength_uT = f.Number("earth_strength_uT", 50.0, 0.0, 1000.0);
    s.field.inclination_deg = f.Number("earth_inclination_deg", 60.0, -90.0, 90.0);
    s.field.declination_deg = f.Number("earth_declination_deg", 0.0, -180.0, 180.0);
    f.Finish();
  }
  {
    Fields f = top.Sub("motion");
    ManualMotionParams d1, d2, d3;
    d1.amplitude_deg = 15.0;
    d2.amplitude_deg = 45.0;
    d3.amplitude_deg = 15.0;
    s.motion.j1 = ReadMotion(f.Sub("j1"), d1);
    s.motion.j2 = ReadMotion(f.Sub("j2"), d2);
    s.motion.j3 = ReadMotion(f.Sub("j3"), d3);
    f.Finish();
  }
  {
    Fields f = top.Sub("analysis");
    s.analysis.filter = f.String("filter", "complementary", {"complementary", "truth"});
    s.analysis.subset_s = f.Number("subset_s", 40.0, 0.1, 86400.0);
    f.Finish();
  }
  top.Finish();
  if (s.analysis.subset_s > s.duration_s) {
    top.Fail("analysis.subset_s", fmt::format("{}", s.analysis.subset_s), "must not exceed duration_s");
  }
  return s;
}

nlohmann::json Scenario::ToJson() const {
  const auto& e = imu.errors;
  return {
      {"name", name},
      {"kind", kind},
      {"model", model.filename().string()},
      {"seed", seed},
      {"trials", trials},
      {"duration_s", duration_s},
      {"imu",
       {{"sample_period_ms", imu.sample_period_ms},
        {"preset", imu.preset},
        {"gyr_noise_density_rad_s_rthz", e.gyr_noise_density},
        {"acc_noise_density_m_s2_rthz", e.acc_noise_density},
        {"mag_noise_rms_uT", e.mag_noise_rms_uT},
        {"gyr_bias_sigma_rad_s", VecJson(e.gyr_bias_sigma)},
        {"acc_bias_sigma_m_s2", VecJson(e.acc_bias_sigma)},
        {"mag_hard_iron_sigma_uT", VecJson(e.mag_hard_iron_sigma_uT)}}},
      {"encoders",
       {{"rate_hz", encoders.rate_hz}, {"resolution_bits", encoders.resolution_bits}, {"noise_deg", encoders.noise_deg}}},
      {"field",
       {{"earth_strength_uT", field.strength_uT},
        {"earth_inclination_deg", field.inclination_deg},
        {"earth_declination_deg", field.declination_deg}}},
      {"motion", {{"j1", MotionJson(motion.j1)}, {"j2", MotionJson(motion.j2)}, {"j3", MotionJson(motion.j3)}}},
      {"analysis", {{"filter", analysis.filter}, {"subset_s", analysis.subset_s}}},
  };
}

}  // namespace simgen
