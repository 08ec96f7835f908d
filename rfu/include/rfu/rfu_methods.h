#pragma once
// Reference frame unification (RFU): estimate the correction q_E1E2(t) between the reference frames
// of two IMUs' own orientation estimates (docs/conventions.md: q_S1S2 = q_E1S1* q_E1E2 q_E2S2;
// identity = no correction). Methods (docs/rfu.md): none, static (Favre et al. 2008), linear
// (Brennan et al. 2011), joint_axis (after Vitali et al. 2017), gravity (after Fasel et al. 2017),
// fixed_fusion (after Seel & Ruppin 2017), heading (Laidig, Schauer, Seel 2017), yi2021 (Yi et al.
// 2021, as restated in docs/rfu.md) and yi2021_jc (beyond the paper: yi2021 on joint-centre
// accelerations).
//
// gravity (by default, as Fasel et al. 2017) and yi2021_jc compare the two sensors' specific forces
// moved to the joint centre (rfu/joint_center.h: a + dw x r + w x (w x r), r from PairData or
// estimated from the pair's data, dw by the 5-point derivative): the one vector both segments
// share. Their batch form is therefore not causal (the centre from the whole series, dw two
// samples ahead); their streaming form takes accelerations already at the centre.
//
// Batch API: a whole series in, q_E1E2 at every sample out. Every method is causal except static
// and linear (which use the calibration phases) and joint_axis (which interpolates between the
// samples where the hinge holds). Degenerate inputs give a defined result and a status, never NaN.

#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rfu/joint_center.h"
#include "rfu/quat.h"

namespace rfu {

struct Interval {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
};

// One proximal (1) / distal (2) pair, sampled together.
struct PairData {
  std::vector<double> t_s;
  std::vector<Quat> q_E1S1, q_E2S2;    // orientation estimates
  std::vector<Vec3> gyr1, gyr2;        // [rad/s], sensor frames
  std::vector<Vec3> acc1, acc2;        // [m/s^2]
  std::vector<Vec3> mag1_uT, mag2_uT;  // [uT]
  Vec3 j1_S1 = Vec3::UnitZ(),
       j2_S2 = Vec3::UnitZ();  // joint axis in each sensor (rfu::IdentifyJointAxis)
  // Calibration movements in which both segments rotate together (e.g. hip ab/adduction with the
  // knee locked), in time order: the first is "before", the last "after" the trial.
  std::vector<Interval> together;
  // The joint centre relative to each sensor, in S1 and S2 [m] (rfu::EstimateJointCenter), for the
  // methods on joint-centre accelerations; unset: estimated from this pair's data.
  std::optional<Vec3> r1_S1, r2_S2;
  void Validate() const;  // throws std::invalid_argument naming the field whose length differs
};

struct RfuParams {
  double smoothing_time_s = 1.0;  // gravity, joint_axis: low-pass of the pointwise correction [s]
  double fixed_weight = 0.5;      // fixed_fusion: weight of q_mag (1 - weight on q_acc) [-]
  double joint_axis_min_rate_rad_s =
      0.5;  // joint_axis: the hinge "holds" where |gyr2.j2 - gyr1.j1| exceeds this [rad/s]
  double heading_window_s = 4.0;  // heading: window of the least-squares heading offset [s]
  double heading_time_constant_s =
      4.0;                // heading: filter of the windowed estimates, scaled by their rating [s]
  int yi_window = 200;    // yi2021: N, samples of the cost window
  int yi_interval = 100;  // yi2021: I_n, samples between refits
  double yi_initial_weight = 0.5;  // yi2021: the fusion weight before the first fit
  double yi_smoothing_time_s =
      0.0;  // yi2021 (beyond the paper): low-pass of q_corr [s]; 0 = pointwise, as published
  // false for 6D orientations (a filter run without the magnetometer, "<filter>_6d"): the field is
  // never read; fixed_fusion and yi2021 then use gravity alone (q_acc) and report kNoMagnetometer.
  // Set by the estimation pipeline from the filter's name (eval/estimate.h).
  bool use_magnetometer = true;
  // gravity: "joint_centre" (Fasel et al. 2017: both specific forces moved to the joint centre) or
  // "raw" (the sensors' own, as rfulab did before December 2026).
  std::string gravity_acc_source = "joint_centre";
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

enum class RfuStatus {
  kOk,
  kNoCalibration,   // static/linear: no calibration movement: identity
  kOneCalibration,  // linear: only one calibration movement: constant (static) correction
  kDegenerate,  // some windows/samples were unobservable (parallel or zero vectors, vertical axis):
                // held
  kNoMagnetometer,  // fixed_fusion, yi2021 without the field (RfuParams::use_magnetometer false):
                    // gravity alone
};

struct RfuResult {
  std::vector<Quat> q_E1E2;
  RfuStatus status = RfuStatus::kOk;
  std::vector<double>
      weight;  // yi2021: the fusion weight lambda in effect at each sample (else empty)
};

// One sample of a pair, for the streaming form.
struct PairSample {
  double t_s = 0.0;
  Quat q_E1S1 = Quat::Identity(), q_E2S2 = Quat::Identity();
  Vec3 gyr1 = Vec3::Zero(), gyr2 = Vec3::Zero(), acc1 = Vec3::Zero(), acc2 = Vec3::Zero();
  Vec3 mag1_uT = Vec3::Zero(), mag2_uT = Vec3::Zero();
};

// Streaming (sample-by-sample, real-time) form. none, gravity, fixed_fusion, heading and yi2021 are
// causal and give exactly the batch result (the batch runs this class). The others are their causal
// versions: static is identity until the first calibration movement has ended, then that constant;
// linear is static until the last calibration movement has ended, then that one's constant (the
// interpolation needs the future); joint_axis holds the last valid arc instead of interpolating
// across gaps.
class RfuStream {
 public:
  RfuStream(std::string method, const Vec3& j1_S1, const Vec3& j2_S2, RfuParams params = {},
            std::vector<Interval> together = {});
  Quat Update(const PairSample&
                  s);  // q_E1E2 for this sample; NaN magnetometer readings: no new field sample
  RfuStatus status() const { return status_; }
  double weight() const {
    return lambda_;
  }  // yi2021: the fusion weight in effect (else the initial weight)

 private:
  struct Buffered {
    double t;
    Quat q_acc, q_mag;
    Vec3 a1, a2;
    double heading_s = 0.0, heading_c = 0.0,
           heading_w = 0.0;  // heading: this sample's HeadingTerms
  };
  void MarkDegenerate() {
    if (status_ == RfuStatus::kOk) status_ = RfuStatus::kDegenerate;
  }
  std::string method_;
  bool yi_ = false;  // yi2021 or yi2021_jc (the same algorithm; the data differ)
  Vec3 j1_, j2_;
  RfuParams p_;
  std::vector<Interval> together_;
  RfuStatus status_ = RfuStatus::kOk;
  bool first_ = true;
  double t_prev_ = 0.0;
  Quat q_ = Quat::Identity();
  std::deque<Buffered> window_;  // heading, yi2021 (a deque: the oldest leaves in O(1))
  std::size_t count_ = 0;        // yi2021: samples seen
  double lambda_ = 0.5;
  double delta_f_ = 0.0;
  bool have_delta_ = false;
  std::vector<PairSample> calib_;  // static, linear: samples of the current calibration movement
  std::size_t next_interval_ = 0;
  Quat last_acc_ = Quat::Identity(), last_mag_ = Quat::Identity();  // the last observable arcs
};

std::vector<std::string> RfuMethodNames();

// Whether `method` compares joint-centre accelerations with these parameters (gravity unless
// gravity_acc_source is "raw"; yi2021_jc).
bool UsesJointCentre(std::string_view method, const RfuParams& params);

// The pair's joint centre by rfu::EstimateJointCenter on its whole series (the sample period: the
// mean step of t_s; fewer than 3 samples: status kTooFewSamples).
JointCenterResult PairJointCenter(const PairData& data);

// The pair with both accelerations moved to the joint centre (PairData's r1_S1, r2_S2, else
// estimated from its data with rfu::EstimateJointCenter; where that finds no centre, the raw
// accelerations are kept). The sample period is the mean step of t_s.
PairData AtJointCentre(const PairData& data);
// Throws std::invalid_argument for an unknown method (naming it and the known ones) or invalid
// data.
RfuResult EstimateCorrection(std::string_view method, const PairData& data,
                             const RfuParams& params = {});

// The rotation q (a = q b) minimising sum w |a_i - q b_i|^2 (Wahba's problem, SVD). `rank_ok` is
// false when the vector pairs do not span two directions (the rotation is then not unique; the
// result is the SVD's choice).
Quat WahbaSolve(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                const std::vector<double>& w, bool* rank_ok);

// normalize(lambda q_mag + (1 - lambda) q_acc) after putting q_mag in q_acc's hemisphere (Eq. 8,
// restated).
Quat FuseCorrections(const Quat& q_acc, const Quat& q_mag, double lambda);

// The ideal correction of simulation: q_E1E2 = q_E1S1 q_WS1* q_WS2 q_E2S2* (docs/conventions.md).
Quat IdealCorrection(const Quat& q_E1S1, const Quat& q_WS1, const Quat& q_WS2, const Quat& q_E2S2);

}  // namespace rfu
