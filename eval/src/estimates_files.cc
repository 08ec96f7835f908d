#include "eval/estimates_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "dataset/storage.h"

namespace eval {
namespace fs = std::filesystem;
using nlohmann::json;
using rfu::Quat;

std::string OrientationTableName(const std::string& imu) { return "orientation_" + imu; }

std::string MethodTableName(const std::string& joint, const std::string& method) {
  return joint + "_" + method;
}

std::string AngleColumn(const std::string& joint, const std::string& axis) {
  return fmt::format("{}_{}_deg", joint, axis);
}

std::vector<std::string> QuatColumns(const std::string& stem) {
  return {stem + "_qw", stem + "_qx", stem + "_qy", stem + "_qz"};
}

std::vector<Quat> QuatSeries(const dataset::Table& t, const std::string& stem) {
  const auto& w = t.Col(stem + "_qw");
  const auto& x = t.Col(stem + "_qx");
  const auto& y = t.Col(stem + "_qy");
  const auto& z = t.Col(stem + "_qz");
  std::vector<Quat> q(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) q[i] = rfu::QuatFromWxyz(w[i], x[i], y[i], z[i]);
  return q;
}

const dataset::Table& CheckSampleTimes(const dataset::Table& t, const std::vector<double>& t_ref,
                                       const std::string& ref_file) {
  const auto& ts = t.Col("t_s");
  if (ts.size() != t_ref.size()) {
    throw dataset::FormatError(
        fmt::format("{}: {} rows, but {} has {} (estimates of another dataset?)", t.path.string(),
                    ts.size(), ref_file, t_ref.size()));
  }
  for (std::size_t i = 0; i < ts.size(); ++i) {
    if (std::abs(ts[i] - t_ref[i]) > 1e-9) {
      throw dataset::FormatError(fmt::format(
          "{}: line {}: column 't_s': value {} differs from {}'s {}", t.path.string(), i + 2,
          dataset::FormatNumber(ts[i]), ref_file, dataset::FormatNumber(t_ref[i])));
    }
  }
  return t;
}

const EstimatesDir::Trial* EstimatesDir::FindTrial(const std::string& id) const {
  for (const Trial& t : trials) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

namespace {

// The manifest's checks (OpenEstimates): format, version, completeness, methods, trials.
json ReadManifestJson(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  std::ifstream in(file);
  if (!in)
    throw dataset::FormatError(
        fmt::format("{}: cannot open (not an estimates directory?)", file.string()));
  const json j = dataset::ParseJson(in, file);
  auto field = [&](const char* name) -> const json& {
    if (!j.is_object() || !j.contains(name))
      throw dataset::FormatError(fmt::format("{}: field '{}': missing", file.string(), name));
    return j.at(name);
  };
  if (field("format") != kEstimatesFormat) {
    throw dataset::FormatError(fmt::format("{}: field 'format': value {}: expected \"{}\"",
                                           file.string(), field("format").dump(),
                                           kEstimatesFormat));
  }
  if (field("format_version") != kEstimatesFormatVersion) {
    throw dataset::FormatError(
        fmt::format("{}: field 'format_version': value {}: this version reads {}", file.string(),
                    field("format_version").dump(), kEstimatesFormatVersion));
  }
  // Another program's estimates need not say "complete"; rfulab's own always do (true once
  // committed).
  if (j.contains("complete") && j.at("complete") != true) {
    throw dataset::FormatError(
        fmt::format("{}: field 'complete': value {}: the estimates are incomplete", file.string(),
                    field("complete").dump()));
  }
  if (!field("methods").is_array() || field("methods").empty()) {
    throw dataset::FormatError(
        fmt::format("{}: field 'methods': value {}: expected a list of method names", file.string(),
                    field("methods").dump()));
  }
  for (const auto& mth : field("methods")) {
    if (!mth.is_string()) {
      throw dataset::FormatError(
          fmt::format("{}: field 'methods': value {}: not a name", file.string(), mth.dump()));
    }
  }
  if (!field("trials").is_array()) {
    throw dataset::FormatError(
        fmt::format("{}: field 'trials': value {}: expected a list of trials", file.string(),
                    dataset::JsonValueText(field("trials"))));
  }
  for (std::size_t i = 0; i < j.at("trials").size(); ++i) {
    const json& t = j.at("trials")[i];
    if (!t.is_object() || !t.contains("id") || !t.at("id").is_string()) {
      throw dataset::FormatError(
          fmt::format("{}: field 'trials[{}]': value {}: expected an object with a string 'id'",
                      file.string(), i, dataset::JsonValueText(t)));
    }
  }
  return j;
}

std::string StringOr(const json& j, const char* key) {
  return j.contains(key) && j.at(key).is_string() ? j.at(key).get<std::string>() : std::string();
}

// The pairs the manifest lists (rfulab's own: joint, proximal, distal; a rig pair also its
// axis_names and the methods skipped), those it cannot read left out.
std::vector<EstimatesPair> ManifestPairs(const json& em) {
  std::vector<EstimatesPair> out;
  if (!em.contains("pairs") || !em.at("pairs").is_array()) return out;
  for (const json& p : em.at("pairs")) {
    if (!p.is_object() || !p.contains("joint") || !p.at("joint").is_string()) continue;
    EstimatesPair e;
    e.pair.joint = p.at("joint").get<std::string>();
    e.pair.proximal = StringOr(p, "proximal");
    e.pair.distal = StringOr(p, "distal");
    if (p.contains("axis_names") && p.at("axis_names").is_array() &&
        p.at("axis_names").size() == 3) {
      for (std::size_t k = 0; k < 3; ++k) {
        if (p.at("axis_names")[k].is_string())
          e.pair.axis_names[k] = p.at("axis_names")[k].get<std::string>();
      }
      e.own_sequence = true;
    }
    if (p.contains("skipped") && p.at("skipped").is_object()) {
      for (const auto& [method, status] : p.at("skipped").items()) {
        e.skipped.push_back({method, status.is_string() ? status.get<std::string>()
                                                        : std::string(kNotHingeStatus)});
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

EstimatesDir OpenEstimates(const fs::path& path) {
  std::error_code ec;
  const fs::path dir =
      fs::is_regular_file(path, ec) && path.filename() == dataset::kEstimatesHdf5File
          ? path.parent_path()
          : path;
  const json em = ReadManifestJson(dir);
  const std::string efile = (dir / "manifest.json").string();
  DatasetEstimates header;
  header.dataset = StringOr(em, "dataset");
  header.filter = StringOr(em, "filter");
  header.alignment = StringOr(em, "alignment");
  for (const auto& mth : em.at("methods")) header.methods.push_back(mth.get<std::string>());
  header.pairs = ManifestPairs(em);
  std::vector<EstimatesDir::Trial> trials;
  for (std::size_t i = 0; i < em.at("trials").size(); ++i) {
    const json& tj = em.at("trials")[i];
    EstimatesDir::Trial t;
    t.id = tj.at("id").get<std::string>();
    fs::path d = t.id;  // the trial's folder: "dir" (relative) where given, else the id
    if (tj.contains("dir")) {
      const json& dj = tj.at("dir");
      const fs::path rel = dj.is_string() ? fs::path(dj.get<std::string>()) : fs::path();
      const bool escapes =
          std::any_of(rel.begin(), rel.end(), [](const fs::path& c) { return c == ".."; });
      if (!dj.is_string() || rel.empty() || rel.is_absolute() || escapes) {
        throw dataset::FormatError(
            fmt::format("{}: field 'trials[{}].dir': value {}: expected a relative folder inside "
                        "the estimates directory",
                        efile, i, dataset::JsonValueText(dj)));
      }
      d = rel;
    }
    t.dir = d.generic_string();
    trials.push_back(std::move(t));
  }
  dataset::TableStore tables(dir, dataset::ReadStorage(em, dir, dir / "manifest.json"));
  return EstimatesDir{dir, em, std::move(header), std::move(trials), std::move(tables)};
}

bool HasOrientation(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                    const std::string& imu) {
  return e.tables.Has(trial.dir + "/" + OrientationTableName(imu));
}

OrientationEstimate ReadOrientation(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                                    const std::string& imu, const SampleTimes& check) {
  dataset::TableRules rules;
  rules.required = {"t_s"};
  for (const auto& c : QuatColumns(kOrientationStem)) rules.required.push_back(c);
  const dataset::Table t = e.tables.Read(trial.dir + "/" + OrientationTableName(imu), rules);
  if (check.t_s) CheckSampleTimes(t, *check.t_s, check.file);
  return {imu, t.Col("t_s"), QuatSeries(t, kOrientationStem)};
}

MethodEstimate ReadMethod(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                          const EstimatesPair& pair, const std::string& method,
                          std::vector<double>* t_s, const SampleTimes& check) {
  const std::string& joint = pair.pair.joint;
  dataset::TableRules rules;
  rules.required = {"t_s"};
  for (const auto& a : pair.pair.axis_names) rules.required.push_back(AngleColumn(joint, a));
  const dataset::Table t = e.tables.Read(trial.dir + "/" + MethodTableName(joint, method), rules);
  if (check.t_s) CheckSampleTimes(t, *check.t_s, check.file);
  // The correction columns are optional: all four or none.
  int quat_cols = 0;
  for (const auto& c : QuatColumns(kCorrectionStem)) quat_cols += t.Has(c);
  if (quat_cols != 0 && quat_cols != 4) {
    throw dataset::FormatError(
        fmt::format("{}: columns q_E1E2_qw..qz: {} of the 4 present (all or none)", t.path.string(),
                    quat_cols));
  }
  MethodEstimate me;
  me.method = method;
  std::array<const std::vector<double>*, 3> cols{};
  for (std::size_t k = 0; k < 3; ++k) cols[k] = &t.Col(AngleColumn(joint, pair.pair.axis_names[k]));
  me.angles_deg.resize(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i)
    me.angles_deg[i] = {(*cols[0])[i], (*cols[1])[i], (*cols[2])[i]};
  if (quat_cols == 4) me.q_E1E2 = QuatSeries(t, kCorrectionStem);
  if (t.Has(kFusionWeightColumn)) me.fusion_weight = t.Col(kFusionWeightColumn);
  if (t_s) *t_s = t.Col("t_s");
  return me;
}

TrialEstimates ReadTrialEstimates(const EstimatesDir& e, const EstimatesDir::Trial& trial,
                                  const std::vector<std::string>& imus,
                                  const std::vector<EstimatesPair>& pairs,
                                  const SampleTimes& check) {
  TrialEstimates out;
  out.trial = trial.id;
  out.filter = e.header.filter;
  for (const auto& imu : imus) {
    if (HasOrientation(e, trial, imu))
      out.orientations.push_back(ReadOrientation(e, trial, imu, check));
  }
  for (const EstimatesPair& p : pairs) {
    PairEstimates pe;
    pe.joint = p.pair.joint;
    pe.proximal = p.pair.proximal;
    pe.distal = p.pair.distal;
    pe.axis_names = p.pair.axis_names;
    pe.angles = true;
    bool first = true;
    for (const auto& method : e.header.methods) {
      if (const std::string* why = p.SkipStatus(method)) {
        MethodEstimate me;
        me.method = method;
        me.not_run = *why;
        pe.methods.push_back(std::move(me));
        continue;
      }
      std::vector<double> t_s;
      MethodEstimate me = ReadMethod(e, trial, p, method, &t_s, check);
      if (first) {
        pe.t_s = std::move(t_s);
        first = false;
      } else if (t_s != pe.t_s) {
        throw dataset::FormatError(
            fmt::format("{}: column 't_s': other sample times than {}'s",
                        e.tables.Describe(trial.dir + "/" + MethodTableName(p.pair.joint, method)),
                        MethodTableName(p.pair.joint, e.header.methods.front())));
      }
      pe.methods.push_back(std::move(me));
    }
    out.pairs.push_back(std::move(pe));
  }
  return out;
}

DatasetEstimates ReadEstimates(const fs::path& path) {
  const EstimatesDir e = OpenEstimates(path);
  if (e.header.pairs.empty()) {
    throw dataset::FormatError(fmt::format(
        "{}: field 'pairs': missing (another program's estimates: read them with their dataset)",
        (e.dir / "manifest.json").string()));
  }
  DatasetEstimates d = e.header;
  std::vector<std::string> imus;
  for (const EstimatesPair& p : d.pairs) {
    for (const std::string* imu : {&p.pair.proximal, &p.pair.distal}) {
      if (!imu->empty() && std::find(imus.begin(), imus.end(), *imu) == imus.end())
        imus.push_back(*imu);
    }
  }
  for (const EstimatesDir::Trial& t : e.trials)
    d.trials.push_back(ReadTrialEstimates(e, t, imus, d.pairs));
  return d;
}

}  // namespace eval
