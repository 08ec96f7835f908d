#pragma once
// Gait synthesis for the walking scenario: the paper's protocol (calibration before and after,
// level walking in between) and the joint trajectories of one trial, from a parametric gait cycle
// fitted to normative data (per-subject variation, stride-to-stride variability) or a user's
// OpenSim .mot file.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "simgen/core/realism.h"
#include "simgen/motion/mot_file.h"
#include "simgen/motion/walking_population.h"

namespace simgen {

// The ground-truth angle columns: <joint>_<axis>_deg (clinical signs, docs/conventions.md).
std::vector<std::string> JointAngleColumns();

// A knee that is not a hinge, its translation: the tibia's anterior translation relative to the
// femur (the model's slide kKneeApJoint, along the tibia's X) linear in the knee's flexion f =
// -q[knee_flexion]: x = 1e-3 knee_ap_translation_mm f / 60 deg, from the limb's q, qd, qdd
// (kLimbDofs order, as WalkingMotion::Eval gives them) [m], [m/s], [m/s^2].
struct KneeTranslation {
  double x_m = 0.0, v_m_s = 0.0, a_m_s2 = 0.0;
};
KneeTranslation KneeApTranslation(const RealismParams& realism, const double* q, const double* qd,
                                  const double* qdd);

// A user's OpenSim .mot for the walking kind (walking.motion_file; docs/walking.md, "Your own
// motion file"): the columns it reads (gait2392's right-leg names) and the limb DoF each drives,
// times `sign`; translations relative to the first row.
struct WalkingMotColumn {
  const char* column;
  const char* dof;
  double sign;
  bool relative;
};
const std::vector<WalkingMotColumn>& WalkingMotColumns();
// The conventions the scenario gives its motion file (units, signs).
MotConventions WalkingMotConventions(const WalkingParams& params);
// Refuses a motion no human right leg performs, in the limb's conventions (knee flexion from -20 to
// 170 deg, hip angles within +-150 deg, ankle within +-90 deg, pelvis tilt and list within +-90
// deg) or rotations that look like radians read as degrees: ScenarioError naming the file, the
// column, the range found and the likely cause (sign, units). Nothing where
// params.allow_implausible.
void CheckWalkingMotPlausible(const MotFile& mot, const WalkingParams& params);

// What a motion file's own motion says of the activity, for honest manifests: the progression speed
// (pelvis_tx's mean velocity, OpenSim X forward) and the stride frequency (the period at which
// hip_flexion_r repeats: the first autocorrelation peak above 0.7 between 0.4 and 3 s, within
// the file's first two thirds); unset where the file lacks the column or does not repeat.
struct MotActivity {
  std::optional<double> speed_m_s;
  std::optional<double> stride_hz;
};
MotActivity MotionActivity(const MotFile& mot);

// Protocol phases of one walking trial: label, start, end [s]. With a motion file the walking phase
// is the file, exactly, with to_motion before and from_motion after it (motion_transition_s each).
struct ProtocolPhase {
  std::string label;
  double t_start_s, t_end_s;
};
// Which part of the protocol one recording holds: all of it (walking.calibration per_trial), or,
// per block, the calibrations before the block, one trial (a still start, labelled rest, then the
// walking), or the calibrations after it.
enum class WalkingRecording { kProtocol, kCalibrationPre, kTrial, kCalibrationPost };
std::vector<ProtocolPhase> WalkingProtocol(
    const WalkingParams& params, double walking_s,
    WalkingRecording recording = WalkingRecording::kProtocol);

// Joint trajectories of one trial: q, qd, qdd of every DoF (kLimbDofs order) at time t.
// One thread at a time: the modulations' angle addition caches the sines of the current 1/16-s cell
// (walking_motion.cc, Sines), and copies share it, so Eval and Position, although const, must not
// run concurrently on one object or its copies (generation makes one per recording). The values
// are a function of t alone whatever was evaluated before (tested).
class WalkingMotion {
 public:
  // `realism`: its motion effects (imperfect calibration movements, the
  // knee's coupled ab/adduction and rotation), drawn from `realism_seed` (its own stream: the
  // rigid motion's draws are unchanged). `recording`: the protocol's phases it holds.
  WalkingMotion(const Subject& subject, const WalkingParams& params, double walking_s,
                std::uint64_t seed, const RealismParams& realism = {},
                std::uint64_t realism_seed = 0,
                WalkingRecording recording = WalkingRecording::kProtocol);
  void Eval(double t, double* q, double* qd, double* qdd) const;  // arrays of kLimbDofs.size()
  // q alone: the same bits as Eval's q, without the rates' arithmetic (the optical reference, the
  // angles at instants no IMU samples).
  void Position(double t, double* q) const;
  const std::vector<ProtocolPhase>& phases() const { return phases_; }
  double duration_s() const { return phases_.back().t_end_s; }
  // Right heel strikes of the parametric gait (stride phase 0, docs/walking.md) and the walking
  // envelope's value at each (0..1: the gait ramps in and out); none for a motion file.
  const std::vector<double>& heel_strikes_s() const;
  const std::vector<double>& heel_strike_weights() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
  std::vector<ProtocolPhase> phases_;
};

}  // namespace simgen
