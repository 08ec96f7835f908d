// Datasets and estimates as numpy arrays (docs/python.md, "Datasets"): load_dataset reads through
// dataset::ReadManifest and dataset::ReadTrial (the validating readers every command uses), so any
// storage they read is read here; load_estimates reads `rfulab estimate`'s CSV layout.

#include <fmt/format.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

#include "bind.h"
#include "convert.h"
#include "dataset/dataset.h"
#include "dataset/imu_csv.h"
#include "eval/score.h"

namespace rfupy {

namespace fs = std::filesystem;

namespace {

py::dict TableDict(const dataset::Table& t) {
  py::dict d;
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    d[py::str(t.columns[c])] = FromDoubles(t.values[c]);
  return d;
}

py::dict ImuDict(const dataset::ImuRecording& r) {
  const rfu::ImuSeries& s = r.imu;
  py::dict d;
  d[dataset::kImuColumns[0]] = FromDoubles(s.t_s);
  const std::vector<rfu::Vec3>* triads[3] = {&s.gyr, &s.acc, &s.mag_uT};
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      std::vector<double> col(s.size());
      for (std::size_t i = 0; i < s.size(); ++i)
        col[i] = (*triads[k])[i](static_cast<Eigen::Index>(axis));
      d[dataset::kImuColumns[1 + 3 * k + axis]] = FromDoubles(col);
    }
  }
  for (const auto& [name, col] : r.extra) d[py::str(name)] = FromDoubles(col);
  return d;
}

py::dict TrialDict(const dataset::TrialData& t) {
  py::dict d;
  d["id"] = t.info.id;
  d["duration_s"] = t.info.duration_s;
  d["subject"] = t.info.subject ? py::object(py::str(*t.info.subject)) : py::object(py::none());
  py::dict imu, truth;
  for (const auto& [name, rec] : t.imu) imu[py::str(name)] = ImuDict(rec);
  for (const auto& [name, table] : t.truth) truth[py::str(name)] = TableDict(table);
  d["imu"] = imu;
  d["truth"] = truth;
  d["angles"] = TableDict(t.angles);
  d["omc_angles"] = TableDict(t.omc_angles);
  d["encoders"] = TableDict(t.encoders);
  py::list phases;
  for (const dataset::Phase& p : t.phases) {
    py::dict pd;
    pd["label"] = p.label;
    pd["t_start_s"] = p.t_start_s;
    pd["t_end_s"] = p.t_end_s;
    phases.append(pd);
  }
  d["phases"] = phases;
  // Per-block calibration (docs/dataset_format.md, "Calibration recordings"): the recordings this
  // trial is calibrated with, and where each recording started on its block's clock.
  if (!t.info.calibration_pre.empty()) {
    py::dict cal;
    cal["pre"] = t.info.calibration_pre;
    cal["post"] = t.info.calibration_post;
    d["calibration"] = cal;
  } else {
    d["calibration"] = py::none();
  }
  d["block_start_s"] =
      t.info.block_start_s ? py::object(py::float_(*t.info.block_start_s)) : py::object(py::none());
  return d;
}

// The trials asked for, by id (None: all), in the manifest's order; an unknown id is a FormatError
// naming it.
std::vector<const dataset::TrialInfo*> Selected(
    const dataset::Manifest& m, const std::optional<std::vector<std::string>>& ids) {
  std::vector<const dataset::TrialInfo*> out;
  if (!ids) {
    for (const auto& t : m.trials) out.push_back(&t);
    return out;
  }
  for (const std::string& id : *ids) {
    const auto it = std::find_if(m.trials.begin(), m.trials.end(),
                                 [&](const dataset::TrialInfo& t) { return t.id == id; });
    if (it == m.trials.end()) {
      throw dataset::FormatError(
          fmt::format("{}: trials: no trial '{}'", m.file().string(), dataset::Shown(id)));
    }
    out.push_back(&*it);
  }
  return out;
}

// The calibration recordings the selected trials are calibrated with (per block), each once, in
// the manifest's `calibrations` order.
std::vector<const dataset::TrialInfo*> CalibrationsOf(
    const dataset::Manifest& m, const std::vector<const dataset::TrialInfo*>& trials) {
  std::set<std::string> used;
  for (const dataset::TrialInfo* t : trials) {
    for (const std::string& id : {t->calibration_pre, t->calibration_post})
      if (!id.empty()) used.insert(id);
  }
  std::vector<const dataset::TrialInfo*> out;
  for (const dataset::TrialInfo& c : m.calibrations)
    if (used.count(c.id)) out.push_back(&c);
  return out;
}

}  // namespace

void BindDataset(py::module_& m) {
  m.def(
      "load_dataset",
      [](const fs::path& path, const std::optional<std::vector<std::string>>& trials) {
        std::optional<dataset::Manifest> manifest;
        std::vector<dataset::TrialData> data, calibrations;
        {
          py::gil_scoped_release release;
          manifest = dataset::ReadManifest(path);
          const std::vector<const dataset::TrialInfo*> selected = Selected(*manifest, trials);
          for (const dataset::TrialInfo* t : selected) {
            data.push_back(dataset::ReadTrial(*manifest, *t));
          }
          for (const dataset::TrialInfo* c : CalibrationsOf(*manifest, selected)) {
            calibrations.push_back(dataset::ReadTrial(*manifest, *c));
          }
        }
        py::dict out;
        out["path"] = manifest->dir.string();
        out["manifest"] = FromJson(manifest->json);
        py::dict td;
        for (const dataset::TrialData& t : data) td[py::str(t.info.id)] = TrialDict(t);
        out["trials"] = td;
        py::dict cd;
        for (const dataset::TrialData& c : calibrations) {
          py::dict d = TrialDict(c);
          const nlohmann::json& cj = manifest->json.at("calibrations").at(c.info.index);
          const bool named = cj.contains("kind") && cj.at("kind").is_string();
          d["kind"] = named ? py::object(py::str(cj.at("kind").get<std::string>()))
                            : py::object(py::none());
          cd[py::str(c.info.id)] = d;
        }
        out["calibrations"] = cd;
        return out;
      },
      py::arg("path"), py::arg("trials") = py::none(),
      "Reads and validates a dataset (format v1, docs/dataset_format.md). trials: ids to read "
      "(default: all). Returns a dict: path, manifest (manifest.json as a dict), trials {id: "
      "trial} in the manifest's order; a trial is a dict: id, duration_s, subject, imu {imu: "
      "{column: (N,) array}} with t_s [s], gyr_*_rad_s, acc_*_m_s2, mag_*_uT in S, truth {imu: "
      "{column: array}} (t_s, q_WS_qw..qz, p_WS_W_*_m, ...), angles {column: array} (t_s and "
      "<joint>_<axis>_deg), omc_angles (the same columns from the virtual optical reference, "
      "empty without one), encoders, phases [{label, t_start_s, t_end_s}], calibration "
      "({pre, post}: the ids of the calibration recordings of its block, or None where the trial "
      "holds its own calibration phases), block_start_s (the recording's start on its block's "
      "clock [s], or None); calibrations {id: recording}: the calibration recordings the trials "
      "read refer to (a per-block dataset; empty otherwise), each a dict like a trial plus kind "
      "('pre', 'post', or None where the manifest names none). Raises "
      "rfulab.FormatError naming the file, field and value.");
  m.def(
      "load_estimates",
      [](const fs::path& path) {
        struct Trial {
          std::string id;
          std::vector<std::pair<std::string, dataset::Table>> tables;  // by name
          std::optional<nlohmann::json> summary;
        };
        std::vector<Trial> trials;
        nlohmann::json em;
        {
          py::gil_scoped_release release;
          const eval::EstimatesDir e = eval::OpenEstimates(path);
          em = e.manifest;
          const std::string efile = (e.dir / "manifest.json").string();
          for (std::size_t i = 0; i < e.trials.size(); ++i) {
            Trial t;
            t.id = e.trials[i].id;
            const std::string& rel = e.trials[i].dir;
            const fs::path dir = e.dir / rel;
            if (!fs::is_directory(dir)) {
              throw dataset::FormatError(
                  fmt::format("{}: field 'trials[{}]': folder {} missing", efile, i, dir.string()));
            }
            dataset::TableRules rules;
            rules.allow_nan_everywhere_else = true;
            rules.check_units = false;
            for (const std::string& name : e.tables.List(rel)) {
              t.tables.emplace_back(name, e.tables.Read(rel + "/" + name, rules));
            }
            if (fs::exists(dir / "summary.json")) {
              std::ifstream in(dir / "summary.json");
              t.summary = dataset::ParseJson(in, dir / "summary.json");
            }
            trials.push_back(std::move(t));
          }
        }
        py::dict out;
        out["path"] = path.string();
        out["manifest"] = FromJson(em);
        py::dict td;
        for (const Trial& t : trials) {
          py::dict d, tables;
          for (const auto& [name, table] : t.tables) tables[py::str(name)] = TableDict(table);
          d["tables"] = tables;
          d["summary"] = t.summary ? FromJson(*t.summary) : py::object(py::none());
          td[py::str(t.id)] = d;
        }
        out["trials"] = td;
        return out;
      },
      py::arg("path"),
      "Reads the output of estimate() / `rfulab estimate` (docs/cli.md, \"estimate\"; CSV files or "
      "estimates.h5). Returns a "
      "dict: path, manifest (a dict), trials {id: {tables {file stem: {column: (N,) array}}, "
      "summary (summary.json as a dict, or None)}}; e.g. tables['orientation_thigh_r'] holds "
      "t_s, q_ES_qw..qz and tables['knee_yi2021'] t_s, q_E1E2_qw..qz, knee_flexion_deg, ...");
}

}  // namespace rfupy
