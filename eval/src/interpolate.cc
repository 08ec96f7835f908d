// Cubic Hermite interpolation (eval/score.h, InterpolateCubic): the optical reference at the IMUs'
// sample times.
#include <cmath>
#include <limits>

#include "eval/score.h"

namespace eval {

std::vector<double> InterpolateCubic(const std::vector<double>& ts, const std::vector<double>& ys,
                                     const std::vector<double>& t) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kEdge_s = 1e-9;  // a time this close outside the span counts as its end
  std::vector<double> out(t.size(), kNaN);
  const std::size_t n = ts.size();
  if (n < 2 || ys.size() != n) return out;
  for (std::size_t i = 1; i < n; ++i) {
    if (!(ts[i] > ts[i - 1])) return out;
  }
  // Catmull-Rom slope at sample i: the centred difference, one-sided at the ends.
  auto slope = [&](std::size_t i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    return (ys[b] - ys[a]) / (ts[b] - ts[a]);
  };
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double x = t[k];
    if (!(x >= ts.front() - kEdge_s && x <= ts.back() + kEdge_s)) continue;
    // The interval [ts[i], ts[i + 1]] holding x.
    const auto it = std::upper_bound(ts.begin(), ts.end(), x);
    std::size_t i = it == ts.begin() ? 0 : static_cast<std::size_t>(it - ts.begin()) - 1;
    i = std::min(i, n - 2);
    const double h = ts[i + 1] - ts[i];
    const double u = std::clamp((x - ts[i]) / h, 0.0, 1.0);
    const double u2 = u * u, u3 = u2 * u;
    out[k] = (2 * u3 - 3 * u2 + 1) * ys[i] + (u3 - 2 * u2 + u) * h * slope(i) +
             (-2 * u3 + 3 * u2) * ys[i + 1] + (u3 - u2) * h * slope(i + 1);
  }
  return out;
}

}  // namespace eval
