#include "simgen/motion/sampled_motion.h"

#include <algorithm>
#include <stdexcept>

namespace simgen {

SampledMotion::SampledMotion(std::vector<double> t_s) : t_(std::move(t_s)) {
  if (t_.size() < 2) throw std::invalid_argument("SampledMotion: needs at least 2 knots");
}

std::size_t SampledMotion::AddCubic(std::vector<double> y) {
  if (y.size() != t_.size())
    throw std::invalid_argument("SampledMotion::AddCubic: size differs from the knots");
  Column s;
  s.y = std::move(y);
  const std::size_t n = t_.size();
  // Natural cubic spline: second derivatives m with m_0 = m_{n-1} = 0 (tridiagonal solve).
  s.m.assign(n, 0.0);
  std::vector<double> cp(n, 0.0), dp(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    const double a = h0, b = 2 * (h0 + h1), cc = h1;
    const double d = 6 * ((s.y[i + 1] - s.y[i]) / h1 - (s.y[i] - s.y[i - 1]) / h0);
    const double denom = b - a * cp[i - 1];
    cp[i] = cc / denom;
    dp[i] = (d - a * dp[i - 1]) / denom;
  }
  for (std::size_t i = n - 2; i >= 1 && n > 2; --i) {
    s.m[i] = dp[i] - cp[i] * s.m[i + 1];
    if (i == 1) break;
  }
  columns_.push_back(std::move(s));
  return columns_.size() - 1;
}

std::size_t SampledMotion::AddQuintic(std::vector<double> y, std::vector<double> yd,
                                      std::vector<double> ydd) {
  if (y.size() != t_.size() || yd.size() != t_.size() || ydd.size() != t_.size()) {
    throw std::invalid_argument("SampledMotion::AddQuintic: size differs from the knots");
  }
  Column s;
  s.y = std::move(y);
  s.yd = std::move(yd);
  s.ydd = std::move(ydd);
  columns_.push_back(std::move(s));
  return columns_.size() - 1;
}

SampledMotion::Where SampledMotion::Locate(double t) const {
  Where w;
  w.t = std::clamp(t, t_.front(), t_.back());
  const auto i = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), w.t) - t_.begin());
  w.i = std::clamp<std::size_t>(i, 1, t_.size() - 1);
  return w;
}

Kin1 SampledMotion::Eval(std::size_t column, const Where& w) const {
  const Column& s = columns_[column];
  const std::size_t i = w.i;
  const double t = w.t;
  const double h = t_[i] - t_[i - 1];
  Kin1 k;
  if (s.yd.empty()) {
    const double A = (t_[i] - t) / h, B = (t - t_[i - 1]) / h;
    const double y0 = s.y[i - 1], y1 = s.y[i], m0 = s.m[i - 1], m1 = s.m[i];
    k.q = A * y0 + B * y1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * h * h / 6;
    k.qd = (y1 - y0) / h + (-(3 * A * A - 1) * m0 + (3 * B * B - 1) * m1) * h / 6;
    k.qdd = A * m0 + B * m1;
    return k;
  }
  // Quintic Hermite basis on u in [0, 1]: value, slope and curvature at both ends.
  const double u = (t - t_[i - 1]) / h, u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double p0 = s.y[i - 1], v0 = s.yd[i - 1] * h, a0 = s.ydd[i - 1] * h * h;
  const double p1 = s.y[i], v1 = s.yd[i] * h, a1 = s.ydd[i] * h * h;
  const double h0 = 1 - 10 * u3 + 15 * u4 - 6 * u5, h1 = u - 6 * u3 + 8 * u4 - 3 * u5;
  const double h2 = 0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5, h3 = 10 * u3 - 15 * u4 + 6 * u5;
  const double h4 = -4 * u3 + 7 * u4 - 3 * u5, h5 = 0.5 * u3 - u4 + 0.5 * u5;
  const double d0 = -30 * u2 + 60 * u3 - 30 * u4, d1 = 1 - 18 * u2 + 32 * u3 - 15 * u4;
  const double d2 = u - 4.5 * u2 + 6 * u3 - 2.5 * u4, d3 = 30 * u2 - 60 * u3 + 30 * u4;
  const double d4 = -12 * u2 + 28 * u3 - 15 * u4, d5 = 1.5 * u2 - 4 * u3 + 2.5 * u4;
  const double e0 = -60 * u + 180 * u2 - 120 * u3, e1 = -36 * u + 96 * u2 - 60 * u3;
  const double e2 = 1 - 9 * u + 18 * u2 - 10 * u3, e3 = 60 * u - 180 * u2 + 120 * u3;
  const double e4 = -24 * u + 84 * u2 - 60 * u3, e5 = 3 * u - 12 * u2 + 10 * u3;
  k.q = h0 * p0 + h1 * v0 + h2 * a0 + h3 * p1 + h4 * v1 + h5 * a1;
  k.qd = (d0 * p0 + d1 * v0 + d2 * a0 + d3 * p1 + d4 * v1 + d5 * a1) / h;
  k.qdd = (e0 * p0 + e1 * v0 + e2 * a0 + e3 * p1 + e4 * v1 + e5 * a1) / (h * h);
  return k;
}

}  // namespace simgen
