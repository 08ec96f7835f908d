#pragma once
// multi_vector: rfulab's own RFU method (beyond the literature; docs/rfu.md). The correction q_E1E2
// is the rotation that best maps every vector the two sensors share from E2 onto E1 over a sliding
// (exponentially forgetting) window, a weighted Wahba problem solved at every sample:
//
//   - the specific force at the joint centre (rfu/joint_center.h), full vectors: the joint centre
//     is one point of both segments, so a1_J(E1) = q_E1E2 a2_J(E2) holds for gravity and movement
//     accelerations alike; its horizontal part fixes the heading while the segments accelerate;
//   - the magnetic field, where it is consistent between the two sensors (norm and dip agree) and
//     with the current estimate (a homogeneous field: m1(E1) = q_E1E2 m2(E2));
//   - the joint axis where the joint is a hinge: j1(E1) = q_E1E2 j2(E2) constrains the rotations
//     perpendicular to the axis.
//
// Each observation enters with weight 1/sigma^2 times a robust (Geman-McClure) factor of its
// residual under a reference, so an outlier (a local field disturbance, an impact) counts little:
// for the accelerations and the axis the previous estimate, for the field the estimate from the
// accelerations and the axis alone (the previous estimate where they leave the heading open), so
// that a disturbed field cannot drag the reference it is judged by.
// The window is exponential with time constant window_time_s: the attitude profile matrix
// B = sum w a b^T decays by exp(-dt / window_time_s) per step, so each step costs O(1) and the
// method is causal and streaming. A weak pseudo-observation of the previous estimate keeps the
// correction defined (held) where the window spans fewer than two directions.
//
// MultiVectorSmooth is the offline (non-causal) form: the same observations with a two-sided
// window, robust weights re-evaluated against the smoothed estimate (one re-weighting pass).
//
// Frames: docs/conventions.md; q_E1E2 maps E2 vectors onto E1 (a_E1 = q_E1E2 a_E2).

#include <memory>
#include <vector>

#include "rfu/rfu_method.h"

namespace rfu {

struct MultiVectorParams {
  // Time constant of the exponential window [s]: chosen on the development sweep
  // study/sweeps/multi_vector.yaml (1, 2, 4, 8 s; docs/rfu.md), where the correction changes within
  // a stride.
  double window_time_s = 1.0;
  // Standard deviation of the difference of the two joint-centre specific forces [m/s^2]: 1 cm of
  // centre error at 5 rad/s is 0.25 m/s^2, 1 deg of orientation error on gravity 0.17 m/s^2.
  double acc_noise_m_s2 = 0.5;
  double mag_noise_rad = 0.05;  // direction noise of a consistent field [rad] (about 3 deg)
  double axis_noise_rad = 0.1;  // direction error of an identified joint axis [rad] (about 6 deg)
  double mag_norm_tolerance = 0.05;  // relative norm difference between the sensors at which the
                                     // field's weight falls to exp(-1/2) [-]
  double mag_dip_tolerance_rad = 0.035;  // dip difference at which it falls to exp(-1/2) [rad]
  double robust_scale = 3.0;             // scale of the robust weights, in units of each noise [-]
  double hold_weight = 1.0;    // weight of the previous estimate's pseudo-observation (3 unit
                               // vectors), relative to one unit-vector observation of sigma 1 rad
  double hold_fraction = 0.0;  // ... plus this share of the window's weight (|B|) [-]
  void Validate() const;       // throws std::invalid_argument naming the field and value
};

// The vector pairs of one sample in E1 (a) and E2 (b), with their weights before the robust factor
// (0 = not observed).
struct MultiVectorObservations {
  Vec3 a_acc = Vec3::Zero(), b_acc = Vec3::Zero();
  Vec3 a_mag = Vec3::Zero(), b_mag = Vec3::Zero();    // unit vectors
  Vec3 a_axis = Vec3::Zero(), b_axis = Vec3::Zero();  // unit vectors
  double w_acc = 0.0, w_mag = 0.0, w_axis = 0.0;
};

struct MultiVectorState {
  bool started = false;
  double t_prev_s = 0.0;
  double t_first_s = 0.0;
  Mat3 B_inertial = Mat3::Zero();  // the window's attitude profile matrix: accelerations, axis
  Mat3 B_mag = Mat3::Zero();       // ... and the field
  Quat q_E1E2 = Quat::Identity();
  bool degenerate = false;  // some sample's window spanned fewer than two directions
};

// The stream takes accelerations already at the joint centre (PairSample's acc1, acc2;
// rfu::AtJointCentre). The field is read only with `use_magnetometer` (false for 6D orientations),
// the joint axis only where the context says the joint is a hinge. Status kDegenerate where the
// window spanned fewer than two directions after the first window (the correction was held).
class MultiVectorMethod final : public RfuMethod {
 public:
  MultiVectorMethod(const RfuContext& context, MultiVectorParams params = {},
                    bool use_magnetometer = true);
  Quat Update(const PairSample& s) override;  // q_E1E2 for this sample
  // The same with the sample's observations already made (Observe(s)): the smoother keeps them.
  Quat Update(const PairSample& s, const MultiVectorObservations& o);
  RfuStatus status() const override {
    return state_.degenerate ? RfuStatus::kDegenerate : RfuStatus::kOk;
  }
  const MultiVectorState& state() const { return state_; }

  // The vector pairs of a sample and their weights before the robust factor (public for the
  // smoother and tests).
  MultiVectorObservations Observe(const PairSample& s) const;

 private:
  Vec3 j1_S1_, j2_S2_;
  bool use_axis_;
  bool use_magnetometer_;
  MultiVectorParams p_;
  MultiVectorState state_;
};

// The observations' two groups: the field is judged against the others' estimate.
enum class MultiVectorPart { kInertial, kMagnetic };  // (acceleration, axis) or the field

// The weighted outer products of one sample's observations of `part`, each observation's weight
// times its robust factor under q_ref (robust false: factor 1).
Mat3 MultiVectorContribution(const MultiVectorObservations& o, const Quat& q_ref,
                             const MultiVectorParams& p, bool robust, MultiVectorPart part);
// The same with q_ref as its rotation matrix (the smoother has it already).
Mat3 MultiVectorContribution(const MultiVectorObservations& o, const Mat3& R_ref,
                             const MultiVectorParams& p, bool robust, MultiVectorPart part);

// Offline form over a whole series whose accelerations are at the joint centre (see above): q_E1E2
// at every sample, the status as the stream's.
RfuResult MultiVectorSmooth(const PairData& at_centre, const MultiVectorParams& params,
                            bool use_magnetometer = true);

RfuMethodInfo MultiVectorMethodInfo();        // multi_vector (causal)
RfuMethodInfo MultiVectorSmoothMethodInfo();  // multi_vector_smooth (offline)

}  // namespace rfu
