#pragma once
// The calibration movement shared by static and linear (internal to rfu/src): the samples of one
// movement in which both segments rotate together, and the correction solved from them.

#include <vector>

#include "rfu/rfu_method.h"

namespace rfu::methods {

// static (Favre et al. 2008): while both segments rotate together their angular rates agree, and
// (a slow movement) both accelerometers measure gravity. A single-axis movement fixes only two of
// the three degrees of freedom through the rates; gravity fixes the rotation about the movement's
// axis. Directions are compared as unit vectors. Rate pairs are used only where the premise holds:
// both segments rotate (at least kTogetherMinRate) at rates of similar size (within
// kTogetherRateRatio), weighted by the smaller rate relative to the largest such (slow samples are
// noisy). A segment that stays still during the movement (the pelvis while the hip abducts) gives
// no rate pairs: the heading about gravity is then unobservable, the result is the gravity-only
// shortest arc (no rotation about the vertical) and *ok is false.
constexpr double kTogetherMinRate = 0.3;    // [rad/s]
constexpr double kTogetherRateRatio = 0.7;  // min(|w1|, |w2|) / max(|w1|, |w2|) at least this
constexpr std::size_t kTogetherMinSamples = 10;

// The correction q_E1E2 from the samples of `d` inside `iv` (Wahba on the unit-vector pairs).
Quat RateWahba(const PairData& d, const Interval& iv, bool* ok);

// A stream's buffer of one calibration movement: `s` is kept if it lies inside `iv`.
inline void AddIfInside(const PairSample& s, const Interval& iv, std::vector<PairSample>* buffer) {
  if (s.t_s >= iv.t_start_s && s.t_s <= iv.t_end_s) buffer->push_back(s);
}
// RateWahba on the buffered samples; clears the buffer.
Quat SolveBuffered(std::vector<PairSample>* buffer, const Interval& iv, bool* ok);

}  // namespace rfu::methods
