#include "calibration.h"

#include <algorithm>
#include <cmath>

#include "rfu/rfu_methods.h"

namespace rfu::methods {
namespace {

std::vector<std::size_t> IndicesIn(const std::vector<double>& t, const Interval& iv) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= iv.t_start_s && t[i] <= iv.t_end_s) out.push_back(i);
  }
  return out;
}

}  // namespace

Quat RateWahba(const PairData& d, const Interval& iv, bool* ok) {
  std::vector<Vec3> a, b, ga, gb;
  std::vector<double> w;
  const std::vector<std::size_t> idx = IndicesIn(d.t_s, iv);
  std::vector<std::size_t> together;
  double max_rate = 0.0;
  for (const std::size_t i : idx) {
    const double n1 = d.gyr1[i].norm(), n2 = d.gyr2[i].norm();
    if (!std::isfinite(n1) || !std::isfinite(n2)) continue;
    const double lo = std::min(n1, n2), hi = std::max(n1, n2);
    if (lo >= kTogetherMinRate && lo >= kTogetherRateRatio * hi) {
      together.push_back(i);
      max_rate = std::max(max_rate, lo);
    }
  }
  for (const std::size_t i : idx) {
    const Vec3 g1 = d.q_E1S1[i] * d.acc1[i], g2 = d.q_E2S2[i] * d.acc2[i];
    if (g1.allFinite() && g2.allFinite() && g1.norm() > 1e-9 && g2.norm() > 1e-9) {
      ga.push_back(g1.normalized());
      gb.push_back(g2.normalized());
    }
  }
  if (together.size() < kTogetherMinSamples) {
    *ok = false;
    Vec3 m1 = Vec3::Zero(), m2 = Vec3::Zero();
    for (std::size_t k = 0; k < ga.size(); ++k) m1 += ga[k], m2 += gb[k];
    ArcStatus st;
    const Quat q = ShortestArc(m2, m1, &st);
    return st == ArcStatus::kOk ? q : Quat::Identity();
  }
  for (const std::size_t i : together) {
    const Vec3 r1 = d.q_E1S1[i] * d.gyr1[i], r2 = d.q_E2S2[i] * d.gyr2[i];
    a.push_back(r1.normalized());
    b.push_back(r2.normalized());
    w.push_back(std::min(r1.norm(), r2.norm()) / max_rate);
  }
  a.insert(a.end(), ga.begin(), ga.end());
  b.insert(b.end(), gb.begin(), gb.end());
  w.insert(w.end(), ga.size(), 1.0);
  return WahbaSolve(a, b, w, ok);
}

Quat SolveBuffered(std::vector<PairSample>* buffer, const Interval& iv, bool* ok) {
  PairData d;
  for (const PairSample& c : *buffer) {
    d.t_s.push_back(c.t_s);
    d.q_E1S1.push_back(c.q_E1S1);
    d.q_E2S2.push_back(c.q_E2S2);
    d.gyr1.push_back(c.gyr1);
    d.gyr2.push_back(c.gyr2);
    d.acc1.push_back(c.acc1);
    d.acc2.push_back(c.acc2);
    d.mag1_uT.push_back(c.mag1_uT);
    d.mag2_uT.push_back(c.mag2_uT);
  }
  buffer->clear();
  return RateWahba(d, iv, ok);
}

}  // namespace rfu::methods
