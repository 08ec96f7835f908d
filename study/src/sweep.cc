#include "study/sweep.h"

#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "dataset/dataset.h"
#include "eval/estimate.h"
#include "eval/plotting.h"
#include "eval/score.h"
#include "eval/stats.h"
#include "eval/tidy_csv.h"
#include "rfu/filter.h"
#include "rfu/parallel.h"
#include "rfu/rfu_methods.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/rng.h"
#include "simgen/scenario.h"

namespace study {
namespace fs = std::filesystem;
using eval::Num;
using eval::TidyCsv;
using nlohmann::json;
using simgen::ScenarioError;

namespace {

const std::vector<std::string> kTopKeys = {"name",   "base",    "seeds", "seed_mode",
                                           "filter", "methods", "axes"};
const std::vector<std::string> kAxisKeys = {"key", "name", "values", "labels"};
const std::vector<std::string> kRfuKeys = {"smoothing_time_s",
                                           "fixed_weight",
                                           "joint_axis_min_rate_rad_s",
                                           "heading_window_s",
                                           "heading_time_constant_s",
                                           "yi_window",
                                           "yi_interval",
                                           "yi_initial_weight",
                                           "yi_smoothing_time_s"};
// Columns of a job's result file besides the axes; an axis may not take one of these names.
const std::vector<std::string> kResultColumns = {
    "job", "replicate", "seed", "subject", "trial", "joint", "axis", "method", "metric", "value"};

std::string Closest(const std::string& key, const std::vector<std::string>& valid) {
  std::string best;
  std::size_t d = std::string::npos;
  for (const auto& v : valid) {
    const std::size_t e = simgen::EditDistance(key, v);
    if (e < d) d = e, best = v;
  }
  return best;
}

std::string Join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string Flow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

struct Fail {
  fs::path file;
  [[noreturn]] void operator()(const std::string& field, const std::string& value,
                               const std::string& what) const {
    throw ScenarioError(fmt::format("{}: field '{}'{}: {}", file.string(), field,
                                    value.empty() ? "" : fmt::format(": value '{}'", value), what));
  }
};

void CheckKeys(const YAML::Node& map, const std::vector<std::string>& valid,
               const std::string& prefix, const Fail& fail) {
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(valid.begin(), valid.end(), k) == valid.end()) {
      fail(prefix + k, "", fmt::format("unknown key (did you mean '{}'?)", Closest(k, valid)));
    }
  }
}

struct Token {
  bool is_index = false;
  std::string key;
  std::size_t index = 0;
};

std::vector<Token> ParsePath(const std::string& path, const std::string& field, const Fail& fail) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      const std::string digits =
          close == std::string::npos ? "" : path.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) {
        fail(field, path, "a list index must be [<digits>]");
      }
      out.push_back({true, "", static_cast<std::size_t>(std::stoul(digits))});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    const std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) fail(field, path, "empty key in the path");
    out.push_back({false, key, 0});
    if (end == std::string::npos) break;
    i = path[end] == '.' ? end + 1 : end;
  }
  if (out.empty()) fail(field, path, "empty path");
  return out;
}

void SetPath(YAML::Node node, const std::vector<Token>& t, std::size_t i, const YAML::Node& value,
             const std::string& field, const std::string& path, const Fail& fail) {
  const Token& k = t[i];
  const bool last = i + 1 == t.size();
  if (k.is_index) {
    if (!node.IsSequence() || k.index >= node.size()) {
      fail(field, path, fmt::format("the base scenario has no list element [{}] there", k.index));
    }
    if (last)
      node[k.index] = value;
    else
      SetPath(node[k.index], t, i + 1, value, field, path, fail);
    return;
  }
  if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
    fail(field, path, fmt::format("'{}' is under a value that is not a mapping", k.key));
  }
  if (last)
    node[k.key] = value;
  else
    SetPath(node[k.key], t, i + 1, value, field, path, fail);
}

std::string Hex(std::uint64_t v) { return fmt::format("{:016x}", v); }

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string AxisColumn(const std::string& key) {
  std::string out;
  for (const char c : key) {
    if (c == '.' || c == '[')
      out += '_';
    else if (c != ']')
      out += c;
  }
  return out;
}

// What one job runs with.
struct JobSetup {
  simgen::Scenario scenario;
  std::string filter;
  rfu::RfuParams rfu;
};

std::string JobParams(const SweepSpec& spec, const SweepJob& job) {
  std::vector<std::string> parts;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    parts.push_back(spec.axes[a].key + "=" + spec.axes[a].values[job.value[a]]);
  }
  parts.push_back("replicate=" + std::to_string(job.replicate));
  return Join(parts, "; ");
}

JobSetup Setup(const SweepSpec& spec, const SweepJob& job, const fs::path& dir) {
  const Fail fail{spec.file};
  YAML::Node root = simgen::LoadYamlFile(spec.base);  // checked by LoadSweep already
  const fs::path base_dir = fs::absolute(spec.base).parent_path();
  {
    const YAML::Node& c = root;
    // Paths in the base scenario are relative to it; the job's copy lives elsewhere.
    if (c["model"] && c["model"].IsScalar()) {
      const std::string m = c["model"].Scalar();
      if ((m.find('/') != std::string::npos || m.find(".xml") != std::string::npos) &&
          !fs::path(m).is_absolute()) {
        root["model"] = (base_dir / m).lexically_normal().string();
      }
    }
    if (c["kind"] && c["kind"].IsScalar() && c["kind"].Scalar() == "rig" && c["motion"] &&
        c["motion"].IsMap() && c["motion"]["file"] && c["motion"]["file"].IsScalar()) {
      const std::string m = c["motion"]["file"].Scalar();
      if (!m.empty() && !fs::path(m).is_absolute())
        root["motion"]["file"] = (base_dir / m).lexically_normal().string();
    }
    if (c["walking"] && c["walking"].IsMap() && c["walking"]["motion_file"] &&
        c["walking"]["motion_file"].IsScalar()) {
      const std::string m = c["walking"]["motion_file"].Scalar();
      if (!m.empty() && !fs::path(m).is_absolute())
        root["walking"]["motion_file"] = (base_dir / m).lexically_normal().string();
    }
  }
  JobSetup js;
  js.filter = spec.filter;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const SweepAxis& ax = spec.axes[a];
    const std::string field = fmt::format("axes[{}].values[{}]", a, job.value[a]);
    const YAML::Node v = YAML::Load(ax.values[job.value[a]]);
    if (ax.key == "filter") {
      js.filter = v.as<std::string>();
    } else if (ax.key.rfind("rfu.", 0) == 0) {
      const std::string p = ax.key.substr(4);
      double x = 0.0;
      try {
        x = v.as<double>();
      } catch (const YAML::Exception&) {
        fail(field, ax.values[job.value[a]], "expected a number");
      }
      auto& r = js.rfu;
      auto as_int = [&]() {
        if (x != static_cast<double>(static_cast<int>(x)))
          fail(field, ax.values[job.value[a]], "expected an integer");
        return static_cast<int>(x);
      };
      if (p == "smoothing_time_s")
        r.smoothing_time_s = x;
      else if (p == "fixed_weight")
        r.fixed_weight = x;
      else if (p == "joint_axis_min_rate_rad_s")
        r.joint_axis_min_rate_rad_s = x;
      else if (p == "heading_window_s")
        r.heading_window_s = x;
      else if (p == "heading_time_constant_s")
        r.heading_time_constant_s = x;
      else if (p == "yi_window")
        r.yi_window = as_int();
      else if (p == "yi_interval")
        r.yi_interval = as_int();
      else if (p == "yi_initial_weight")
        r.yi_initial_weight = x;
      else if (p == "yi_smoothing_time_s")
        r.yi_smoothing_time_s = x;
      try {
        r.Validate();
      } catch (const std::invalid_argument& e) {
        fail(field, ax.values[job.value[a]], e.what());
      }
    } else {
      SetPath(root, ParsePath(ax.key, fmt::format("axes[{}].key", a), fail), 0, v, field, ax.key,
              fail);
    }
  }
  root["seed"] = job.seed;
  fs::create_directories(dir);
  try {
    // Read from the tree in memory, named as the base (its relative paths were made absolute
    // above).
    js.scenario = simgen::LoadScenario(root, spec.base);
  } catch (const ScenarioError& e) {
    throw ScenarioError(fmt::format("{}: job {} ({}): {}", spec.file.string(), job.id,
                                    JobParams(spec, job), e.what()));
  }
  if (js.scenario.Is<simgen::GimbalSpec>()) {
    fail("base", spec.base.string(),
         fmt::format("kind '{}': sweeps run walking and rig scenarios", js.scenario.kind()));
  }
  if (js.filter.empty()) js.filter = js.scenario.analysis.filter;
  return js;
}

std::vector<std::string> ResultHeader(const SweepSpec& spec) {
  std::vector<std::string> h = {"job"};
  for (const auto& a : spec.axes) h.push_back(a.name);
  h.insert(h.end(), kResultColumns.begin() + 1, kResultColumns.end());
  return h;
}

void RunJob(const SweepSpec& spec, const SweepJob& job, const fs::path& out) {
  const fs::path tmp = out / "tmp" / job.id;
  fs::remove_all(tmp);
  const JobSetup js = Setup(spec, job, tmp);
  simgen::GenerateOptions g;
  g.jobs = 1;
  simgen::GenerateDataset(js.scenario, tmp / "dataset", g);
  eval::EstimateOptions eo;
  eo.filter.name = js.filter;
  eo.filter.complementary = js.scenario.analysis.complementary;
  if (!spec.methods.empty()) eo.methods = spec.methods;
  eo.rfu = js.rfu;
  eo.jobs = 1;
  eval::RunEstimate(tmp / "dataset", tmp / "estimates", eo);
  eval::ScoreOptions so;
  so.jobs = 1;
  const eval::ScoreResult r = eval::ScoreEstimates(tmp / "dataset", tmp / "estimates", so);
  TidyCsv rows(ResultHeader(spec));
  auto row = [&](const std::string& subject, const std::string& trial, const std::string& joint,
                 const std::string& axis, const std::string& method, const char* metric, double v) {
    std::vector<std::string> c = {job.id};
    for (std::size_t a = 0; a < spec.axes.size(); ++a)
      c.push_back(spec.axes[a].labels[job.value[a]]);
    c.insert(c.end(), {std::to_string(job.replicate), std::to_string(job.seed), subject, trial,
                       joint, axis, method, metric, Num(v)});
    rows.Row(std::move(c));
  };
  for (const auto& x : r.rmse)
    row(x.subject, x.trial, x.joint, x.axis, x.method, "rmse_deg", x.rmse_deg);
  for (const auto& x : r.correction_error) {
    row(x.subject, x.trial, x.pair, "all", x.method, "correction_error_deg", x.rmse_deg);
  }
  // The scratch goes first, then the result is committed (written under a temporary name and
  // renamed): a job that reads as done never leaves its scratch behind, whenever the run is
  // stopped.
  fs::remove_all(tmp);
  rows.Write(out / "jobs" / (job.id + ".csv"));
}

json SpecJson(const SweepSpec& spec, bool complete) {
  json axes = json::array();
  for (const auto& a : spec.axes) {
    axes.push_back({{"key", a.key}, {"name", a.name}, {"values", a.values}, {"labels", a.labels}});
  }
  json jobs = json::array();
  for (const auto& j : spec.jobs) {
    json labels = json::object();
    for (std::size_t a = 0; a < spec.axes.size(); ++a)
      labels[spec.axes[a].name] = spec.axes[a].labels[j.value[a]];
    jobs.push_back({{"id", j.id}, {"axes", labels}, {"replicate", j.replicate}, {"seed", j.seed}});
  }
  return {{"format", "rfulab-sweep"},
          {"format_version", 1},
          {"complete", complete},
          {"software", {{"name", "rfulab"}, {"version", rfulab::kVersion}}},
          {"name", spec.name},
          {"fingerprint", spec.fingerprint},
          {"base", spec.base.filename().string()},
          {"seeds", spec.seeds},
          {"seed_mode", spec.seed_mode},
          {"filter", spec.filter},
          {"methods", spec.methods},
          {"axes", axes},
          {"jobs", jobs}};
}

std::string FingerprintOf(const fs::path& dir) {
  const fs::path file = dir / "sweep.json";
  std::ifstream in(file);
  if (!in) return {};
  const json j = dataset::ParseJson(in, file);
  if (!j.is_object() || !j.contains("fingerprint") || !j.at("fingerprint").is_string()) {
    throw dataset::FormatError(fmt::format(
        "{}: field 'fingerprint': value {}: expected the sweep's fingerprint (a "
        "string); not a sweep directory?",
        file.string(),
        j.is_object() && j.contains("fingerprint") ? dataset::JsonValueText(j.at("fingerprint"))
                                                   : std::string("(missing)")));
  }
  return j.at("fingerprint").get<std::string>();
}

void CheckSameSweep(const SweepSpec& spec, const fs::path& dir, bool must_exist) {
  const std::string fp = FingerprintOf(dir);
  if (fp.empty() && !must_exist) return;
  if (fp.empty()) {
    throw ScenarioError(
        fmt::format("{}: missing (not a sweep directory)", (dir / "sweep.json").string()));
  }
  if (fp != spec.fingerprint) {
    throw ScenarioError(
        fmt::format("{}: field 'fingerprint': value '{}': made by a different sweep, base scenario "
                    "or rfulab version than {} ({}); use another --out",
                    (dir / "sweep.json").string(), fp, spec.file.string(), spec.fingerprint));
  }
}

void Merge(const SweepSpec& spec, const fs::path& out, bool figures) {
  const std::vector<std::string> header = ResultHeader(spec);
  TidyCsv all(header);
  for (const auto& job : spec.jobs) {
    const TidyCsv t = eval::ReadTidyCsv(out / "jobs" / (job.id + ".csv"));
    if (t.columns() != header) {
      throw dataset::FormatError(fmt::format("{}: line 1: columns '{}', expected '{}'",
                                             (out / "jobs" / (job.id + ".csv")).string(),
                                             Join(t.columns(), ","), Join(header, ",")));
    }
    for (const auto& r : t.cells()) all.Row(r);
  }
  all.Write(out / "results.csv");
  // summary.csv: mean, SD and count over replicates, subjects and trials, per grid point, joint,
  // axis, method and metric (in first-appearance order).
  const std::size_t na = spec.axes.size();
  std::vector<std::vector<std::string>> keys;
  std::map<std::vector<std::string>, std::vector<double>> groups;
  for (const auto& r : all.cells()) {
    std::vector<std::string> k(r.begin() + 1, r.begin() + 1 + static_cast<std::ptrdiff_t>(na));
    for (const std::size_t c : {na + 5, na + 6, na + 7, na + 8})
      k.push_back(r[c]);  // joint, axis, method, metric
    auto it = groups.find(k);
    if (it == groups.end()) {
      keys.push_back(k);
      it = groups.emplace(k, std::vector<double>{}).first;
    }
    it->second.push_back(std::stod(r[na + 9]));
  }
  std::vector<std::string> sh;
  for (const auto& a : spec.axes) sh.push_back(a.name);
  for (const char* c : {"joint", "axis", "method", "metric", "mean", "sd", "n"}) sh.push_back(c);
  TidyCsv summary(sh);
  for (const auto& k : keys) {
    const auto& v = groups.at(k);
    std::vector<std::string> row = k;
    row.insert(row.end(), {Num(eval::Mean(v)), Num(eval::SampleSd(v)), std::to_string(v.size())});
    summary.Row(std::move(row));
  }
  summary.Write(out / "summary.csv");

  // report.md: per axis, the mean over everything else of the joint-angle RMSE (all joints and
  // axes) and of the correction error, per method.
  std::vector<std::string> methods;
  for (const auto& k : keys) {
    if (std::find(methods.begin(), methods.end(), k[na + 2]) == methods.end())
      methods.push_back(k[na + 2]);
  }
  std::string md = fmt::format(
      "# Sweep `{}`\n\nBase scenario `{}`, {} jobs ({} replicate(s) per grid point, seed mode "
      "`{}`), filter `{}`; rfulab {}. Fingerprint `{}`.\n\n",
      spec.name, spec.base.filename().string(), spec.jobs.size(), spec.seeds, spec.seed_mode,
      spec.filter.empty() ? "(the scenario's)" : spec.filter, rfulab::kVersion, spec.fingerprint);
  md +=
      "Each cell: the mean over replicates, subjects, trials (and the other axes' values) — joint "
      "angle RMSE over "
      "all joints and axes [deg] / RMS angle between the correction and the ideal correction "
      "[deg].\n";
  for (std::size_t a = 0; a < na; ++a) {
    md += fmt::format("\n## {} (`{}`)\n\n| {} |", spec.axes[a].name, spec.axes[a].key,
                      spec.axes[a].name);
    for (const auto& m : methods) md += " " + m + " |";
    md += "\n|---|";
    for (std::size_t i = 0; i < methods.size(); ++i) md += "---|";
    md += "\n";
    for (const auto& label : spec.axes[a].labels) {
      md += "| " + label + " |";
      for (const auto& m : methods) {
        std::vector<double> rmse, corr;
        for (const auto& r : all.cells()) {
          if (r[1 + a] != label || r[na + 7] != m) continue;
          (r[na + 8] == "rmse_deg" ? rmse : corr).push_back(std::stod(r[na + 9]));
        }
        md += fmt::format(" {:.2f} / {:.2f} |", eval::Mean(rmse), eval::Mean(corr));
      }
      md += "\n";
    }
    if (figures) md += fmt::format("\n![{0}](sweep_{0}.png)\n", spec.axes[a].name);
  }
  md +=
      "\nFiles: `results.csv` (every job, tidy: one row per subject, trial, joint, axis, method "
      "and metric), "
      "`summary.csv` (mean, SD, n per grid point), `sweep.json` (the expanded jobs and their "
      "seeds), "
      "`jobs/<id>.csv` (each job's rows).\n";
  std::string note;
  if (figures) {
    dataset::WriteJsonFile(out / "sweep.json", SpecJson(spec, false));
    note = eval::RunPlotScript("sweep.py", {out.string()}, out / "plot.log");
    if (!note.empty()) md += "\n" + note + "\n";
  }
  dataset::WriteTextFile(out / "report.md", md);
  dataset::WriteJsonFile(out / "sweep.json", SpecJson(spec, true));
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
    if (out.key.rfind("rfu.", 0) == 0 &&
        std::find(kRfuKeys.begin(), kRfuKeys.end(), out.key.substr(4)) == kRfuKeys.end()) {
      fail(p + "key", out.key,
           fmt::format("unknown RFU parameter (did you mean 'rfu.{}'?)",
                       Closest(out.key.substr(4), kRfuKeys)));
    }
    if (out.key == "seed") fail(p + "key", out.key, "the seed is set by 'seeds' and 'seed_mode'");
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

SweepOutcome RunSweep(const SweepSpec& spec, const fs::path& out, const SweepOptions& o) {
  if (o.shards < 1 || o.shard < 1 || o.shard > o.shards) {
    throw std::invalid_argument(
        fmt::format("--shard: value {}/{}: expected I/N with 1 <= I <= N", o.shard, o.shards));
  }
  fs::create_directories(out / "jobs");
  CheckSameSweep(spec, out, false);
  if (FingerprintOf(out).empty()) dataset::WriteJsonFile(out / "sweep.json", SpecJson(spec, false));
  SweepOutcome r;
  r.total = static_cast<int>(spec.jobs.size());
  auto done = [&](const SweepJob& j) {
    return fs::is_regular_file(out / "jobs" / (j.id + ".csv"));
  };
  // Bring in other shards' results (copied under a temporary name, then renamed: never half a
  // file).
  for (const auto& from : o.merge_from) {
    CheckSameSweep(spec, from, true);
    for (const auto& j : spec.jobs) {
      const fs::path src = from / "jobs" / (j.id + ".csv");
      if (done(j) || !fs::is_regular_file(src)) continue;
      const fs::path dst = out / "jobs" / (j.id + ".csv");
      const fs::path part = out / "jobs" / (j.id + ".csv.partial");
      fs::copy_file(src, part, fs::copy_options::overwrite_existing);
      fs::rename(part, dst);
    }
  }
  std::vector<const SweepJob*> pending;
  for (const auto& j : spec.jobs) {
    if (done(j)) {
      // The scratch of a done job is no one's (a run stopped by an older version between commit and
      // cleanup).
      std::error_code ignored;
      fs::remove_all(out / "tmp" / j.id, ignored);
      ++r.skipped;
    } else if (!o.merge_only && j.index % o.shards == o.shard - 1)
      pending.push_back(&j);
  }
  std::atomic<int> finished{0};
  std::mutex progress_mutex;
  if (o.progress && !pending.empty()) o.progress(0, static_cast<int>(pending.size()));
  rfu::ParallelFor(static_cast<int>(pending.size()), o.jobs, [&](int k) {
    RunJob(spec, *pending[static_cast<std::size_t>(k)], out);
    const int d = ++finished;
    if (o.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress(d, static_cast<int>(pending.size()));
    }
  });
  r.ran = static_cast<int>(pending.size());
  for (const auto& j : spec.jobs) r.missing += done(j) ? 0 : 1;
  std::error_code ec;
  fs::remove(out / "tmp", ec);  // only if empty: another shard may be running in the same directory
  if (o.merge_only && r.missing > 0) {
    std::string first;
    for (const auto& j : spec.jobs) {
      if (!done(j)) {
        first = j.id;
        break;
      }
    }
    throw dataset::FormatError(
        fmt::format("{}: {} of {} jobs have no result (first: {}); run the remaining shards "
                    "or merge their directories with --merge-from",
                    (out / "jobs").string(), r.missing, r.total, first));
  }
  if (r.missing == 0 && (o.shards == 1 || o.merge_only)) {
    Merge(spec, out, o.figures);
    r.merged = true;
  }
  return r;
}

}  // namespace study
