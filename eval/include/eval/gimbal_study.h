#pragma once
// Runs the gimbal deviation analysis over a whole gimbal dataset and writes the tidy result files,
// the report and the figures (docs/cli.md, "study").

#include <filesystem>
#include <string>

#include "eval/gimbal_deviation.h"
#include "eval/orientation.h"

namespace eval {

struct GimbalStudyOptions {
  FilterConfig filter;  // "complementary" (with its parameters) or "truth"
  double subset_s = 40.0;
  bool make_figures = true;
};

// Reads `dataset_dir`, estimates orientations, analyses, and writes into `results_dir` (which must
// exist):
//   deviation.csv        trial,subset,axis,rmse_deg          (axis: alpha, beta, gamma)
//   deviation_range.csv  trial,axis,range_deg
//   deviation_angle.csv  trial,subset,rmse_deg,max_deg       (rotation-angle difference)
//   deviation_series.csv trial,t_s,alpha_deg,beta_deg,gamma_deg,angle_deg
//   anova.csv            axis,f,df_between,df_within,p
//   posthoc.csv          axis,subset_a,subset_b,mean_diff_deg,t,p_raw,p_bonferroni
//   estimates/<trial>_<imu>_q_ES.csv   t_s,q_ES_qw,q_ES_qx,q_ES_qy,q_ES_qz
//   report.md, summary.txt, deviation.png, subset_rmse.png
DeviationStudy RunGimbalStudy(const std::filesystem::path& dataset_dir,
                              const std::filesystem::path& results_dir,
                              const GimbalStudyOptions& options);

// The short table that `rfulab study` and ./scripts/demo print.
std::string GimbalSummaryText(const DeviationStudy& study, const std::string& filter);

}  // namespace eval
