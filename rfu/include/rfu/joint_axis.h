#pragma once
// Joint axis identification for a hinge joint after Seel, Raisch, Schauer 2014 (Sensors 14:6891;
// docs/rfu.md): the rate of a hinge's two segments differs only along the axis, so |gyr1 x j1| =
// |gyr2 x j2| for every sample. The axes are j = (cos(phi) cos(theta), cos(phi) sin(theta),
// sin(phi)) in each sensor frame; the four angles are fitted by Levenberg-Marquardt (Ceres,
// automatic derivatives) from several starts (the cost has local minima), skipping samples with
// little rotation.
//
// The cost is invariant to flipping either axis. Signs are fixed afterwards: with a hint for each
// sensor (e.g. "to the subject's right" from the nominal placements) each axis takes its hint's
// sign; otherwise the relative sign makes the axis components of the two rates correlate
// positively, sum (gyr1.j1)(gyr2.j2) > 0, and the global sign follows the one hint given, else j1's
// largest component is made positive. A flip of one sensor's mounting by 180 deg therefore flips
// its axis with it.
//
// Gyroscope and accelerometer (Olsson, Kok, Seel, Halvorsen 2020, Sensors 20:3534): the overload
// taking accelerations adds, per sample, the accelerometer residual a1_J.j1 - a2_J.j2 with a_J the
// specific force at a point of the joint axis (the joint centre) seen in each sensor: both are the
// same vector, rotated about the hinge axis, so their components along it agree. Olsson et al. use
// the raw accelerometers (exact only for sensors on the axis); here the caller moves them to the
// joint centre first (rfu::SpecificForceAt with rfu::EstimateJointCenter's r1, r2, or
// rfu::AtJointCentre). Why: in gait the thigh turns mostly about the knee axis itself, so the
// gyroscope residual barely constrains j1's tilt, and the knee's few degrees of ab/adduction and
// rotation tilt Seel's optimum by 10-14 deg (docs/rfu.md); gravity's component along the axis
// does constrain it. Unlike the gyroscope residual this one changes when one axis flips, so the
// fit also gives the relative sign (below).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rfu/quat.h"

namespace rfu {

// Which residuals the fit uses (the overload with accelerations; the gyroscope-only overload always
// uses kGyr).
enum class JointAxisResidual {
  kGyr,     // Seel 2014: |gyr1 x j1| - |gyr2 x j2| alone (the accelerations are not read)
  kGyrAcc,  // plus Olsson 2020's a1_J.j1 - a2_J.j2 on joint-centre accelerations
};
const char* ToString(JointAxisResidual residual);  // "gyr", "gyr_acc"
// The residual named by `name` ("gyr", "gyr_acc"); throws std::invalid_argument naming it.
JointAxisResidual JointAxisResidualFromString(const std::string& name);

struct JointAxisParams {
  double min_rate_rad_s = 0.5;  // skip samples where either |gyr| is below this [rad/s]
  JointAxisResidual residual = JointAxisResidual::kGyrAcc;  // the overload with accelerations
  // kGyrAcc: an accelerometer residual of this size weighs as much as a gyroscope residual of
  // 1 rad/s (the accelerometer residual is divided by it) [m/s^2]. Tuned on simulated walking
  // (seed 777, 4 subjects x 30 s; docs/rfu.md), not on the paper study.
  double acc_scale_m_s2 = 0.45;
  // kGyrAcc: the gyroscope-only fit is run as well, and kept where the combined fit's relative
  // (gyroscope) residual exceeds this multiple of its own (both floored at 0.01): the accelerometer
  // residual may move the axis within the gyroscope's valley, not out of it (a ball joint such as
  // the hip, or a poorly found centre, breaks a1_J.j1 = a2_J.j2 far more than the knee's wobble)
  // [-]. Infinity: never.
  double max_gyr_residual_ratio = 1.5;
  int max_samples = 3000;    // use at most this many samples (evenly spread) [-]
  int starts = 8;            // deterministic starting points spread over the sphere [-]
  int max_iterations = 100;  // per start
  // Levenberg-Marquardt's stopping rules: Ceres' function tolerance (relative cost change [-]),
  // gradient tolerance (max-norm of the projected gradient [cost/rad]) and parameter tolerance
  // (relative step [-]).
  // Tight, so that the fit stops at its minimum: with Ceres' defaults (1e-6, 1e-10, 1e-8) it
  // stopped short in the hip's flat valley, where two roundings of the same residual sums gave
  // axes 0.37 deg apart (paper_walking, now paper_walking_rigid, December 2026; with these, 0).
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  // Below this identifiability (JointAxisResult::identifiability) the movement does not determine
  // the axes: status kNotIdentifiable. 0.05: turning the axes by 10 deg in their least-determined
  // direction raises the fit's RMS residual by less than 0.9 % of the RMS rate, below a real knee's
  // own departure from a hinge (relative residuals of 0.02-0.1, docs/rfu.md). Chosen from the
  // movements' physics, then checked (not tuned): simulated knees in walking, running, stairs and
  // sit-to-stand 0.42-1.38, ankles 0.10-0.92 but one of 0.000; the paper gimbal's j2 below 0.01
  // (docs/rfu.md, "Identifiability") [-]. 0: never.
  double min_identifiability = 0.05;
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

enum class JointAxisStatus {
  kOk,
  kTooFewSamples,  // fewer than 20 samples with enough rotation: axes are the hints or +x
  kNoConvergence,  // every start failed to converge (the cost is determined): best result returned
  // The movement does not determine the axes (identifiability below min_identifiability): the
  // cost is flat along some direction of the four angles, e.g. a segment turning about one axis
  // only (the gimbal's proximal IMU), or both turning about the hinge alone at proportional rates:
  // best result returned, not to be trusted.
  kNotIdentifiable,
};
// "ok", "too_few_samples", "no_convergence", "not_identifiable".
const char* ToString(JointAxisStatus status);

struct JointAxisResult {
  Vec3 j1_S1 = Vec3::UnitX();
  Vec3 j2_S2 = Vec3::UnitX();
  JointAxisStatus status = JointAxisStatus::kTooFewSamples;
  int samples_used = 0;
  double rms_residual_rad_s = 0.0;  // RMS of |gyr1 x j1| - |gyr2 x j2| at the solution
  double relative_residual =
      0.0;  // quality figure: RMS residual / RMS |gyr1| over the samples used (0 = perfect hinge)
  // The residuals of the fit returned: kGyr for the gyroscope-only overload, and for kGyrAcc where
  // the combined fit was rejected (max_gyr_residual_ratio).
  JointAxisResidual residual = JointAxisResidual::kGyr;
  // kGyrAcc requested: RMS of a1_J.j1 - a2_J.j2 at the combined fit's solution [m/s^2], and its
  // relative residual over the gyroscope-only fit's (floored, whether or not it was kept) [-].
  double rms_acc_residual_m_s2 = 0.0;
  double gyr_residual_ratio = 0.0;
  // How well the movement determines the axes [-]: sqrt(lambda_min / 2) / RMS |gyr1|, lambda_min
  // the least eigenvalue of the secant Hessian (steps of 2 deg) of the fit's mean squared residual
  // over the four axis angles (two tangent directions per axis) at the solution, i.e. the RMS
  // residual gained per radian of the least-determined direction, relative to the rate. A secant,
  // not the Jacobian at the solution: an exact hinge's residual has a kink there (|gyr x j| = 0),
  // where a derivative would call a well-determined axis flat. 0 where no fit was made.
  double identifiability = 0.0;
};

// gyr1, gyr2: rates of the two sensors at the same instants [rad/s]. Hints (optional) fix the
// global sign.
JointAxisResult IdentifyJointAxis(const std::vector<Vec3>& gyr1_S1,
                                  const std::vector<Vec3>& gyr2_S2,
                                  const JointAxisParams& params = {},
                                  const std::optional<Vec3>& j1_hint_S1 = std::nullopt,
                                  const std::optional<Vec3>& j2_hint_S2 = std::nullopt);

// Gyroscope and accelerometer (params.residual kGyrAcc, the default; kGyr ignores acc1_J, acc2_J
// and equals the overload above). acc1_J_S1, acc2_J_S2: the specific force at the joint centre (a
// point of the axis) in each sensor frame at the same instants as the rates [m/s^2]. The
// gyroscope residual is taken where both rates exceed min_rate_rad_s, the accelerometer residual at
// every sample (each evenly thinned to max_samples). Signs: the fit itself tells the relative sign
// (the lower cost of (j1, j2) and (j1, -j2), each refined); with a hint for each sensor each axis
// takes its hint's sign, as above; else the global sign follows the one hint, else j1's largest
// component is made positive. Where the combined fit's relative residual exceeds
// max_gyr_residual_ratio times the gyroscope-only fit's, that fit is returned instead (residual
// kGyr). Throws std::invalid_argument for series of different lengths.
JointAxisResult IdentifyJointAxis(const std::vector<Vec3>& gyr1_S1,
                                  const std::vector<Vec3>& gyr2_S2,
                                  const std::vector<Vec3>& acc1_J_S1,
                                  const std::vector<Vec3>& acc2_J_S2,
                                  const JointAxisParams& params = {},
                                  const std::optional<Vec3>& j1_hint_S1 = std::nullopt,
                                  const std::optional<Vec3>& j2_hint_S2 = std::nullopt);

// Streaming form: add samples as they arrive (rates below the threshold are not kept), identify at
// any time. Result() equals IdentifyJointAxis on the samples added so far.
class JointAxisAccumulator {
 public:
  explicit JointAxisAccumulator(JointAxisParams params = {}) : params_(params) {
    params_.Validate();
  }
  void Add(const Vec3& gyr1_S1, const Vec3& gyr2_S2) {
    if (gyr1_S1.norm() >= params_.min_rate_rad_s && gyr2_S2.norm() >= params_.min_rate_rad_s) {
      g1_.push_back(gyr1_S1);
      g2_.push_back(gyr2_S2);
    }
  }
  std::size_t size() const { return g1_.size(); }
  JointAxisResult Result(const std::optional<Vec3>& j1_hint_S1 = std::nullopt,
                         const std::optional<Vec3>& j2_hint_S2 = std::nullopt) const {
    return IdentifyJointAxis(g1_, g2_, params_, j1_hint_S1, j2_hint_S2);
  }

 private:
  JointAxisParams params_;
  std::vector<Vec3> g1_, g2_;
};

}  // namespace rfu
