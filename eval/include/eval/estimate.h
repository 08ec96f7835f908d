#pragma once
// The estimation pipeline (`rfulab estimate`): over a whole dataset (simulated or recorded), per
// trial: orientation filter on every IMU; per joint pair the joint axis (Seel 2014), every RFU
// method's correction q_E1E2(t) and, for walking, the joint angles through functional-calibration
// alignments (Palermo 2014).
//
// Output (docs/cli.md, "estimate"):
//   <out>/manifest.json                     format "rfulab-estimates", version 1, dataset, filter,
//   methods, trials <out>/<trial>/orientation_<imu>.csv     t_s, q_ES_qw, q_ES_qx, q_ES_qy, q_ES_qz
//   <out>/<trial>/<pair>_<method>.csv       t_s, q_E1E2_qw..qz [, <joint>_<axis>_deg x 3: flexion,
//   adduction,
//                                           rotation, or a rig pair's axis_names]; none for a hinge
//                                           method on a rig joint that is not a hinge (summary
//                                           status "not_hinge")
//   <out>/<trial>/summary.json              joint axes, alignments (and their errors against the
//   truth when the
//                                           dataset has it), each method's status

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "eval/orientation.h"
#include "rfu/rfu_methods.h"

namespace eval {

// How each IMU's mounting q_SB on its segment is found (docs/cli.md, "estimate").
enum class Alignment {
  kAuto,   // rig datasets: truth; others: functional where the dataset has the walking protocol
  kTruth,  // the manifest's true mountings (simulation): isolates the filter and RFU errors
  kFunctional,  // Palermo et al. 2014 from the static_pre and functional_pre phases (walking
                // protocol)
  // OpenSense-style: each IMU's mean orientation over a static phase in which the segments' pose is
  // known (the manifest's static_pose block), one common heading from the base IMU's heading axis
  // (docs/cli.md)
  kStaticPose,
};
const char* ToString(Alignment alignment);  // "auto", "truth", "functional", "static_pose"
// Throws std::invalid_argument "--alignment: value '...'" for anything else.
Alignment AlignmentFromName(const std::string& name);

struct EstimateOptions {
  FilterConfig filter;
  Alignment alignment = Alignment::kAuto;
  std::vector<std::string> methods = rfu::RfuMethodNames();
  rfu::RfuParams rfu;
  bool overwrite = false;
  int jobs = 0;  // trials in parallel; the output is byte-identical for any value
  std::function<void(int, int)> progress;  // (trials done, total) after each trial; may be empty
};

void RunEstimate(const std::filesystem::path& dataset_dir, const std::filesystem::path& out_dir,
                 const EstimateOptions& options);

}  // namespace eval
