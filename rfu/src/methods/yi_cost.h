#pragma once
// yi2021's cost (internal to rfu/src): the joint axes' disagreement under the fused correction.

#include <vector>

#include "rfu/quat.h"

namespace rfu::methods {

// Residual j1_E1 - q_corr(lambda) j2_E2 with q_corr = normalize(lambda q_mag + (1 - lambda) q_acc)
// (q_mag already in q_acc's hemisphere).
struct YiCost {
  YiCost(const Quat& q_acc, const Quat& q_mag, const Vec3& axis1_E1, const Vec3& axis2_E2)
      : qa(q_acc), qm(q_mag), a1(axis1_E1), a2(axis2_E2) {}
  template <typename T>
  bool operator()(const T* const lambda, T* r) const {
    const T l = lambda[0];
    const T w = l * T(qm.w()) + (T(1) - l) * T(qa.w());
    const T x = l * T(qm.x()) + (T(1) - l) * T(qa.x());
    const T y = l * T(qm.y()) + (T(1) - l) * T(qa.y());
    const T z = l * T(qm.z()) + (T(1) - l) * T(qa.z());
    const T n = sqrt(w * w + x * x + y * y + z * z);
    const T qw = w / n, qx = x / n, qy = y / n, qz = z / n;
    // v' = q v q*: v + 2 qw (u x v) + 2 u x (u x v)
    const T v[3] = {T(a2.x()), T(a2.y()), T(a2.z())};
    const T c1[3] = {qy * v[2] - qz * v[1], qz * v[0] - qx * v[2], qx * v[1] - qy * v[0]};
    const T c2[3] = {qy * c1[2] - qz * c1[1], qz * c1[0] - qx * c1[2], qx * c1[1] - qy * c1[0]};
    for (int k = 0; k < 3; ++k) r[k] = T(a1[k]) - (v[k] + T(2) * qw * c1[k] + T(2) * c2[k]);
    return true;
  }
  Quat qa, qm;
  Vec3 a1, a2;
};

// Every sample of the yi2021 window as one cost: residuals 3k..3k+2 are sample k's YiCost.
struct YiWindowCost {
  std::vector<YiCost> terms;
  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    for (std::size_t k = 0; k < terms.size(); ++k) terms[k](params[0], r + 3 * k);
    return true;
  }
};

}  // namespace rfu::methods
