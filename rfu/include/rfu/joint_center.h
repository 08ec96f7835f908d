#pragma once
// Joint centre estimation from two IMUs after Seel, Schauer, Raisch 2012 (IEEE CCA, "Joint axis and
// position estimation from inertial measurement data by exploiting kinematic constraints"; also
// Crabolu et al. 2017): the joint centre J is one point of both segments, so its specific force
// seen from either sensor has the same norm at every instant,
//
//   | a1 + dw1 x r1 + w1 x (w1 x r1) | = | a2 + dw2 x r2 + w2 x (w2 x r2) |,
//
// with a the accelerometer's specific force [m/s^2], w the gyroscope's rate [rad/s], dw its
// derivative [rad/s^2] (AngularAcceleration below) and r_i the centre's position relative to
// sensor i, in S_i [m]. The norms need no orientation estimate, so magnetic distortion does not
// enter. r1, r2 are fitted by Levenberg-Marquardt (Ceres, analytic derivatives), each sample's
// residual under a Cauchy loss after a plain fit; FitJointCenter low-passes the signals first
// (beyond Seel et al.: on realistic walking the centre's error fell 2-4 times, docs/rfu.md).
//
// A joint that moves about one axis only (a hinge) leaves the centre's position along that axis
// unobservable: any point of the axis fits. The fit reports this (status kHingeLike, from the
// Jacobian's smallest singular value) and then returns the point of the line closest to both
// sensors (the minimum of |r1|^2 + |r2|^2 along the unobservable direction), as Seel et al. do.

#include <vector>

#include "rfu/quat.h"

namespace rfu {

struct JointCenterParams {
  // Use at most this many samples (evenly spread) [-]: 1500 since December 2026 (3000 before;
  // on the development set of docs/rfu.md the centres and the methods' errors were the same to
  // sampling noise, at half the fit's cost).
  int max_samples = 1500;
  int max_iterations = 200;   // Levenberg-Marquardt iterations [-]
  double min_rate_rad_s = 0;  // skip samples where both |gyr| are below this [rad/s]
  // A direction of (r1, r2) whose singular value is below this fraction of the largest is
  // unobservable (a hinge's axis) [-].
  double hinge_ratio = 0.02;
  // Cauchy loss scale on each sample's residual [m/s^2], refined from the plain least-squares fit;
  // 0: the plain fit only. Soft tissue, heel-strike transients and the sensors' own sampling
  // instants leave residuals of several m/s^2 in a few samples; a loss of the order of the
  // residual of a rigid pair (0.1-0.5 m/s^2 in walking) keeps them from pulling the centre
  // (docs/rfu.md, "Joint centre estimation").
  double loss_scale_m_s2 = 0.5;
  // FitJointCenter's zero-lag low-pass of the accelerations and rates before the fit [Hz]; 0: none.
  // The constraint holds at every frequency for rigid segments; walking's kinematics lie below
  // about 6 Hz (Winter 2009, Biomechanics and Motor Control of Human Movement, 4th ed., section
  // 3.4.4.3, the cutoff for gait marker data), what lies above is soft-tissue wobble, impacts and
  // noise, which the angular acceleration's derivative amplifies.
  double lowpass_hz = 6.0;
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

enum class JointCenterStatus {
  kOk,
  kHingeLike,      // one direction unobservable: the closest point of the axis line (see above)
  kTooFewSamples,  // fewer than 20 usable samples: r1 = r2 = 0
  kNoConvergence,  // the solver did not converge: best iterate returned
};
const char* ToString(JointCenterStatus status);  // "ok", "hinge_like", ...

struct JointCenterResult {
  Vec3 r1_S1 = Vec3::Zero();  // joint centre relative to sensor 1, in S1 [m]
  Vec3 r2_S2 = Vec3::Zero();  // joint centre relative to sensor 2, in S2 [m]
  JointCenterStatus status = JointCenterStatus::kTooFewSamples;
  int samples_used = 0;
  double rms_residual_m_s2 = 0.0;  // RMS of the norm difference at the solution [m/s^2]
  // Quality figure: RMS residual / RMS |a1| over the samples used (0 = both norms agree exactly).
  double relative_residual = 0.0;
  // Smallest / largest singular value of the residual's Jacobian at the solution: small where a
  // direction is poorly observable (kHingeLike below hinge_ratio) [-].
  double observability = 0.0;
};

// The samples of both sensors at the same instants, uniformly spaced by dt_s. dw1, dw2: angular
// accelerations in S1, S2 (AngularAcceleration of the rates). Throws std::invalid_argument for
// series of different lengths.
JointCenterResult EstimateJointCenter(const std::vector<Vec3>& acc1_S1,
                                      const std::vector<Vec3>& gyr1_S1,
                                      const std::vector<Vec3>& dgyr1_S1,
                                      const std::vector<Vec3>& acc2_S2,
                                      const std::vector<Vec3>& gyr2_S2,
                                      const std::vector<Vec3>& dgyr2_S2,
                                      const JointCenterParams& params = {});

// EstimateJointCenter on raw series sampled every dt_s: both sensors' accelerations and rates
// low-passed by rfu::ZeroLagButterworth at params.lowpass_hz (one pass, where it is below 0.45 of
// the sample rate), then the angular accelerations of the filtered rates (AngularAcceleration). A
// sample where any series is non-finite is bridged by a straight line for the filter and left
// unusable, with the samples within one cutoff period of it. Throws std::invalid_argument for
// series of different lengths or a dt_s that is not positive.
JointCenterResult FitJointCenter(const std::vector<Vec3>& acc1_S1, const std::vector<Vec3>& gyr1_S1,
                                 const std::vector<Vec3>& acc2_S2, const std::vector<Vec3>& gyr2_S2,
                                 double dt_s, const JointCenterParams& params = {});

// The angular acceleration [rad/s^2] of rates sampled every dt_s, by the 5-point Savitzky-Golay
// derivative (a quadratic fitted to five samples): dw(k) = (-2 w(k-2) - w(k-1) + w(k+1) +
// 2 w(k+2)) / (10 dt), exact for quadratics, lag-free, with a noise gain of 1/(sqrt(10) dt) per
// sample instead of the central difference's 1/(sqrt(2) dt). The first and last two samples use
// the 3-point one-sided and central differences. Fewer than 3 samples give zeros.
std::vector<Vec3> AngularAcceleration(const std::vector<Vec3>& gyr_S, double dt_s);

// The specific force at the point r_S (relative to the sensor, in S) of the sensor's rigid body:
// a + dw x r + w x (w x r) [m/s^2] (the lever-arm transfer).
Vec3 SpecificForceAt(const Vec3& acc_S, const Vec3& gyr_S, const Vec3& dgyr_S, const Vec3& r_S);

}  // namespace rfu
