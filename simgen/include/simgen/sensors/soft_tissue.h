#pragma once
// An IMU that is not rigidly fixed to its bone: the motion of its attachment A relative to the
// site S where a rigid mounting would hold it, and A's exact signals from S's (docs/realism.md).
//
// Soft-tissue artefact (STA), linear in the adjacent joint angles theta_j (qpos, zero in the
// static calibration posture; Dumas et al. 2014, Camomilla et al. 2017), plus the wobbling mass's
// damped oscillation after each heel strike t_k (Forner-Cordero et al. 2008), and the impact's
// transient along the sensor's standing vertical u_up (upward at contact), both weighted by the
// gait envelope e_k at t_k:
//   r_SA(t)   = sum_j a_j theta_j(t) + sum_k e_k u_r h(t - t_k)   rotation vector, R_SA = Exp(r_SA)
//   p_SA_S(t) = sum_j b_j theta_j(t) + sum_k e_k (u_p h(t - t_k) - A u_up g(t - t_k))   [m]
// (h: first displacement peak 1; g: peak acceleration 1, A the impact's peak [m/s^2]).
// The derivatives are analytic (theta's from qvel and qacc), so A's gyroscope and accelerometer
// signals are exact:
//   w_WA_A = R_SA^T w_WS_S + J_r(r_SA) dr_SA/dt                   (J_r: SO(3)'s right Jacobian)
//   f_A    = R_SA^T (f_S + alpha_WS_S x p + w x (w x p) + 2 w x dp/dt + d2p/dt2),  w = w_WS_S

#include <cstddef>
#include <vector>

#include "rfu/quat.h"
#include "simgen/core/damped_oscillation.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"

namespace simgen {

// The attachment's pose relative to S and its rates at one instant.
struct AttachmentMotion {
  rfu::Vec3 r_SA = rfu::Vec3::Zero();    // rotation vector [rad]
  rfu::Vec3 dr_SA = rfu::Vec3::Zero();   // its time derivative [rad/s]
  rfu::Vec3 p_SA_S = rfu::Vec3::Zero();  // [m]
  rfu::Vec3 v_SA_S = rfu::Vec3::Zero();  // d/dt p_SA_S in S [m/s]
  rfu::Vec3 a_SA_S = rfu::Vec3::Zero();  // d2/dt2 p_SA_S in S [m/s^2]
};

// SO(3)'s right Jacobian: Exp(r)^T d/dt Exp(r) = [J_r(r) dr/dt]x.
rfu::Mat3 RightJacobianSO3(const rfu::Vec3& r);

// A's exact signals from S's: pose, gyroscope and specific force (the equations above).
// `alpha_WS_S`: S's angular acceleration in S [rad/s^2].
SiteState AttachedSignals(const SiteState& s, const rfu::Vec3& alpha_WS_S,
                          const AttachmentMotion& m);

// One adjacent degree of freedom of an attachment: its qpos/qvel index and the range over which
// the coefficient's peak is set [rad].
struct AdjacentDof {
  std::size_t index = 0;
  double range_rad = 1.0;
};

class SoftTissueArtefact {
 public:
  struct Amplitudes {
    double sta_rad = 0.0, sta_m = 0.0;        // peak STA rotation and translation
    double wobble_rad = 0.0, wobble_m = 0.0;  // first peak of the wobble
    double impact_m_s2 = 0.0;                 // peak acceleration of the impact transient
  };
  // Draws the coefficients: per adjacent DoF a uniform direction and a weight (uniform in [0.5,
  // 1], normalised over the DoFs), a_j = sta_rad w_j u_j / range_j, so that the STA's peak over
  // the ranges is at most sta_rad (likewise b_j); the wobble's directions u_r, u_p uniform.
  // `impact` (normalised to its peak acceleration) along `up_S`, the unit vector of S that is
  // vertical when the subject stands.
  SoftTissueArtefact(const std::vector<AdjacentDof>& dofs, const Amplitudes& amplitudes,
                     const DampedOscillation& wobble, const DampedOscillation& impact,
                     const rfu::Vec3& up_S, Rng& rng);
  // Heel strikes with their envelope weights (sorted by time).
  void SetHeelStrikes(std::vector<double> t_s, std::vector<double> weight);
  AttachmentMotion Eval(double t, const double* qpos, const double* qvel, const double* qacc) const;

 private:
  std::vector<AdjacentDof> dofs_;
  std::vector<rfu::Vec3> a_, b_;                                 // per DoF [rad/rad], [m/rad]
  rfu::Vec3 u_r_ = rfu::Vec3::Zero(), u_p_ = rfu::Vec3::Zero();  // wobble [rad], [m]
  DampedOscillation wobble_, impact_;
  rfu::Vec3 impact_S_ = rfu::Vec3::Zero();  // -A u_up [m/s^2]
  double support_s_ = 0.0;                  // the longer of the two responses
  std::vector<double> strikes_, weights_;
};

// A uniformly distributed unit vector.
rfu::Vec3 UniformDirection(Rng& rng);

}  // namespace simgen
