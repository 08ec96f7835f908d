#pragma once
// Helpers shared by the RFU methods (internal to rfu/src).

#include <cmath>
#include <vector>

#include "rfu/rfu_method.h"

namespace rfu::methods {

// q or -q, whichever lies in ref's hemisphere (the same rotation).
inline Quat SameHemisphere(const Quat& q, const Quat& ref) {
  return q.coeffs().dot(ref.coeffs()) < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// One step of the causal low-pass on the rotation group: slerp(q_s, q, 1 - exp(-dt/tau)).
inline Quat LowPassStep(const Quat& q_s, const Quat& q, double dt_s, double tau_s) {
  return q_s.slerp(1.0 - std::exp(-dt_s / tau_s), SameHemisphere(q, q_s)).normalized();
}

// The low-pass over a series: out[0] = q[0], out[i] = LowPassStep(out[i-1], q[i], t[i] - t[i-1]).
inline std::vector<Quat> Smooth(const std::vector<Quat>& q, const std::vector<double>& t,
                                double tau_s) {
  std::vector<Quat> out(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (i == 0) {
      out[i] = q[i];
      continue;
    }
    const double f = 1.0 - std::exp(-(t[i] - t[i - 1]) / tau_s);
    out[i] = out[i - 1].slerp(f, SameHemisphere(q[i], out[i - 1])).normalized();
  }
  return out;
}

// The pointwise vector arcs of a sample: the shortest arc taking IMU 2's specific force (field)
// seen in E2 onto IMU 1's seen in E1. A zero, non-finite or antiparallel pair is unobservable: the
// last good arc is held (identity before the first good one). A magnetometer without a new sample
// (NaN: one sampled at a lower rate) is not unobservable, only not yet updated: its last arc is
// held without counting as degenerate; without the magnetometer (6D) the field is never read.
struct VectorArcs {
  Quat last_acc = Quat::Identity(), last_mag = Quat::Identity();  // the last observable arcs
  struct Arcs {
    Quat q_acc, q_mag;
    bool acc_ok = true;       // this sample's accelerations gave an arc
    bool degenerate = false;  // the accelerations or a new field sample gave none
  };
  Arcs Update(const PairSample& s, bool use_magnetometer) {
    ArcStatus st_acc, st_mag = ArcStatus::kOk;
    const Quat arc_acc = ShortestArc(s.q_E2S2 * s.acc2, s.q_E1S1 * s.acc1, &st_acc);
    if (st_acc == ArcStatus::kOk) last_acc = arc_acc;
    if (use_magnetometer && s.mag1_uT.allFinite() && s.mag2_uT.allFinite()) {
      const Quat arc_mag = ShortestArc(s.q_E2S2 * s.mag2_uT, s.q_E1S1 * s.mag1_uT, &st_mag);
      if (st_mag == ArcStatus::kOk) last_mag = arc_mag;
    }
    return {last_acc, last_mag, st_acc == ArcStatus::kOk,
            st_acc != ArcStatus::kOk || st_mag != ArcStatus::kOk};
  }
};

// kOk -> kDegenerate; any other status stays.
inline void MarkDegenerate(RfuStatus* status) {
  if (*status == RfuStatus::kOk) *status = RfuStatus::kDegenerate;
}

// `field` = `value` must be > 0 and finite (std::invalid_argument naming both).
void RequirePositive(const char* field, double value);
// `field` = `value` must lie in [lo, hi].
void RequireIn(const char* field, double value, double lo, double hi);

}  // namespace rfu::methods
