#pragma once
// Reference frame unification (RFU): estimate the correction q_E1E2(t) between the reference frames
// of two IMUs' own orientation estimates (docs/conventions.md: q_S1S2 = q_E1S1* q_E1E2 q_E2S2;
// identity = no correction). The public entry points over the registry of methods
// (rfu/rfu_method.h: the interface and the registry; rfu/methods/<name>.h: one class per method
// with its Params and State; docs/rfu.md): none, static (Favre et al. 2008), linear (Brennan et al.
// 2011), joint_axis (after Vitali et al. 2017), gravity (after Fasel et al. 2017), fixed_fusion
// (after Seel & Ruppin 2017), heading (Laidig, Schauer, Seel 2017), yi2021 (Yi et al. 2021, as
// restated in docs/rfu.md) and yi2021_jc (beyond the paper: yi2021 on joint-centre accelerations).
//
// gravity (by default, as Fasel et al. 2017) and yi2021_jc compare the two sensors' specific forces
// moved to the joint centre (rfu/joint_center.h: a + dw x r + w x (w x r), r from PairData or
// estimated from the pair's data, dw by the 5-point derivative): the one vector both segments
// share. Their batch form is therefore not causal (the centre from the whole series, dw two
// samples ahead); their streaming form takes accelerations already at the centre.
//
// Batch API: a whole series in, q_E1E2 at every sample out. For a causal method
// (RfuMethodInfo::causal) the batch is its stream run over the series (after AtJointCentre where
// it uses the joint centre); static and linear (which use the calibration phases) and joint_axis
// (which interpolates between the samples where the hinge holds) have a batch of their own.
// Degenerate inputs give a defined result and a status, never NaN.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rfu/joint_center.h"
#include "rfu/quat.h"
#include "rfu/rfu_method.h"
#include "rfu/rfu_params.h"

namespace rfu {

// Streaming (sample-by-sample, real-time) form: the registry's method by name. none, gravity,
// fixed_fusion, heading and yi2021 are causal and give exactly the batch result. The others are
// their causal versions: static is identity until the first calibration movement has ended, then
// that constant; linear is static until the last calibration movement has ended, then that one's
// constant (the interpolation needs the future); joint_axis holds the last valid arc instead of
// interpolating across gaps. Throws std::invalid_argument for invalid params or an unknown method.
class RfuStream {
 public:
  RfuStream(std::string method, const Vec3& j1_S1, const Vec3& j2_S2, RfuParams params = {},
            std::vector<Interval> together = {});
  // q_E1E2 for this sample; NaN magnetometer readings: no new field sample.
  Quat Update(const PairSample& s) { return method_->Update(s); }
  RfuStatus status() const { return method_->status(); }
  // yi2021: the fusion weight in effect; NaN for the methods without one.
  double weight() const { return method_->weight(); }

 private:
  std::unique_ptr<RfuMethod> method_;
};

// The registry's names, in the order methods are run.
std::vector<std::string> RfuMethodNames();

// Whether `method` compares joint-centre accelerations with these parameters (gravity unless
// gravity.acc_source is "raw"; yi2021_jc); false for an unknown name.
bool UsesJointCentre(std::string_view method, const RfuParams& params);

// The pair's joint centre by rfu::FitJointCenter on its whole series (the sample period: the
// mean step of t_s; fewer than 3 samples: status kTooFewSamples).
JointCenterResult PairJointCenter(const PairData& data);

// The pair with both accelerations moved to the joint centre (PairData's r1_S1, r2_S2, else
// estimated from its data with rfu::FitJointCenter; where that finds no centre, the raw
// accelerations are kept). The sample period is the mean step of t_s.
PairData AtJointCentre(const PairData& data);
// Those two accelerations alone (as AtJointCentre's acc1, acc2), for a method that reads the rest
// of the pair where it is.
void JointCentreAccelerations(const PairData& data, std::vector<Vec3>* acc1,
                              std::vector<Vec3>* acc2);
// The registry's method on the whole series: its batch, or its stream run over the series (after
// AtJointCentre where it uses the joint centre). Throws std::invalid_argument for an unknown method
// (naming it and the known ones), invalid data or invalid params.
RfuResult EstimateCorrection(std::string_view method, const PairData& data,
                             const RfuParams& params = {});

// The rotation q (a = q b) minimising sum w |a_i - q b_i|^2 (Wahba's problem, SVD). `rank_ok` is
// false when the vector pairs do not span two directions (the rotation is then not unique; the
// result is the SVD's choice).
Quat WahbaSolve(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                const std::vector<double>& w, bool* rank_ok);
// The same for the attitude profile matrix B = sum w a b^T (the proper rotation maximising
// tr(q^T B); a zero or non-finite B gives identity); WahbaSolve builds B and calls it, the
// windowed methods keep B themselves (multi_vector). Where det B > 1e-6 |B|_F^3 (B far from
// singular, and proper) the rotation is B's orthogonal polar factor, by Newton's iteration
// (Higham 1986), about 3x faster than the SVD and within 4e-15 of it; near rank 2 (a windowed
// profile's usual case, det B of either sign) the same iteration on B + cof(B) / |B|_F, which has
// B's singular vectors and the SVD's proper rotation as its polar factor, checked for optimality
// where det B < 0 (rfu_methods.cc); otherwise the SVD.
// Which way a profile was solved (for tests and profiles: the fast paths must be the ones taken).
enum class ProfileSolve { kPolar, kCofactor, kSvd, kHinted };
Quat RotationFromProfile(const Mat3& B, bool* rank_ok = nullptr, ProfileSolve* how = nullptr);
// The same rotation from a nearby one (`hint`, e.g. the previous sample's estimate): Newton's
// method on SO(3) from it, accepted where it converges to the maximum (its gradient zero and
// Hessian positive definite), else the above; the same rotation to rounding, in a fraction of the
// time.
Quat RotationFromProfile(const Mat3& B, const Quat& hint, ProfileSolve* how = nullptr);

// normalize(lambda q_mag + (1 - lambda) q_acc) after putting q_mag in q_acc's hemisphere (Eq. 8,
// restated).
Quat FuseCorrections(const Quat& q_acc, const Quat& q_mag, double lambda);

// The ideal correction of simulation: q_E1E2 = q_E1S1 q_WS1* q_WS2 q_E2S2* (docs/conventions.md).
Quat IdealCorrection(const Quat& q_E1S1, const Quat& q_WS1, const Quat& q_WS2, const Quat& q_E2S2);

}  // namespace rfu
