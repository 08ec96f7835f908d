#pragma once
// The estimation pipeline (`rfulab estimate`): over a whole dataset (simulated or recorded), per trial:
// orientation filter on every IMU; per joint pair the joint axis (Seel 2014), every RFU method's correction
// q_E1E2(t) and, for walking, the joint angles through functional-calibration alignments (Palermo 2014).
//
// Output (docs/cli.md, "estimate"):
//   <out>/manifest.json                     format "rfulab-estimates", version 1, dataset, filter, methods, trials
//   <out>/<trial>/orientation_<imu>.csv     t_s, q_ES_qw, q_ES_qx, q_ES_qy, q_ES_qz
//   <out>/<trial>/<pair>_<method>.csv       t_s, q_E1E2_qw..qz [, <joint>_flexion_deg, _adduction_deg, _rotation_deg]
//   <out>/<trial>/summary.json              joint axes, alignments (and their errors against the truth when the
//                                           dataset has it), each method's status

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "eval/orientation.h"
#include "rfu/rfu_methods.h"

namespace eval {

struct EstimateOptions {
  FilterConfig filter;
  std::vector<std::string> methods = rfu::RfuMethodNames();
  rfu::RfuParams rfu;
  bool overwrite = false;
  int jobs = 0;  // trials in parallel; the output is byte-identical for any value
  std::function<void(int, int)> progress;  // (trials done, total) after each trial; may be empty
};

void RunEstimate(const std::filesystem::path& dataset_dir, const std::filesystem::path& out_dir,
                 const EstimateOptions& options);

}  // namespace eval
