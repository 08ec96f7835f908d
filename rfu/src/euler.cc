#include "rfu/euler.h"

#include <cmath>

#include "rfu/units.h"

namespace rfu {
namespace {

// Middle angles within this of +-90 deg are gimbal lock: the split between the first and third
// angle is then carried by quaternion components below ~1e-10, mostly rounding. Forcing the third
// angle to 0 there changes the rebuilt rotation by at most twice this.
constexpr double kLockAngle = 1e-10;

// Both sequences here are cyclic (ZXY, XYZ), so one closed form serves: for q = q1(a) q2(b) q3(c)
// about the sequence's first, second and third axes, with (w, v1, v2, v3) q's components along
// those axes and cb, sb = cos(b/2), sin(b/2):
//   w + v2 = (cb + sb) cos((a + c)/2),  v1 + v3 = (cb + sb) sin((a + c)/2),
//   w - v2 = (cb - sb) cos((a - c)/2),  v1 - v3 = (cb - sb) sin((a - c)/2).
// Every angle is an atan2 of these (no asin of a near-1 value): b to an ulp everywhere, and the
// angles rebuild the rotation to ~1e-15 rad even next to the lock, where a and c are
// ill-conditioned one by one.
Cardan FromComponents(double w, double v1, double v2, double v3) {
  const double sum_c = w + v2, sum_s = v1 + v3, dif_c = w - v2, dif_s = v1 - v3;
  const double p = std::sqrt(sum_c * sum_c + sum_s * sum_s);  // |cb + sb| |q|
  const double m = std::sqrt(dif_c * dif_c + dif_s * dif_s);  // |cb - sb| |q|
  const double half_sum = std::atan2(sum_s, sum_c), half_dif = std::atan2(dif_s, dif_c);
  Cardan out;
  out.a2_rad = 2.0 * std::atan2(p - m, p + m);
  if (kPi / 2.0 - std::abs(out.a2_rad) < kLockAngle) {
    // b = +90 deg: R = R1(a + c) R2(90 deg); b = -90 deg: R1(a - c) R2(-90 deg). All of it goes to
    // a1.
    out.gimbal_lock = true;
    out.a1_rad = WrapPi(2.0 * (out.a2_rad > 0.0 ? half_sum : half_dif));
    out.a3_rad = 0.0;
  } else {
    out.a1_rad = WrapPi(half_sum + half_dif);
    out.a3_rad = WrapPi(half_sum - half_dif);
  }
  return out;
}

}  // namespace

// R = Rz(a) Rx(b) Ry(c): first axis z, second x, third y.
Cardan CardanZXY(const Quat& q) { return FromComponents(q.w(), q.z(), q.x(), q.y()); }

Quat QuatFromCardanZXY(double a1_rad, double a2_rad, double a3_rad) {
  return Quat(Eigen::AngleAxisd(a1_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(a2_rad, Vec3::UnitX()) *
              Eigen::AngleAxisd(a3_rad, Vec3::UnitY()));
}

// R = Rx(a) Ry(b) Rz(c): first axis x, second y, third z.
Cardan CardanXYZ(const Quat& q) { return FromComponents(q.w(), q.x(), q.y(), q.z()); }

Quat QuatFromCardanXYZ(double a1_rad, double a2_rad, double a3_rad) {
  return Quat(Eigen::AngleAxisd(a1_rad, Vec3::UnitX()) * Eigen::AngleAxisd(a2_rad, Vec3::UnitY()) *
              Eigen::AngleAxisd(a3_rad, Vec3::UnitZ()));
}

std::string CardanSequence::Name() const {
  std::string s(3, 'X');
  for (int i = 0; i < 3; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>('X' + axes[i]);
  return s;
}

bool ParseCardanSequence(const std::string& name, CardanSequence* out) {
  if (name.size() != 3) return false;
  CardanSequence s;
  for (int i = 0; i < 3; ++i) {
    const char c = name[static_cast<std::size_t>(i)];
    if (c < 'X' || c > 'Z') return false;
    s.axes[i] = c - 'X';
  }
  if (s.axes[0] == s.axes[1] || s.axes[1] == s.axes[2] || s.axes[0] == s.axes[2]) return false;
  *out = s;
  return true;
}

const char* CardanSequenceNames() { return "XYZ, XZY, YXZ, YZX, ZXY, ZYX"; }

namespace {
// A sequence is cyclic when its second axis follows its first in X -> Y -> Z -> X.
bool Cyclic(const CardanSequence& s) { return (s.axes[1] - s.axes[0] + 3) % 3 == 1; }
Vec3 Axis(int i) { return Vec3::Unit(i); }
}  // namespace

Cardan CardanDecompose(const CardanSequence& s, const Quat& q) {
  const double v[3] = {q.x(), q.y(), q.z()};
  if (Cyclic(s)) return FromComponents(q.w(), v[s.axes[0]], v[s.axes[1]], v[s.axes[2]]);
  // (e1, -e2, e3) is a right-handed cyclic basis, and a rotation by b about e2 is one by -b about
  // -e2.
  Cardan c = FromComponents(q.w(), v[s.axes[0]], -v[s.axes[1]], v[s.axes[2]]);
  c.a2_rad = -c.a2_rad;
  return c;
}

Quat QuatFromCardan(const CardanSequence& s, double a1_rad, double a2_rad, double a3_rad) {
  return Quat(Eigen::AngleAxisd(a1_rad, Axis(s.axes[0])) *
              Eigen::AngleAxisd(a2_rad, Axis(s.axes[1])) *
              Eigen::AngleAxisd(a3_rad, Axis(s.axes[2])));
}

JointAngles JointAnglesFromQuat(Joint joint, const Quat& q_BpBd) {
  const Cardan c = CardanZXY(q_BpBd);
  JointAngles out;
  // +Z rotation is hip flexion and ankle dorsiflexion but knee extension.
  out.flexion_rad = joint == Joint::kKnee ? -c.a1_rad : c.a1_rad;
  out.adduction_rad = c.a2_rad;
  out.rotation_rad = c.a3_rad;
  out.gimbal_lock = c.gimbal_lock;
  return out;
}

Quat QuatFromJointAngles(Joint joint, const JointAngles& angles) {
  const double z = joint == Joint::kKnee ? -angles.flexion_rad : angles.flexion_rad;
  return QuatFromCardanZXY(z, angles.adduction_rad, angles.rotation_rad);
}

}  // namespace rfu
