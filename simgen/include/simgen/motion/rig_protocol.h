#pragma once
// A rig's calibration protocol (docs/scenarios.md, "Calibration protocol for a rig"): the movements
// a laboratory records before and after the activity, so that every method that needs them has
// them. Around the rig's motion (simgen/motion/rig_motion.h), in this order:
//
//   static_pre, functional_pre, together_pre, to_motion | motion | from_motion, static_post,
//   functional_post, together_post
//
// - static: the model's reference posture (qpos0, every hinge at 0) held;
// - functional: the functional joints flexed and back, (1 - cos(2 pi f t)) / 2 times each one's
//   peak (a ball joint: a circumduction, rotation vector (A/2)(sin wt, sin(wt + 2pi/3),
//   sin(wt + 4pi/3)) in the joint's rest frame); Palermo et al. 2014's functional calibration, as
//   the walking kind's (docs/walking.md);
// - together: the joints of the pairs locked while the together joints move them as one (the
//   walking kind's hip ab/adduction with the knee locked; by default a free root turned by a
//   circumduction in the world), for the corrections from calibration movements (`static`,
//   `linear`);
// - to_motion, from_motion: the posture blended into the motion's first frame and out of its last,
//   each frame continued along its velocity and acceleration, g(u) = g_b + (g'_b u + g''_b u^2/2)
//   exp(-(u/w)^2), w = min(transition/3, 0.25 s) (a rotation: q_b Exp of the same in the body
//   frame), times a quintic envelope from and to the posture: value, velocity and acceleration meet
//   the motion's where it begins and ends.
// Phases are separated by transition_s of the posture. Between movements each calibration phase is
// reached and left with quintic envelopes, so the positions are C2 everywhere.
//
// Outside the motion phase qvel and qacc are central differences of the protocol's positions
// (mj_differentiatePos at h = 0.2 ms, relative accuracy about 1e-8: far below any IMU's noise); in
// the motion phase they are the motion's own, exact.
//
// The posture is qpos0 for every hinge and ball joint; slides and free joints keep the position
// (and a free joint the orientation) of the motion's first frame before it and of its last after
// it.
//
// Realism (simgen/core/realism.h) reaches the protocol as it reaches the walking kind's: each
// static repetition holds every hinge of the pairs' chains off by N(0, posture_sd_deg) (a ball
// joint: each component of a rotation vector; a limited hinge's offset folded back into its range);
// each functional repetition moves the chains' other hinges and ball joints by amplitudes uniform
// in
// +-functional_out_of_plane_deg; each together repetition bends the "locked" hinges of the chains
// by amplitudes uniform in [0, knee_unlock_deg], towards the larger side of a limited hinge's
// range.

#include <mujoco/mujoco.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "simgen/core/realism.h"
#include "simgen/motion/rig_motion.h"

namespace simgen {

struct RigCalibrationParams {
  std::string protocol = "none";  // "none": the motion alone; "standard": the protocol above
  std::string where = "both";     // "before", "after" or "both": which calibrations are recorded
  double static_s = 5.0;          // each static posture [s]
  double functional_s = 12.0;     // each functional movement [s]
  double together_s = 10.0;       // each together movement [s]
  double transition_s = 2.0;      // posture between phases, and to_motion, from_motion [s]
  double frequency_hz = 0.4;      // of the functional and together movements [Hz]
  // The default peak of a functional joint, and the together circumduction's amplitude [deg].
  double amplitude_deg = 30.0;
  // calibration.functional: joint name -> peak [deg] (sign: the direction). Empty: every pair whose
  // chain is one hinge flexes it by amplitude_deg towards the larger side of its range (positive
  // where unlimited), and a pair whose chain is one ball joint circumducts it.
  std::map<std::string, double> functional;
  // calibration.together: joint name -> peak [deg]. Empty: the root's free joint (the body every
  // IMU hangs from), circumducted by amplitude_deg; a model without one has no together phase.
  std::map<std::string, double> together;
  bool standard() const { return protocol == "standard"; }
  bool before() const { return where != "after"; }
  bool after() const { return where != "before"; }
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

// The joints of a model that a protocol moves: ids resolved from names (or the defaults above).
struct RigProtocolJoints {
  struct Move {
    int joint;        // MuJoCo joint id
    double peak_rad;  // hinge: the peak; ball/free: the circumduction's amplitude
  };
  std::vector<Move> functional, together;
  // The hinges and ball joints of the pairs' chains (realism's posture offsets, out-of-plane
  // movements and unlocking).
  std::vector<int> chains;
};

// Resolves `p`'s joint names on `m` (names checked by the scenario reader) and the defaults; `pair_
// chains` lists the joint ids between each pair's bodies (simgen/kinds/rig.h, JointsBetween).
RigProtocolJoints ResolveProtocolJoints(const RigCalibrationParams& p, const mjModel* m,
                                        const std::vector<std::vector<int>>& pair_chains,
                                        const std::vector<int>& imu_bodies);

class RigProtocol {
 public:
  // The protocol around the first `motion_s` seconds of `motion` on `m`; realism's imperfections
  // drawn from `seed` (zero realism: the nominal protocol, which the manifest's static pose
  // describes). `motion` and `m` must outlive it.
  RigProtocol(const RigCalibrationParams& params, const RigProtocolJoints& joints,
              const RealismParams& realism, std::uint64_t seed, const mjModel* m,
              const RigMotion& motion, double motion_s);
  double duration_s() const { return duration_s_; }
  double motion_start_s() const { return motion_start_s_; }  // the motion's first row
  // Every phase, in time order (motion: dataset's kPhaseMotion).
  const std::vector<dataset::Phase>& phases() const { return phases_; }
  bool has_together() const { return !joints_.together.empty(); }
  // qpos (nq), qvel and qacc (nv) at t seconds from the trial's start.
  void Eval(double t, double* qpos, double* qvel, double* qacc) const;
  // The positions alone.
  void Position(double t, double* qpos) const;

 private:
  struct Span {
    double a, b;  // the phase
    int kind;     // 0 static, 1 functional, 2 together
    int rep;      // 0 before, 1 after
  };
  RigCalibrationParams p_;
  RigProtocolJoints joints_;
  const mjModel* m_;
  const RigMotion& motion_;
  // The posture of each repetition (0 before, 1 after): qpos0, but each slide and free joint's
  // position and a free joint's orientation where the motion begins (0) and ends (1), so that a
  // motion that travels (overground, a turned root) is not pulled back to the model's origin.
  std::vector<double> posture_q_[2];
  std::vector<dataset::Phase> phases_;
  std::vector<Span> spans_;
  double motion_s_ = 0.0;  // the motion's length used
  double duration_s_ = 0.0, motion_start_s_ = 0.0, blend_w_s_ = 0.25;
  // Realism, per repetition (0 before, 1 after): the static posture's offset per qpos address of
  // the chains' hinges and ball joints (a ball: a rotation vector, 3 values from its address), the
  // functional movement's out-of-plane amplitudes and the together movement's unlocking, per chain
  // joint [rad].
  std::vector<std::map<int, std::vector<double>>> posture_, out_of_plane_, unlock_;
};

}  // namespace simgen
