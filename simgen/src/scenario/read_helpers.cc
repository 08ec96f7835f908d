// The scenario reader's shared steps (scenario/read_helpers.h) and the closest-name search.
#include "scenario/read_helpers.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "rfu/units.h"
#include "rfulab/resources.h"
#include "simgen/scenario/scenario_fields.h"

namespace simgen {
namespace fs = std::filesystem;

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string ClosestName(const std::string& key, const std::vector<std::string>& valid) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& v : valid) {
    const std::size_t d = EditDistance(key, v);
    if (d < best_d) {
      best_d = d;
      best = v;
    }
  }
  return best_d <= std::max<std::size_t>(3, key.size() / 2) ? best : "";
}

namespace detail {
namespace {

// yaml-cpp 0.7 reads a quoted scalar whose closing quote never comes to the end of the file when
// the file ends in a newline (`name: "abc` then EOF loads name "abc "). Every quoted scalar is
// found again in the text from its mark and scanned for its closing quote by YAML's rules: in
// double quotes a backslash escapes the next character; in single quotes '' is a quote. Recursion
// is bounded by yaml-cpp's own depth guard.
bool QuoteCloses(std::string_view text, std::size_t open) {
  const char q = text[open];
  for (std::size_t i = open + 1; i < text.size(); ++i) {
    if (q == '"' && text[i] == '\\') {
      ++i;
    } else if (text[i] == q) {
      if (q == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;
      } else {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

// A triad's full scale must hold at least one code (TriadErrorParams::range), named by its scenario
// keys in the scenario's units (`*_unit` = SI per user unit).
void RequireRangeOfAnLsb(const Fields& f, const TriadErrorParams& t, const char* range_key,
                         double range_unit, const char* lsb_key, double lsb_unit) {
  if (t.lsb > 0.0 && t.range < t.lsb) {
    f.Fail(f.Path(range_key), fmt::format("{}", t.range / range_unit),
           fmt::format("must be at least one LSB ({} = {})", f.Path(lsb_key), t.lsb / lsb_unit));
  }
}

ManualMotionParams ReadMotion(Fields f, const ManualMotionParams& def) {
  ManualMotionParams p = def;
  ReadTable(f, ManualMotionFields(), p);
  f.Finish();
  if (p.f_max_hz < p.f_min_hz)
    f.Fail(f.Path("f_max_hz"), fmt::format("{}", p.f_max_hz), "must be >= f_min_hz");
  if (p.active_max_s < p.active_min_s)
    f.Fail(f.Path("active_max_s"), fmt::format("{}", p.active_max_s), "must be >= active_min_s");
  if (p.pause_max_s < p.pause_min_s)
    f.Fail(f.Path("pause_max_s"), fmt::format("{}", p.pause_max_s), "must be >= pause_min_s");
  return p;
}

// IMU error overrides in user units (deg, dps, mg, ug, %, ppm, us), converted to SI once, here.
ImuErrorParams ReadImuErrors(Fields& f, ImuErrorParams e) {
  constexpr double kDps = rfu::kRadPerDeg;
  constexpr double kMg = 1e-3 * kStandardGravity;
  constexpr double kUg = 1e-6 * kStandardGravity;
  {
    Fields g = f.Sub("gyr");
    auto& t = e.gyr;
    t.noise_density = kDps * g.Number("noise_density_dps_rthz", t.noise_density / kDps, 0.0, 100.0);
    t.bias_sigma = kDps * g.Vector("bias_sigma_dps", t.bias_sigma / kDps, 0.0, 1000.0);
    t.turn_on_sigma = kDps * g.Vector("turn_on_sigma_dps", t.turn_on_sigma / kDps, 0.0, 1000.0);
    t.bias_instability =
        kDps * g.Number("bias_instability_dps", t.bias_instability / kDps, 0.0, 100.0);
    t.bias_correlation_time_s =
        g.Number("bias_correlation_time_s", t.bias_correlation_time_s, 1e-3, 1e9);
    t.bias_random_walk =
        kDps * g.Number("bias_random_walk_dps_rts", t.bias_random_walk / kDps, 0.0, 100.0);
    t.scale_sigma = 0.01 * g.Number("scale_sigma_pct", 100.0 * t.scale_sigma, 0.0, 50.0);
    t.cross_axis_sigma =
        0.01 * g.Number("cross_axis_sigma_pct", 100.0 * t.cross_axis_sigma, 0.0, 50.0);
    t.lsb = kDps * g.Number("lsb_dps", t.lsb / kDps, 0.0, 100.0);
    t.range = kDps * g.Number("range_dps", t.range / kDps, 1.0, kInf);
    RequireRangeOfAnLsb(g, t, "range_dps", kDps, "lsb_dps", kDps);
    g.Finish();
  }
  {
    Fields a = f.Sub("acc");
    auto& t = e.acc;
    t.noise_density = kUg * a.Number("noise_density_ug_rthz", t.noise_density / kUg, 0.0, 1e5);
    t.bias_sigma = kMg * a.Vector("bias_sigma_mg", t.bias_sigma / kMg, 0.0, 1e4);
    t.turn_on_sigma = kMg * a.Vector("turn_on_sigma_mg", t.turn_on_sigma / kMg, 0.0, 1e4);
    t.bias_instability = kMg * a.Number("bias_instability_mg", t.bias_instability / kMg, 0.0, 1e4);
    t.bias_correlation_time_s =
        a.Number("bias_correlation_time_s", t.bias_correlation_time_s, 1e-3, 1e9);
    t.bias_random_walk =
        kMg * a.Number("bias_random_walk_mg_rts", t.bias_random_walk / kMg, 0.0, 1e4);
    t.scale_sigma = 0.01 * a.Number("scale_sigma_pct", 100.0 * t.scale_sigma, 0.0, 50.0);
    t.cross_axis_sigma =
        0.01 * a.Number("cross_axis_sigma_pct", 100.0 * t.cross_axis_sigma, 0.0, 50.0);
    t.lsb = kMg * a.Number("lsb_mg", t.lsb / kMg, 0.0, 1e4);
    t.range = kStandardGravity * a.Number("range_g", t.range / kStandardGravity, 0.1, kInf);
    RequireRangeOfAnLsb(a, t, "range_g", kStandardGravity, "lsb_mg", kMg);
    a.Finish();
  }
  {
    Fields m = f.Sub("mag");
    auto& t = e.mag;
    t.noise_rms = m.Number("noise_rms_uT", t.noise_rms, 0.0, 1e3);
    t.bias_sigma = m.Vector("hard_iron_sigma_uT", t.bias_sigma, 0.0, 1e4);
    t.turn_on_sigma = m.Vector("turn_on_sigma_uT", t.turn_on_sigma, 0.0, 1e4);
    t.scale_sigma = 0.01 * m.Number("soft_iron_scale_sigma_pct", 100.0 * t.scale_sigma, 0.0, 50.0);
    t.cross_axis_sigma =
        0.01 * m.Number("soft_iron_cross_sigma_pct", 100.0 * t.cross_axis_sigma, 0.0, 50.0);
    t.lsb = m.Number("lsb_uT", t.lsb, 0.0, 1e3);
    t.range = m.Number("range_uT", t.range, 1.0, kInf);
    RequireRangeOfAnLsb(m, t, "range_uT", 1.0, "lsb_uT", 1.0);
    m.Finish();
  }
  e.g_sensitivity_sigma = (kDps / kStandardGravity) *
                          f.Number("g_sensitivity_sigma_dps_per_g",
                                   e.g_sensitivity_sigma * kStandardGravity / kDps, 0.0, 100.0);
  e.clock_ppm_sigma = f.Number("clock_ppm_sigma", e.clock_ppm_sigma, 0.0, 1e5);
  e.jitter_sigma_s = 1e-6 * f.Number("jitter_sigma_us", 1e6 * e.jitter_sigma_s, 0.0, 1e5);
  return e;
}

nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json TriadJson(const TriadErrorParams& t, const std::string& unit) {
  return {
      {"noise_density_" + unit + "_rthz", t.noise_density},
      {"noise_rms_" + unit, t.noise_rms},
      {"bias_sigma_" + unit, {t.bias_sigma.x(), t.bias_sigma.y(), t.bias_sigma.z()}},
      {"turn_on_sigma_" + unit, {t.turn_on_sigma.x(), t.turn_on_sigma.y(), t.turn_on_sigma.z()}},
      {"bias_instability_" + unit, t.bias_instability},
      {"bias_correlation_time_s", t.bias_correlation_time_s},
      {"bias_random_walk_" + unit + "_rts", t.bias_random_walk},
      {"scale_sigma", t.scale_sigma},
      {"cross_axis_sigma", t.cross_axis_sigma},
      {"lsb_" + unit, t.lsb},
      {"range_" + unit, NumberOrNull(t.range)}};
}

// The names of the shipped models (models/*.xml), comma separated.
std::string ShippedModels() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(rfulab::ModelsDir(), ec)) {
    if (e.path().extension() == ".xml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

void CheckQuotedScalarsClosed(const YAML::Node& node, std::string_view text, const fs::path& file) {
  if (node.IsScalar()) {
    const YAML::Mark m = node.Mark();
    if (node.Tag() == "!" && m.pos >= 0 && static_cast<std::size_t>(m.pos) < text.size()) {
      const auto pos = static_cast<std::size_t>(m.pos);
      if ((text[pos] == '"' || text[pos] == '\'') && !QuoteCloses(text, pos)) {
        throw ScenarioError(fmt::format(
            "{}:{}: malformed YAML: the {}-quoted string opened at column {} is never "
            "closed",
            file.string(), m.line + 1, text[pos] == '"' ? "double" : "single", m.column + 1));
      }
    }
  } else if (node.IsMap()) {
    for (const auto& kv : node) {
      CheckQuotedScalarsClosed(kv.first, text, file);
      CheckQuotedScalarsClosed(kv.second, text, file);
    }
  } else if (node.IsSequence()) {
    for (const auto& v : node) CheckQuotedScalarsClosed(v, text, file);
  }
}

// A name that becomes part of a file or column name: not empty, no separators, spaces or control
// characters.
bool PlainName(const std::string& n) {
  if (n.empty() || n == "." || n == "..") return false;
  return std::none_of(n.begin(), n.end(), [](char ch) {
    const auto u = static_cast<unsigned char>(ch);
    return ch == '/' || ch == '\\' || ch == ',' || ch == ' ' || u < 0x20 || u == 0x7f;
  });
}

std::string PlainString(Fields& f, const std::string& key, const std::string& def, bool required) {
  if (required && !f.Has(key)) f.Fail(f.Path(key), "", "missing");
  const std::string v = f.String(key, def);
  if (!PlainName(v))
    f.Fail(f.Path(key), v,
           "must be a plain name (no spaces, commas, slashes or control characters)");
  return v;
}

std::string Names(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& n : v) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace detail
}  // namespace simgen
