// The CLI's generate, estimate and score commands as functions (docs/cli.md): the same library
// calls with the same options, keyword arguments named after the CLI's.

#include <fmt/format.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "bind.h"
#include "convert.h"
#include "dataset/error.h"
#include "estimate/estimate.h"
#include "eval/score.h"
#include "rfu/filter.h"
#include "rfu/joint_axis.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"

namespace rfupy {

namespace fs = std::filesystem;

namespace {

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void CheckJobs(int jobs) {
  if (jobs < 0 || jobs > 1024) {
    throw std::invalid_argument(fmt::format("jobs: value {} not in [0, 1024]", jobs));
  }
}

}  // namespace

void BindPipeline(py::module_& m) {
  m.def(
      "generate",
      [](const fs::path& scenario_path, const fs::path& out, std::optional<long long> seed,
         bool overwrite, int jobs, const std::string& format, bool float32, int compression) {
        CheckJobs(jobs);
        const dataset::StorageOptions storage =
            dataset::StorageOptions::FromFlags(format, float32, compression, "format");
        py::gil_scoped_release release;
        simgen::Scenario sc = simgen::LoadScenario(scenario_path);
        if (seed) {
          if (*seed < 0) {
            throw simgen::ScenarioError(fmt::format("seed: value {} must be >= 0", *seed));
          }
          sc.seed = static_cast<std::uint64_t>(*seed);
        }
        simgen::GenerateOptions opts;
        opts.overwrite = overwrite;
        opts.jobs = jobs;
        opts.storage = storage;
        simgen::GenerateDataset(sc, out, opts);
        return out.string();
      },
      py::arg("scenario_path"), py::arg("out"), py::arg("seed") = py::none(),
      py::arg("overwrite") = false, py::arg("jobs") = 0, py::arg("format") = "csv",
      py::arg("float32") = false, py::arg("compression") = 0,
      "`rfulab generate SCENARIO --out OUT [--seed S] [--overwrite] [--jobs J] [--format F] "
      "[--float32] [--compression N]`: simulates the scenario YAML into a dataset directory "
      "(format v1, written staged: nothing half-written; format \"csv\" or \"hdf5\": one "
      "dataset.h5, float32 and compression 0..9 for HDF5 only). Returns OUT. The output is "
      "byte-identical for any jobs (0: all cores).");
  m.def(
      "estimate",
      [](const fs::path& dataset_dir, const fs::path& out, const std::string& filter,
         const std::optional<std::vector<std::string>>& methods, const std::string& alignment,
         const std::string& joint_axis, bool overwrite, int jobs, const std::string& format,
         bool float32, int compression, const py::dict& filter_params) {
        CheckJobs(jobs);
        const std::vector<std::string> filters = rfu::AnalysisFilterNames();
        if (std::find(filters.begin(), filters.end(), filter) == filters.end()) {
          throw std::invalid_argument(fmt::format("filter: value '{}' is not one of: {}",
                                                  dataset::Shown(filter), Join(filters)));
        }
        eval::EstimateOptions eo;
        eo.filter.name = filter;
        eo.filter.params = FilterParamsFrom(filter, filter_params);
        eo.alignment = eval::AlignmentFromName(alignment);
        eo.joint_axis.residual = rfu::JointAxisResidualFromString(joint_axis);
        if (methods) eo.methods = *methods;
        eo.overwrite = overwrite;
        eo.jobs = jobs;
        eo.storage = dataset::StorageOptions::FromFlags(format, float32, compression, "format");
        py::gil_scoped_release release;
        eval::RunEstimate(dataset_dir, out, eo);
        return out.string();
      },
      py::arg("dataset"), py::arg("out"), py::arg("filter") = "complementary",
      py::arg("methods") = py::none(), py::arg("alignment") = "auto",
      py::arg("joint_axis") = "gyr_acc", py::arg("overwrite") = false, py::arg("jobs") = 0,
      py::arg("format") = "csv", py::arg("float32") = false, py::arg("compression") = 0,
      py::arg("filter_params") = py::dict(),
      "`rfulab estimate DATASET --out OUT`: orientation filter `filter` (its parameters in "
      "filter_params, a dict by key: rfulab.filter_params(filter)) on every IMU, per pair "
      "the joint axis (joint_axis \"gyr_acc\" or \"gyr\"), the alignments (alignment \"auto\", "
      "\"truth\", \"functional\" or \"static_pose\"), every RFU method in `methods` (default: "
      "all, rfulab.rfu_method_names()) and the joint angles, written into OUT (docs/cli.md, "
      "\"estimate\"; read back with load_estimates; format \"hdf5\": one estimates.h5). Returns "
      "OUT.");
  m.def(
      "score",
      [](const fs::path& dataset_dir, const fs::path& estimates, const fs::path& out,
         bool overwrite, int jobs) {
        CheckJobs(jobs);
        eval::ScoreOptions so;
        so.jobs = jobs;
        eval::ScoreResult r;
        {
          py::gil_scoped_release release;
          r = eval::RunScore(dataset_dir, estimates, out, overwrite, so);
        }
        py::dict d;
        d["out"] = out.string();
        d["scored"] = r.scored;
        d["methods"] = r.methods;
        d["joints"] = r.joints;
        d["subjects"] = r.subjects;
        d["trials"] = r.trials;
        d["table1"] = eval::Table1Markdown(r, false);
        d["table2"] = eval::Table2Markdown(r, false);
        py::list rmse;
        for (const eval::RmseRow& row : r.rmse) {
          py::dict e;
          e["subject"] = row.subject;
          e["trial"] = row.trial;
          e["joint"] = row.joint;
          e["axis"] = row.axis;
          e["method"] = row.method;
          e["reference"] = row.reference;
          e["rmse_deg"] = row.rmse_deg;
          rmse.append(e);
        }
        d["rmse"] = rmse;
        d["has_omc"] = r.has_omc;
        if (r.has_omc) d["table1_omc"] = eval::Table1Markdown(r, true, eval::kReferenceOmc);
        return d;
      },
      py::arg("dataset"), py::arg("estimates"), py::arg("out"), py::arg("overwrite") = false,
      py::arg("jobs") = 0,
      "`rfulab score DATASET ESTIMATES --out OUT`: the estimates against a simulated dataset's "
      "exact joint angles; writes rmse.csv, table1.md, anova.csv, dispersion.csv, "
      "correction_error.csv, orientation_error.csv into OUT. Returns a dict: out, scored (in "
      "words), methods, joints, subjects, trials, table1 and table2 (the Markdown the CLI "
      "prints, [deg]), rmse [{subject, trial, joint, axis, method, reference, rmse_deg}] "
      "(reference "
      "'truth', or 'omc' against the dataset's omc_angles.csv), has_omc and, with it, table1_omc "
      "(Table 1 against the optical reference beside the paper's figures).");
}

}  // namespace rfupy
