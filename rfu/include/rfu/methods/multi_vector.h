#pragma once
// multi_vector: rfulab's own RFU method (beyond the literature; docs/rfu.md). The correction q_E1E2
// is tracked by a Kalman filter on the rotation (an error state of three small angles in E1, as a
// multiplicative EKF), updated at every sample by every vector the two sensors share:
//
//   - the specific force at the joint centre (rfu/joint_center.h), full vectors: the joint centre
//     is one point of both segments, so a1_J(E1) = q_E1E2 a2_J(E2) holds for gravity and movement
//     accelerations alike; its horizontal part tells the heading while the segments accelerate;
//   - the magnetic field, where it is consistent between the two sensors (norm and dip agree) and
//     with the current estimate (a homogeneous field: m1(E1) = q_E1E2 m2(E2));
//   - the joint axis where the joint is a hinge: j1(E1) = q_E1E2 j2(E2) constrains the rotations
//     perpendicular to the axis (off by default: axis_noise_rad 0).
//
// Between samples the correction is a random walk (tilt_walk, heading_walk): the covariance P grows
// by them and shrinks by what the observations tell. A direction the observations do not see (the
// heading while the segments stand still and the field is rejected) therefore stays where it was
// and only its uncertainty grows; it is not steered by the noise of vectors that carry no
// information about it (the flaw of the exponential-window Wahba fit this replaces, December 2026:
// the hip's heading wandered by up to 180 deg during the calibration postures, docs/rfu.md).
// Each observation enters with weight 1/sigma^2 times a robust (Geman-McClure) factor of its
// innovation, normalised by its noise and the prediction's uncertainty, so an outlier (a local
// field disturbance, an impact) counts little; the field is judged against the estimate after the
// accelerations and the axis of the same sample, so that a disturbed field cannot drag the
// reference it is judged by. Each step costs a few 3x3 products: O(1), causal, streaming.
//
// MultiVectorSmooth is the offline (non-causal) form: the same filter run forwards and backwards in
// time, the two estimates fused per sample by their information (a two-filter smoother).
//
// Frames: docs/conventions.md; q_E1E2 maps E2 vectors onto E1 (a_E1 = q_E1E2 a_E2).

#include <memory>
#include <vector>

#include "rfu/rfu_method.h"

namespace rfu {

struct MultiVectorParams {
  // Random walk of the correction's tilt (rotations about E1's horizontal axes) and heading (about
  // its vertical) [rad/sqrt(s)]: 1 deg after 1 s, 7.7 deg after a minute. How fast the filters'
  // frames drift apart; chosen on the development sets of docs/rfu.md ("multi_vector"), not on the
  // scenarios judged.
  double tilt_walk_rad_sqrt_s = 0.0175;
  double heading_walk_rad_sqrt_s = 0.0175;
  // The correction's standard deviation before the first sample [rad].
  double initial_std_rad = 0.5;
  // Standard deviation of the difference of the two joint-centre specific forces [m/s^2]: soft
  // tissue, the wobble after heel strike and a centre some centimetres off leave 1-3 m/s^2 in
  // realistic walking (docs/rfu.md, "multi_vector").
  double acc_noise_m_s2 = 2.0;
  double mag_noise_rad = 0.05;  // direction noise of a consistent field [rad] (about 3 deg)
  // Direction error of an identified joint axis [rad]; 0: the axis is not used (the default: a
  // realistic knee is not a hinge, and its identified axis was 15 deg off on exact orientations).
  double axis_noise_rad = 0.0;
  double mag_norm_tolerance = 0.05;  // relative norm difference between the sensors at which the
                                     // field's weight falls to exp(-1/2) [-]
  double mag_dip_tolerance_rad = 0.035;  // dip difference at which it falls to exp(-1/2) [rad]
  // Scale of the robust weights, in units of each innovation's sigma [-].
  double robust_scale = 3.0;
  // Time constant over which the observations' information is summed for the status [s]:
  // kDegenerate where it spans fewer than two directions (the heading unobserved). Also the length
  // of the first stretch, a weighted Wahba fit of every observation with the prior as a
  // pseudo-observation, from which the filter starts (its linearisation would freeze in a large
  // first error).
  double observability_window_s = 1.0;
  void Validate() const;  // throws std::invalid_argument naming the field and value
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
  Quat q_E1E2 = Quat::Identity();
  Mat3 P = Mat3::Zero();     // covariance of the correction's small angles in E1 [rad^2]
  Mat3 info = Mat3::Zero();  // the observations' information over observability_window_s
  bool degenerate = false;   // some sample's window left the heading unobserved
  // The first observability_window_s: a Wahba fit of the attitude profile B = sum w a b^T (Bbb =
  // sum w b b^T for its information); the filter runs from then on.
  bool filtering = false;
  Mat3 B = Mat3::Zero(), Bbb = Mat3::Zero();
};

// The stream takes accelerations already at the joint centre (PairSample's acc1, acc2;
// rfu::AtJointCentre). The field is read only with `use_magnetometer` (false for 6D orientations),
// the joint axis only where the context says the joint is a hinge and axis_noise_rad > 0. Status
// kDegenerate where the observations of the last observability_window_s spanned fewer than two
// directions, after the first such window (the heading was held).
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

// Offline form over a whole series whose accelerations are at the joint centre (see above): q_E1E2
// at every sample, the status as the stream's.
RfuResult MultiVectorSmooth(const PairData& at_centre, const MultiVectorParams& params,
                            bool use_magnetometer = true);

RfuMethodInfo MultiVectorMethodInfo();        // multi_vector (causal)
RfuMethodInfo MultiVectorSmoothMethodInfo();  // multi_vector_smooth (offline)

}  // namespace rfu
