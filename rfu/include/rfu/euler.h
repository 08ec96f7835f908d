#pragma once
// Euler/Cardan decompositions (docs/conventions.md).
//
// All sequences here are *intrinsic* (rotating axes): "ZXY" means first about Z, then about the new
// X', then about the new Y''; the rotation matrix is R = Rz(a1) * Rx(a2) * Ry(a3). The same matrix
// read as extrinsic rotations is Y, then X, then Z about fixed axes.
//
// - ZXY: ISB joint angles (Wu et al. 2002; Grood & Suntay 1983), see JointAnglesFromQuat.
// - XYZ: the gimbal deviation analysis of Yi et al. 2021, Section 3.3.2 (alpha, beta, gamma about
// X, Y', Z'').
//
// At gimbal lock (middle angle within 1e-10 rad of +-90 deg) the split between the first and third
// angle is not unique (lost to rounding); the decomposition then puts everything into the first
// angle (a1 + a3 at +90 deg, a1 - a3 at -90 deg), sets the third to 0 and sets `gimbal_lock`.
// Everywhere, next to the lock included, the angles rebuild the rotation to ~1e-15 rad and the
// middle angle is exact to an ulp (atan2 of the quaternion's components, no asin); 1e-7 rad from
// the lock the first and third angles are still recovered to ~1e-9 rad.

#include <string>

#include "rfu/quat.h"

namespace rfu {

struct Cardan {
  double a1_rad = 0.0;  // about the first axis
  double a2_rad = 0.0;  // about the second (floating) axis, in [-pi/2, pi/2]
  double a3_rad = 0.0;  // about the third axis
  bool gimbal_lock = false;
};

// R = Rz(a1) Rx(a2) Ry(a3).
Cardan CardanZXY(const Quat& q);
Quat QuatFromCardanZXY(double a1_rad, double a2_rad, double a3_rad);

// R = Rx(a1) Ry(a2) Rz(a3).
Cardan CardanXYZ(const Quat& q);
Quat QuatFromCardanXYZ(double a1_rad, double a2_rad, double a3_rad);

// Any of the six Tait-Bryan (Cardan) sequences, intrinsic, named by its axes in order ("ZXY": R =
// Rz Rx Ry). Cyclic sequences (XYZ, YZX, ZXY) and the others (XZY, YXZ, ZYX) share the closed form
// of CardanZXY; the latter through the axis reflection that makes them cyclic. Same accuracy and
// gimbal-lock rule as above.
struct CardanSequence {
  int axes[3] = {2, 0, 1};   // 0 = X, 1 = Y, 2 = Z; all different
  std::string Name() const;  // e.g. "ZXY"
};
// The sequence named `name` ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"; upper case); false if it is
// not one.
bool ParseCardanSequence(const std::string& name, CardanSequence* out);
// The six names, for messages.
const char* CardanSequenceNames();
// R = R_axes[0](a1) R_axes[1](a2) R_axes[2](a3).
Cardan CardanDecompose(const CardanSequence& sequence, const Quat& q);
Quat QuatFromCardan(const CardanSequence& sequence, double a1_rad, double a2_rad, double a3_rad);

// Which joint of the right leg (segment frames: X anterior, Y superior, Z right/lateral).
enum class Joint { kHip, kKnee, kAnkle };

// Clinical joint angles in radians, with the reported signs of docs/conventions.md:
// hip flexion +, knee flexion +, ankle dorsiflexion +, adduction (ankle: inversion) +, internal
// rotation +.
struct JointAngles {
  double flexion_rad = 0.0;
  double adduction_rad = 0.0;
  double rotation_rad = 0.0;
  bool gimbal_lock = false;
};

// q_BpBd: orientation of the distal segment in the proximal one, decomposed Z, X', Y''.
// The knee's flexion is the negated Z angle; every other angle is reported as decomposed.
JointAngles JointAnglesFromQuat(Joint joint, const Quat& q_BpBd);
// The inverse: the q_BpBd that has these clinical angles.
Quat QuatFromJointAngles(Joint joint, const JointAngles& angles);

}  // namespace rfu
