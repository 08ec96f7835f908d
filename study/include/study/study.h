#pragma once
// `rfulab study`: a scenario from end to end — generate, estimate, score, report (docs/cli.md,
// "study"). Gimbal scenarios run the paper's deviation analysis (Section 3.3); walking scenarios
// the lower-limb evaluation (Section 4: Tables 1 and 2, ANOVA, figures). study/ joins simgen/ (the
// only MuJoCo user) and eval/.

#include <filesystem>
#include <functional>
#include <string>

#include "dataset/storage.h"
#include "simgen/scenario/scenario.h"

namespace study {

// (stage, done, total): stage is "generate", "estimate" or "score"; counts are trials.
using StageProgress = std::function<void(const std::string&, int, int)>;

struct StudyOptions {
  std::string filter;  // orientation filter; empty = the scenario's analysis.filter
  bool figures = true;
  // Walking and rig: keep dataset/ and estimates/ (GBs for the paper protocol) in the results.
  bool keep_data = false;
  bool overwrite = false;
  int jobs = 0;  // 0 = all cores; the results are byte-identical for any value
  // How the dataset and the estimates are stored: CSV or HDF5 (the results do not depend on it).
  // Walking and rig studies store data only with keep_data: without it they keep their dataset as
  // scratch HDF5 (float64) and write no estimates (each trial is estimated, scored and dropped),
  // and RunStudy refuses any other storage than the default (std::invalid_argument naming it).
  dataset::StorageOptions storage;
  StageProgress progress;  // may be empty
};

// Runs the study into `out_dir` (staged: nothing appears there until everything is written).
// Returns the text to print: the gimbal deviation table, or Table 1 and Table 2 beside the paper's.
std::string RunStudy(const simgen::Scenario& scenario, const std::filesystem::path& out_dir,
                     const StudyOptions& options);

}  // namespace study
