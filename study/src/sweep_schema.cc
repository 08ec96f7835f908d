#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <set>
#include <sstream>

#include "dataset/error.h"
#include "rfu/filter.h"
#include "rfu/rfu_methods.h"
#include "rfulab/version.h"
#include "simgen/core/rng.h"
#include "simgen/scenario/scenario.h"
#include "simgen/scenario/scenario_fields.h"
#include "study/sweep.h"
#include "sweep_internal.h"

namespace study {
namespace fs = std::filesystem;
using simgen::ScenarioError;
using sweep_internal::AxisColumn;
using sweep_internal::Fail;
using sweep_internal::Hex;
using sweep_internal::JobParams;
using sweep_internal::Join;
using sweep_internal::kResultColumns;
using sweep_internal::ReadText;
using sweep_internal::RfuFields;
using sweep_internal::Setup;

namespace sweep_internal {

const std::vector<std::string> kResultColumns = {
    "job", "replicate", "seed", "subject", "trial", "joint", "axis", "method", "metric", "value"};

std::vector<std::string> ResultHeader(const SweepSpec& spec) {
  std::vector<std::string> h = {"job"};
  for (const auto& a : spec.axes) h.push_back(a.name);
  h.insert(h.end(), kResultColumns.begin() + 1, kResultColumns.end());
  return h;
}

void AddResultRow(eval::TidyCsv& table, const ResultRow& row) {
  std::vector<std::string> c = {row.job};
  c.insert(c.end(), row.axis_labels.begin(), row.axis_labels.end());
  c.insert(c.end(), {std::to_string(row.replicate), std::to_string(row.seed), row.subject,
                     row.trial, row.joint, row.axis, row.method, row.metric, eval::Num(row.value)});
  table.Row(std::move(c));
}

namespace {
// The whole of `text` as a T (std::from_chars: no blanks, no '+'; "nan" and "inf" for doubles).
template <typename T>
bool ParseCell(const std::string& text, T& v) {
  const char* end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(text.data(), end, v);
  return !text.empty() && ec == std::errc() && stop == end;
}
}  // namespace

std::vector<ResultRow> ReadResultRows(const eval::TidyCsv& table, const SweepSpec& spec,
                                      const fs::path& file) {
  const std::vector<std::string>& header = table.columns();
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw dataset::FormatError(fmt::format("{}: line 1: column '{}': missing (columns '{}')",
                                             file.string(), name, Join(header, ",")));
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  std::vector<std::size_t> axis_columns;
  for (const auto& a : spec.axes) axis_columns.push_back(column(a.name));
  const std::size_t job = column("job"), replicate = column("replicate"), seed = column("seed"),
                    subject = column("subject"), trial = column("trial"), joint = column("joint"),
                    axis = column("axis"), method = column("method"), metric = column("metric"),
                    value = column("value");
  std::vector<ResultRow> rows(table.rows());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::vector<std::string>& cells = table.cells()[i];
    ResultRow& r = rows[i];
    auto number = [&](std::size_t c, auto& v, const char* expected) {
      if (!ParseCell(cells[c], v)) {
        throw dataset::FormatError(fmt::format("{}: line {}: column '{}': value '{}': expected {}",
                                               file.string(), i + 2, header[c], cells[c],
                                               expected));  // line 1 is the header
      }
    };
    r.job = cells[job];
    for (const std::size_t c : axis_columns) r.axis_labels.push_back(cells[c]);
    number(replicate, r.replicate, "an integer");
    number(seed, r.seed, "an unsigned integer");
    r.subject = cells[subject];
    r.trial = cells[trial];
    r.joint = cells[joint];
    r.axis = cells[axis];
    r.method = cells[method];
    r.metric = cells[metric];
    number(value, r.value, "a number");
  }
  return rows;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::vector<RfuField>& RfuFields() {
  using R = rfu::RfuParams;
  static const std::vector<RfuField> t = {
      {"joint_axis_min_rate_rad_s",
       +[](R& r) -> double& { return r.joint_axis.min_rate_rad_s; },
       {},
       "rad/s"},
      {"joint_axis_smoothing_time_s",
       +[](R& r) -> double& { return r.joint_axis.smoothing_time_s; },
       {},
       "s"},
      {"gravity_smoothing_time_s",
       +[](R& r) -> double& { return r.gravity.smoothing_time_s; },
       {},
       "s"},
      {"gravity_acc_source",
       +[](R& r) -> std::string& { return r.gravity.acc_source; },
       {"joint_centre", "raw"},
       ""},
      {"fixed_weight", +[](R& r) -> double& { return r.fixed_fusion.weight; }, {}, ""},
      {"heading_window_s", +[](R& r) -> double& { return r.heading.window_s; }, {}, "s"},
      {"heading_time_constant_s",
       +[](R& r) -> double& { return r.heading.time_constant_s; },
       {},
       "s"},
      {"yi_window", +[](R& r) -> int& { return r.yi.window; }, {}, "samples"},
      {"yi_interval", +[](R& r) -> int& { return r.yi.interval; }, {}, "samples"},
      {"yi_initial_weight", +[](R& r) -> double& { return r.yi.initial_weight; }, {}, ""},
      {"yi_smoothing_time_s", +[](R& r) -> double& { return r.yi.smoothing_time_s; }, {}, "s"},
      {"multi_vector_tilt_walk_rad_sqrt_s",
       +[](R& r) -> double& { return r.multi_vector.tilt_walk_rad_sqrt_s; },
       {},
       "rad/sqrt(s)"},
      {"multi_vector_heading_walk_rad_sqrt_s",
       +[](R& r) -> double& { return r.multi_vector.heading_walk_rad_sqrt_s; },
       {},
       "rad/sqrt(s)"},
      {"multi_vector_initial_std_rad",
       +[](R& r) -> double& { return r.multi_vector.initial_std_rad; },
       {},
       "rad"},
      {"multi_vector_acc_noise_m_s2",
       +[](R& r) -> double& { return r.multi_vector.acc_noise_m_s2; },
       {},
       "m/s^2"},
      {"multi_vector_mag_noise_rad",
       +[](R& r) -> double& { return r.multi_vector.mag_noise_rad; },
       {},
       "rad"},
      {"multi_vector_axis_noise_rad",
       +[](R& r) -> double& { return r.multi_vector.axis_noise_rad; },
       {},
       "rad"},
      {"multi_vector_mag_norm_tolerance",
       +[](R& r) -> double& { return r.multi_vector.mag_norm_tolerance; },
       {},
       ""},
      {"multi_vector_mag_dip_tolerance_rad",
       +[](R& r) -> double& { return r.multi_vector.mag_dip_tolerance_rad; },
       {},
       "rad"},
      {"multi_vector_robust_scale",
       +[](R& r) -> double& { return r.multi_vector.robust_scale; },
       {},
       ""},
      {"multi_vector_observability_window_s",
       +[](R& r) -> double& { return r.multi_vector.observability_window_s; },
       {},
       "s"},
  };
  return t;
}

}  // namespace sweep_internal

std::vector<std::string> RfuSweepKeys() {
  std::vector<std::string> keys;
  for (const auto& f : RfuFields()) keys.push_back(f.key);
  return keys;
}

namespace {

const std::vector<std::string> kTopKeys = {"name",   "base",    "seeds", "seed_mode",
                                           "filter", "methods", "axes"};
const std::vector<std::string> kAxisKeys = {"key", "name", "values", "labels"};

std::string Closest(const std::string& key, const std::vector<std::string>& valid) {
  std::string best;
  std::size_t d = std::string::npos;
  for (const auto& v : valid) {
    const std::size_t e = simgen::EditDistance(key, v);
    if (e < d) d = e, best = v;
  }
  return best;
}

std::string Flow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

void CheckKeys(const YAML::Node& map, const std::vector<std::string>& valid,
               const std::string& prefix, const Fail& fail) {
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(valid.begin(), valid.end(), k) == valid.end()) {
      fail(prefix + k, "", fmt::format("unknown key (did you mean '{}'?)", Closest(k, valid)));
    }
  }
}

}  // namespace

SweepSpec LoadSweep(const fs::path& file) {
  const Fail fail{file};
  const YAML::Node root = simgen::LoadYamlFile(file);
  if (!root.IsMap()) fail("", "", "a sweep file is a mapping (name, base, seeds, axes, ...)");
  CheckKeys(root, kTopKeys, "", fail);
  SweepSpec s;
  s.file = file;
  auto str = [&](const char* key, const std::string& def) {
    if (!root[key]) return def;
    if (!root[key].IsScalar()) fail(key, Flow(root[key]), "expected a string");
    return root[key].Scalar();
  };
  s.name = str("name", file.stem().string());
  if (!root["base"]) fail("base", "", "missing (the base scenario, relative to the sweep file)");
  {
    const fs::path b(str("base", ""));
    s.base = (b.is_absolute() ? b : fs::absolute(file).parent_path() / b).lexically_normal();
    if (!fs::is_regular_file(s.base)) fail("base", b.string(), "no such file");
  }
  // The base scenario's kind, for the axis keys' check (anything else wrong with the base is
  // reported when the jobs' scenarios are read).
  std::string base_kind = simgen::KindNames().front();
  {
    const YAML::Node b = simgen::LoadYamlFile(s.base);
    if (b.IsMap() && b["kind"] && b["kind"].IsScalar()) base_kind = b["kind"].Scalar();
  }
  const std::vector<std::string> kinds = simgen::KindNames();
  const bool known_kind = std::find(kinds.begin(), kinds.end(), base_kind) != kinds.end();
  if (root["seeds"]) {
    int n = 0;
    try {
      n = root["seeds"].as<int>();
    } catch (const YAML::Exception&) {
      fail("seeds", Flow(root["seeds"]), "expected an integer >= 1");
    }
    if (n < 1 || n > 10000) fail("seeds", std::to_string(n), "must be in [1, 10000]");
    s.seeds = n;
  }
  s.seed_mode = str("seed_mode", "common");
  if (s.seed_mode != "common" && s.seed_mode != "per_job")
    fail("seed_mode", s.seed_mode, "expected 'common' or 'per_job'");
  const std::vector<std::string> filters = rfu::AnalysisFilterNames();
  s.filter = str("filter", "");
  if (!s.filter.empty() && std::find(filters.begin(), filters.end(), s.filter) == filters.end()) {
    fail("filter", s.filter, "unknown filter (known: " + Join(filters) + ")");
  }
  if (root["methods"]) {
    if (!root["methods"].IsSequence())
      fail("methods", Flow(root["methods"]), "expected a list of RFU methods");
    const auto known = rfu::RfuMethodNames();
    for (const auto& m : root["methods"]) {
      const std::string name = m.IsScalar() ? m.Scalar() : Flow(m);
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        fail("methods", name, "unknown RFU method (known: " + Join(known) + ")");
      }
      s.methods.push_back(name);
    }
  }
  if (!root["axes"] || !root["axes"].IsSequence() || root["axes"].size() == 0) {
    fail("axes", root["axes"] ? Flow(root["axes"]) : "",
         "expected a non-empty list of {key, values} axes");
  }
  std::set<std::string> names;
  for (std::size_t a = 0; a < root["axes"].size(); ++a) {
    const YAML::Node ax = root["axes"][a];
    const std::string p = fmt::format("axes[{}].", a);
    if (!ax.IsMap())
      fail(p.substr(0, p.size() - 1), Flow(ax), "expected a mapping with key and values");
    CheckKeys(ax, kAxisKeys, p, fail);
    SweepAxis out;
    if (!ax["key"] || !ax["key"].IsScalar()) fail(p + "key", "", "missing");
    out.key = ax["key"].Scalar();
    if (out.key == "seed") fail(p + "key", out.key, "the seed is set by 'seeds' and 'seed_mode'");
    if (out.key == "rfu.smoothing_time_s") {
      fail(p + "key", out.key,
           "split in December 2026: rfu.gravity_smoothing_time_s (gravity) and "
           "rfu.joint_axis_smoothing_time_s (joint_axis)");
    }
    if (out.key.rfind("rfu.", 0) == 0) {
      const std::vector<std::string> rfu_keys = RfuSweepKeys();
      if (std::find(rfu_keys.begin(), rfu_keys.end(), out.key.substr(4)) == rfu_keys.end()) {
        fail(p + "key", out.key,
             fmt::format("unknown RFU parameter (did you mean 'rfu.{}'?)",
                         Closest(out.key.substr(4), rfu_keys)));
      }
    } else if (out.key != "filter") {
      // A scenario key: checked against the scenario's field tables now, before any job.
      if (const auto e = known_kind ? simgen::CheckScenarioKey(base_kind, out.key) : std::nullopt)
        fail(p + "key", out.key, *e);
    }
    out.name = ax["name"] ? ax["name"].as<std::string>() : AxisColumn(out.key);
    if (out.name.empty() || out.name.find_first_of(",\n\r") != std::string::npos ||
        std::find(kResultColumns.begin(), kResultColumns.end(), out.name) != kResultColumns.end() ||
        names.count(out.name)) {
      fail(p + "name", out.name,
           "must be a unique column name, not one of " + Join(kResultColumns) + ", without ','");
    }
    names.insert(out.name);
    if (!ax["values"] || !ax["values"].IsSequence() || ax["values"].size() == 0) {
      fail(p + "values", ax["values"] ? Flow(ax["values"]) : "", "expected a non-empty list");
    }
    for (const auto& v : ax["values"]) {
      out.values.push_back(Flow(v));
      if (!ax["labels"]) {
        if (!v.IsScalar())
          fail(p + "values", Flow(v), "a value that is not a plain scalar needs 'labels'");
        out.labels.push_back(v.Scalar());
      }
    }
    if (ax["labels"]) {
      if (!ax["labels"].IsSequence() || ax["labels"].size() != out.values.size()) {
        fail(p + "labels", Flow(ax["labels"]),
             fmt::format("expected a list of {} labels, one per value", out.values.size()));
      }
      for (const auto& l : ax["labels"]) out.labels.push_back(l.IsScalar() ? l.Scalar() : Flow(l));
    }
    for (std::size_t i = 0; i < out.labels.size(); ++i) {
      if (out.labels[i].empty() || out.labels[i].find_first_of(",\n\r") != std::string::npos) {
        fail(p + "labels", out.labels[i],
             "a label must be non-empty, without ',' (it is a CSV cell)");
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (out.labels[j] == out.labels[i])
          fail(p + "labels", out.labels[i], "labels must be unique");
      }
    }
    s.axes.push_back(std::move(out));
  }
  // Fingerprint: everything that changes results.
  {
    std::string text =
        std::string("rfulab ") + rfulab::kVersion + "\nbase:\n" + ReadText(s.base) + "\n";
    text += fmt::format("seeds={} seed_mode={} filter={} methods={}\n", s.seeds, s.seed_mode,
                        s.filter, Join(s.methods));
    for (const auto& a : s.axes)
      text += a.key + "|" + a.name + "|" + Join(a.values, "|") + "|" + Join(a.labels, "|") + "\n";
    s.fingerprint = Hex(simgen::DeriveSeed(0x5eedf00dULL, text));
  }
  // Jobs: the grid (last axis fastest), then replicates.
  const simgen::Scenario base = [&] {
    try {
      return simgen::LoadScenario(s.base);
    } catch (const ScenarioError& e) {
      throw ScenarioError(fmt::format("{}: field 'base': {}", file.string(), e.what()));
    }
  }();
  std::size_t grid = 1;
  for (const auto& a : s.axes) grid *= a.values.size();
  if (grid * static_cast<std::size_t>(s.seeds) > 100000) {
    fail("axes", "",
         fmt::format("{} jobs: more than 100000", grid * static_cast<std::size_t>(s.seeds)));
  }
  for (std::size_t g = 0; g < grid; ++g) {
    std::vector<std::size_t> value(s.axes.size());
    std::size_t rest = g;
    for (std::size_t a = s.axes.size(); a-- > 0;) {
      value[a] = rest % s.axes[a].values.size();
      rest /= s.axes[a].values.size();
    }
    for (int r = 0; r < s.seeds; ++r) {
      SweepJob j;
      j.index = static_cast<int>(s.jobs.size());
      j.id = fmt::format("job{:05d}", j.index);
      j.value = value;
      j.replicate = r;
      s.jobs.push_back(j);
      SweepJob& jj = s.jobs.back();
      // 53 bits: scenario seeds are at most 2^62, and a 53-bit seed reads back exactly as a double
      // (MATLAB, JSON).
      jj.seed =
          (s.seed_mode == "common" ? simgen::DeriveSeed(base.seed, fmt::format("replicate={}", r))
                                   : simgen::DeriveSeed(base.seed, JobParams(s, jj))) >>
          11;
    }
  }
  // Check every grid point's scenario now (one replicate each), so that a bad value fails before
  // any work.
  char tmpl[] = "/tmp/rfulab-sweep-XXXXXX";
  const char* tmp = ::mkdtemp(tmpl);
  if (!tmp) throw dataset::IoError("cannot create a temporary directory under /tmp");
  try {
    for (const auto& j : s.jobs) {
      if (j.replicate == 0) Setup(s, j, fs::path(tmp) / j.id);
    }
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
  fs::remove_all(tmp);
  return s;
}

}  // namespace study
