#pragma once
// A virtual optical motion-capture reference (OMC; issue #13 item 7, docs/omc.md): what a Vicon +
// Visual3D lab would have reported as the "true" joint angles of a simulated trial.
//
// Per sample n (t_n = n / rate_hz), for each segment s of the lower limb (pelvis, thigh, shank,
// foot), with B the bone's frame (MuJoCo body), C its skin-marker cluster:
//   markers   m_k_W = p_WB + R_WB (c_B + d_B + R_D (m_k_B - c_B) + e_k_B) + noise_k
//             R_D = Exp(sum_j a_j theta_j), d_B = sum_j b_j theta_j      rigid STA of the cluster
//             e_k_B = sum_j c_kj theta_j                                  non-rigid STA per marker
//             (theta_j: the adjacent joint angles, qpos; zero in the standing calibration posture,
//             where the cluster's reference geometry m_k_B is recorded; Bonci et al. 2014,
//             Camomilla et al. 2015, 2017)
//   low-pass  every marker coordinate over the whole trial, Visual3D's default: a 2nd-order
//             Butterworth run forwards and backwards (4th order, zero lag) at lowpass_hz, the
//             per-pass cutoff corrected so that the whole filter is -3 dB at lowpass_hz, the line
//             through the end samples removed before and restored after, reflected_frames
//             reflected about each end (rfu/zero_lag_filter.h: computed in overlapping
//             windows, the whole-trial values up to rounding)
//   pose      (R_WB, p_WB)^ = the least-squares rigid fit of the filtered markers to m_k_B
//             (Soderkvist & Wedin 1993, SVD)
//   frame     R_WA = R_WB^ R_BA, R_BA the constant anatomical-frame error from the subject's
//             landmark errors (each landmark off by a vector of uniform direction and length in
//             [landmark_min_mm, landmark_max_mm]; the frame rebuilt from them as ISB/Visual3D do)
//   angles    q_ApAd = q_WAp* q_WAd decomposed Z, X', Y'' (rfu::JointAnglesFromQuat): the same
//             sequence and signs as angles.csv.
// With every error zero and no filter (OmcParams::Exact()) the angles are those of angles.csv to
// ~1e-12 deg. Per-subject draws (landmark errors, STA coefficients) come from the subject seed, the
// same in every trial; the marker noise from the trial seed (kOmcNoiseBlockFrames).

#include <mujoco/mujoco.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "rfu/quat.h"
#include "rfu/zero_lag_filter.h"
#include "simgen/core/omc_params.h"
#include "simgen/output/table_sink.h"

namespace simgen {

// The least-squares rigid motion taking reference points onto measured ones: (R, p) minimising
// sum_k |meas_k - (R ref_k + p)|^2 with R a proper rotation, from the cross-covariance of the
// centred points (Soderkvist & Wedin 1993; RigidFitter below says how). `ok` is false (identity
// returned) for fewer than three points, different counts, non-finite input or collinear references
// (rank < 2).
struct RigidFit {
  rfu::Mat3 R = rfu::Mat3::Identity();
  rfu::Vec3 p = rfu::Vec3::Zero();
  double rms_m = 0.0;  // RMS residual per point [m]
  bool ok = false;
};
RigidFit FitRigidMotion(std::span<const rfu::Vec3> ref, std::span<const rfu::Vec3> meas);

// FitRigidMotion against one reference for many measurements (the OMC's frames): the reference's
// centring and rank check are done once. The rotation is the orthogonal polar factor of the
// cross-covariance, by Higham's scaled Newton iteration, where the cross-covariance is well
// conditioned with a positive determinant (the polar factor is then the SVD's U V^T, to rounding);
// otherwise (planar or three markers, a reflection, no convergence) the SVD as in FitRigidMotion.
class RigidFitter {
 public:
  explicit RigidFitter(std::span<const rfu::Vec3> ref);
  // Whether the reference can be fitted (at least three finite, non-collinear points).
  bool ok() const { return ok_; }
  // As FitRigidMotion(ref, meas); `ok` false for a reference that cannot be fitted, a different
  // count or non-finite measurements.
  RigidFit Fit(std::span<const rfu::Vec3> meas) const;
  // The same fit from a nearby rotation (`near_R`, the previous frame's): Newton's method on SO(3)
  // from it (rfu::RotationFromProfile with a hint, which falls back to the solve above where it
  // does not converge to the maximum); the same rotation to rounding, in a fraction of the time.
  RigidFit Fit(std::span<const rfu::Vec3> meas, const rfu::Quat& near_R) const;

 private:
  RigidFit Solve(std::span<const rfu::Vec3> meas, const rfu::Quat* near_R) const;

  std::vector<rfu::Vec3> ref_;
  std::vector<rfu::Vec3> centred_;  // ref_ minus its mean
  rfu::Vec3 mean_ = rfu::Vec3::Zero();
  bool ok_ = false;
};

// The anatomical landmarks of each segment (names; positions in B for the nominal 1.75 m subject
// scaled by the model's leg length), from which its anatomical frame is built:
//   pelvis RASIS, LASIS, RPSIS, LPSIS: Z along LASIS->RASIS, X towards the ASISs' midpoint from
//          the PSISs' in their plane, Y = Z x X (ISB, Wu et al. 2002)
//   thigh  HJC, LE, ME: Y from the epicondyles' midpoint to the hip centre, Z towards LE in the
//          plane of Y and ME->LE, X = Y x Z (ISB)
//   shank  LC, MC, LM, MM: Y from the malleoli's midpoint to the condyles', Z towards LM likewise
//   foot   HEE, MT1, MT5: X from the heel to the metatarsal heads' midpoint, Z towards MT5 in
//          their plane, Y = Z x X
std::vector<std::string> OmcLandmarkNames(std::size_t segment);
// R_BA: the anatomical frame built from landmark positions in B (any order-matching set).
rfu::Mat3 AnatomicalFrame(std::size_t segment, const std::vector<rfu::Vec3>& landmarks_B);
// The error-free landmarks of `segment` in B for `model` (the nominal ones scaled by its leg
// length, thigh + shank, over the nominal model's 0.86 m; the thigh's and shank's along their
// actual lengths). Throws std::invalid_argument if the model lacks the shank or foot body.
std::vector<rfu::Vec3> OmcLandmarks(const mjModel* model, std::size_t segment);

// What is drawn once per subject.
struct OmcSubjectDraw {
  // Per segment: each landmark's error in B [m] (OmcLandmarkNames order).
  std::array<std::vector<rfu::Vec3>, kOmcNumSegments> landmark_error_B;
  // Per segment, per adjacent DoF (OmcAdjacentDofs order): the rigid STA's rotation [rad/rad] and
  // translation [m/rad] coefficients, and per marker the non-rigid one [m/rad].
  std::array<std::vector<rfu::Vec3>, kOmcNumSegments> sta_rotation, sta_translation;
  std::array<std::vector<std::vector<rfu::Vec3>>, kOmcNumSegments> sta_marker;  // [dof][marker]
};
// The joints (model names) whose angles drive segment s's STA, and their normative gait ranges
// (the angle at which each coefficient reaches its share of the peak) [deg].
struct OmcAdjacentDof {
  const char* joint;
  double range_deg;
};
std::vector<OmcAdjacentDof> OmcAdjacentDofs(std::size_t segment);
// Draws a subject's landmark errors and STA coefficients (streams "omc/landmarks/<segment>" and
// "omc/sta/<segment>" under subject_seed). Throws std::invalid_argument for invalid params.
OmcSubjectDraw DrawOmcSubject(const OmcParams& params, std::uint64_t subject_seed);

struct OmcTrialSpec {
  const mjModel* model = nullptr;                        // the subject's (scaled) lower-limb model
  std::filesystem::path model_file;                      // for messages
  std::function<void(double t, double* qpos)> position;  // qpos (model->nq) at time t
  double duration_s = 0.0;                  // samples at n / rate_hz for n / rate_hz <= duration_s
  std::uint64_t subject_seed = 0;           // landmark errors, STA coefficients
  std::uint64_t trial_seed = 0;             // marker noise (streams "omc/noise/<block>")
  const OmcSubjectDraw* subject = nullptr;  // a planted draw (tests); null: DrawOmcSubject
};

// The marker noise of frame i is drawn from the stream "omc/noise/<i / kOmcNoiseBlockFrames>"
// under the trial seed (a block's frames in order), so that the low-pass can have the last frame
// before the others.
inline constexpr std::size_t kOmcNoiseBlockFrames = 1024;

// One frame of a trial's OMC.
struct OmcFrame {
  double t_s = 0.0;
  std::array<double, kOmcNumAngles> angles_deg{};  // JointAngleColumns() order
  std::array<double, kOmcNumAngles> truth_deg{};   // the hinge angles at t_s
};
// What a trial's OMC gives besides its frames.
struct OmcSummary {
  std::size_t frames = 0;
  std::array<double, kOmcNumAngles> rmse_deg{};  // OMC against truth over the whole trial
  OmcSubjectDraw subject;
  // Per segment: the anatomical frame error R_BA (its angle) and the fit's largest RMS residual.
  std::array<double, kOmcNumSegments> frame_error_deg{}, max_fit_rms_mm{};
};
// Simulates the OMC of one trial, handing each frame to `row` in order as soon as it is fitted:
// the markers are low-passed in overlapping windows (rfu::ZeroLagStream), so the memory it
// needs does not grow with the trial. Throws ModelError (the model lacks a body or joint, naming
// model_file) or std::invalid_argument (params, duration, no position callback).
OmcSummary StreamOmc(const OmcParams& params, const OmcTrialSpec& spec,
                     const std::function<void(const OmcFrame&)>& row);

struct OmcTrial : OmcSummary {
  std::vector<double> t_s;
  std::vector<std::array<double, kOmcNumAngles>> angles_deg;  // JointAngleColumns() order
  std::vector<std::array<double, kOmcNumAngles>> truth_deg;   // the hinge angles at t_s
};
// StreamOmc with every frame kept (tests, short trials).
OmcTrial SimulateOmc(const OmcParams& params, const OmcTrialSpec& spec);

struct OmcTrialOutput {
  std::size_t samples = 0;
  std::array<double, kOmcNumAngles> rmse_deg{};  // against the truth, whole trial
  // For the manifest: rate_hz, samples, per segment anatomical_frame_error_deg and
  // max_fit_rms_mm, rmse_against_truth_deg per angle column.
  nlohmann::json record;
};
// StreamOmc into `<trial_dir>/omc_angles.csv` (t_s and JointAngleColumns(), [deg])
// through `tables` (CSV files or the dataset's HDF5 file).
OmcTrialOutput WriteOmcTrial(const OmcParams& params, const OmcTrialSpec& spec,
                             const std::filesystem::path& trial_dir,
                             TableOutput& tables = CsvFiles());

}  // namespace simgen
