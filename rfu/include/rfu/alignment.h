#pragma once
// Sensor-to-segment alignment by functional calibration (Palermo et al. 2014; docs/rfu.md), and
// joint angles from two orientation estimates, two alignments and a reference-frame correction.
//
// Segment frames are ISB (X anterior, Y superior, Z to the right). From a static upright posture
// the segment's Y in the sensor frame is the direction of the mean specific force; from a
// functional flexion/extension the segment's Z is the principal direction of the angular rate (its
// sign from a hint, e.g. a nominal mounting); X = Y x Z, then Z = X x Y. The result is q_SB (the
// segment in the sensor frame).

#include <vector>

#include "rfu/euler.h"
#include "rfu/quat.h"

namespace rfu {

enum class AlignmentStatus {
  kOk,
  kNoStatic,    // no or zero static samples: identity returned
  kNoMotion,    // the functional movement has (almost) no rotation: identity returned
  kDegenerate,  // the gravity and rotation directions are (nearly) parallel: identity returned
};

struct AlignmentResult {
  Quat q_SB = Quat::Identity();
  AlignmentStatus status = AlignmentStatus::kNoStatic;
  double axis_share =
      0.0;  // fraction of the rate energy along the principal axis (1 = a pure rotation)
  double y_z_angle_rad =
      0.0;  // angle between the gravity and rotation directions before orthogonalising
};

// `min_rms_rate_rad_s`: below this RMS rate the functional movement did not rotate the segment
// (kNoMotion; a gyro bias would otherwise pass for the rotation axis).
AlignmentResult AlignSegment(const std::vector<Vec3>& acc_static_S,
                             const std::vector<Vec3>& gyr_functional_S, const Vec3& z_hint_S,
                             double min_rms_rate_rad_s = 0.2);

// Streaming form: feed the static posture's accelerations and the functional movement's rates as
// they arrive; Result() equals AlignSegment on everything fed so far.
class AlignmentAccumulator {
 public:
  void AddStatic(const Vec3& acc_S) { acc_.push_back(acc_S); }
  void AddFunctional(const Vec3& gyr_S) { gyr_.push_back(gyr_S); }
  AlignmentResult Result(const Vec3& z_hint_S, double min_rms_rate_rad_s = 0.2) const {
    return AlignSegment(acc_, gyr_, z_hint_S, min_rms_rate_rad_s);
  }

 private:
  std::vector<Vec3> acc_, gyr_;
};

// q_BpBd = (q_EpSp q_SpBp)* q_EpEd (q_EdSd q_SdBd), decomposed with the ISB conventions of `joint`.
// q_EpEd is the reference frame correction q_E1E2 of the pair (identity: no unification).
JointAngles JointAnglesFromEstimates(Joint joint, const Quat& q_EpSp, const Quat& q_SpBp,
                                     const Quat& q_EpEd, const Quat& q_EdSd, const Quat& q_SdBd);

}  // namespace rfu
