#pragma once
// Estimates of one dataset in memory: what `rfulab estimate` computes (estimate/estimate.h,
// EstimateDataset) and `score` scores (eval/score.h). The files of docs/cli.md "estimate" are one
// way of storing them (estimate/estimate.h, WriteEstimates); every figure here is what those files
// hold, before the text round trip.

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "rfu/joint_axis.h"
#include "rfu/joint_center.h"
#include "rfu/quat.h"
#include "rfu/rfu_methods.h"

namespace eval {

// Why a method was not run on a pair (summary.json `methods.<method>.status`, the estimates
// manifest's `pairs[].skipped`; a method that ran has rfu::ToString(rfu::RfuStatus)): it rests on a
// hinge constraint and the joint is not a hinge; or it takes its correction from calibration
// movements and no recording of the dataset has any (a rig, the gimbal, a recording of an activity
// alone: a status, not the identity dressed as a number).
inline constexpr const char* kNotHingeStatus = "not_hinge";
inline constexpr const char* kNoCalibrationMovementsStatus = "no_calibration";
// ... or it rests on the joint axis, and the movement of some trial of the dataset does not
// determine it (PairAxisFit::identified: too few samples with enough rotation, or a flat cost,
// e.g. both segments turning about the axis at proportional rates): the method's correction would
// be the placement hints' axis, or an arbitrary one, dressed as a number.
inline constexpr const char* kAxisNotIdentifiedStatus = "axis_not_identified";

// One pair's joint centre (where the axis fit or a method needs it) and joint axis, as found on the
// moving samples of a trial.
struct PairAxisFit {
  std::optional<rfu::JointCenterResult> centre;
  rfu::JointAxisResult axis;
  bool known = false;  // the dataset's design axes (estimate's AxisSource::kKnown), not fitted
  // Whether the methods that rest on the axis can use it: the movement determined it (not
  // kTooFewSamples, where the axes are the placement hints, nor kNotIdentifiable). kNoConvergence
  // (Levenberg-Marquardt stopped at its iteration limit in a determined cost) keeps its axis, as
  // before: summary.json reports the status and the identifiability beside it.
  bool identified() const {
    return known || (axis.status != rfu::JointAxisStatus::kTooFewSamples &&
                     axis.status != rfu::JointAxisStatus::kNotIdentifiable);
  }
};

// One IMU's orientation estimate: q_ES(t), S in its own filter's reference frame E.
struct OrientationEstimate {
  std::string imu;
  std::vector<double> t_s;
  std::vector<rfu::Quat> q_ES;  // one per t_s
};

// One RFU method on one pair.
struct MethodEstimate {
  std::string method;                           // an rfu::RfuMethodNames() name
  rfu::RfuStatus status = rfu::RfuStatus::kOk;  // where it ran
  std::string
      not_run;  // empty: it ran; else why not (kNotHingeStatus, kNoCalibrationMovementsStatus)
  // One per sample of the pair's t_s; empty where the method was not run.
  std::vector<rfu::Quat> q_E1E2;
  // The joint angles [deg] through the correction and both IMUs' alignments, in the pair's
  // axis_names order; one per sample where PairEstimates::angles, else empty.
  std::vector<std::array<double, 3>> angles_deg;
  std::vector<double> fusion_weight;  // yi2021: lambda at each sample; else empty
  bool run() const { return not_run.empty(); }
  // summary.json's status: why it was not run, or rfu::ToString(status).
  std::string StatusName() const;
};

// The joint axis (Seel 2014; with Olsson 2020's accelerometer residual, rfu/joint_axis.h)
// identified on a pair.
struct JointAxisEstimate {
  rfu::Vec3 j1_S1 = rfu::Vec3::UnitX();
  rfu::Vec3 j2_S2 = rfu::Vec3::UnitX();
  bool ok = false;
  double relative_residual = 0.0;
  int samples = 0;
  std::string residual = "gyr";        // the residuals fitted: gyr or gyr_acc
  double rms_acc_residual_m_s2 = 0.0;  // gyr_acc: RMS of a1_J.j1 - a2_J.j2 [m/s^2]
  double gyr_residual_ratio =
      0.0;  // gyr_acc: relative residual over the gyr fit's (rfu/joint_axis.h)
  std::string status = "too_few_samples";  // rfu::ToString(rfu::JointAxisStatus), or "known"
  double identifiability = 0.0;            // rfu::JointAxisResult::identifiability [-]
};

// The joint centre (rfu/joint_center.h) found on a pair, for the methods on joint-centre
// accelerations (gravity, yi2021_jc).
struct JointCentreEstimate {
  rfu::Vec3 r1_S1 = rfu::Vec3::Zero();  // relative to the proximal sensor, in S1 [m]
  rfu::Vec3 r2_S2 = rfu::Vec3::Zero();  // relative to the distal sensor, in S2 [m]
  std::string status;                   // rfu::ToString(JointCenterStatus)
  double relative_residual = 0.0;
  double observability = 0.0;
};

struct PairEstimates {
  std::string joint;  // the pair's name (EstimatesPair::pair.joint)
  std::string proximal, distal;
  std::array<std::string, 3> axis_names = dataset::kIsbAxisNames;
  std::vector<double> t_s;  // both IMUs' sample times
  JointAxisEstimate axis;
  std::optional<JointCentreEstimate> centre;  // where a method that needs it ran
  bool angles = false;  // joint angles were computed (a pair with angles, both IMUs aligned)
  std::vector<MethodEstimate> methods;  // in DatasetEstimates::methods order
};

// An IMU's mounting q_SB on its segment, as found (estimate/estimate.h, Alignment).
struct AlignmentEstimate {
  std::string imu;
  rfu::Quat q_SB = rfu::Quat::Identity();
  std::string method;  // in words, e.g. "truth", "functional calibration"
  bool ok = false;
  std::optional<double> axis_share;   // functional calibration: rate energy on the axis
  std::optional<double> heading_deg;  // static pose: the common heading
  std::optional<double> error_deg;    // against the true mounting, where the dataset has it
};

// A quaternion as the estimates files give it back (canonical hemisphere, then normalised on
// reading, rfu::QuatFromWxyz): what a reader of estimates in memory uses to get the numbers of the
// files.
rfu::Quat AsWritten(const rfu::Quat& q);

struct TrialEstimates {
  std::string trial;                              // the dataset's trial id
  std::string filter;                             // the orientation filter's name
  std::vector<OrientationEstimate> orientations;  // every IMU, in the dataset's order
  std::vector<AlignmentEstimate> alignments;      // the IMUs aligned, in the dataset's order
  std::vector<PairEstimates> pairs;               // in DatasetEstimates::pairs order
  // Per block: the calibration recordings the alignments and the calibration-movement methods
  // (static, linear) came from (empty: the trial's own phases).
  std::string calibration_pre, calibration_post;
  const OrientationEstimate* Orientation(const std::string& imu) const;  // nullptr if none
};

// A pair as estimated: the dataset's pairs, or the gimbal's joint.
struct EstimatesPair {
  dataset::JointPair pair;  // joint, role, proximal, distal, axis_names, ...
  // A pair with its own sequence (a rig): the estimates manifest lists its axis_names and the
  // methods skipped on it.
  bool own_sequence = false;
  struct Skip {
    std::string method, status;  // status: kNotHingeStatus or kNoCalibrationMovementsStatus
  };
  std::vector<Skip> skipped;  // methods not run, in method order
  // Why `method` is not run on this pair, or nullptr where it is.
  const std::string* SkipStatus(const std::string& method) const;
  bool Skipped(const std::string& method) const { return SkipStatus(method) != nullptr; }
};

struct DatasetEstimates {
  std::filesystem::path dataset;  // the dataset directory, absolute
  std::string filter;             // the orientation filter's name
  std::string alignment;          // as resolved: "truth", "functional" or "static_pose"
  std::vector<std::string> methods;
  std::vector<EstimatesPair> pairs;
  std::vector<TrialEstimates> trials;  // in the dataset's order
  // Pass 1 over the dataset (estimate/estimate.h, EstimatesHeader), where a method rests on the
  // joint axis: each trial's pairs' joint centre and axis, by trial id, in the pairs' order, which
  // the trials' estimates reuse; empty otherwise. Never written: the trials' summary.json holds it.
  std::map<std::string, std::vector<PairAxisFit>> axis_fits;
};

}  // namespace eval
