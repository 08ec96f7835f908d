#pragma once
// The heading terms of one vector pair (internal to rfu/src).

#include "rfu/quat.h"

namespace rfu::methods {

// Heading (about E1's vertical) that turns b onto a in the horizontal plane, weighted least
// squares: the sums over a window of each pair's terms s = (b x a)_z, c = b . a, w = |a| |b|
// (horizontal parts), computed once per sample when it enters the window; delta = atan2(S, C),
// rating in [0, 1] = hypot(S, C) / W, the resultant length of the weighted unit angle vectors.
inline void HeadingTerms(const Vec3& a, const Vec3& b, double* s, double* c, double* w) {
  const Eigen::Vector2d ah = a.head<2>(), bh = b.head<2>();
  *w = ah.norm() * bh.norm();
  *s = bh.x() * ah.y() - bh.y() * ah.x();  // (b x a)_z
  *c = bh.dot(ah);
}

}  // namespace rfu::methods
