#include "eval/allan.h"

#include <Eigen/Dense>
#include <cmath>

namespace eval {

std::vector<AllanPoint> AllanDeviation(const std::vector<double>& rate, double dt_s,
                                       const std::vector<double>& taus_s) {
  const std::size_t n = rate.size();
  // theta[k] = integral of the rate up to sample k (theta[0] = 0).
  std::vector<double> theta(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) theta[k + 1] = theta[k] + rate[k] * dt_s;
  std::vector<AllanPoint> out;
  std::size_t last_m = 0;
  for (const double tau : taus_s) {
    const auto m = static_cast<std::size_t>(std::llround(tau / dt_s));
    if (m < 1 || 3 * m > n || m == last_m) continue;
    last_m = m;
    const double tau_m = static_cast<double>(m) * dt_s;
    const std::size_t count = n + 1 - 2 * m;
    double sum = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
      sum += d * d;
    }
    const double avar = sum / (2.0 * tau_m * tau_m * static_cast<double>(count));
    out.push_back({tau_m, std::sqrt(avar), static_cast<int>(count)});
  }
  return out;
}

std::vector<double> LogTaus(double tau_min_s, double tau_max_s, int per_decade) {
  std::vector<double> out;
  const double step = 1.0 / per_decade;
  for (double e = std::log10(tau_min_s); e <= std::log10(tau_max_s) + 1e-12; e += step)
    out.push_back(std::pow(10.0, e));
  return out;
}

NoiseFit FitWhiteAndRandomWalk(const std::vector<AllanPoint>& points) {
  // sigma^2 = a / tau + b tau, a = N^2, b = K^2 / 3; weighted rows divided by sigma^2.
  Eigen::MatrixXd A(static_cast<Eigen::Index>(points.size()), 2);
  Eigen::VectorXd y(static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double s2 = points[i].adev * points[i].adev;
    const auto r = static_cast<Eigen::Index>(i);
    A(r, 0) = 1.0 / points[i].tau_s / s2;
    A(r, 1) = points[i].tau_s / s2;
    y(r) = 1.0;
  }
  const Eigen::Vector2d ab = A.colPivHouseholderQr().solve(y);
  return {std::sqrt(std::max(0.0, ab(0))), std::sqrt(std::max(0.0, 3.0 * ab(1)))};
}

std::vector<double> Autocorrelation(const std::vector<double>& x, std::size_t max_lag) {
  const std::size_t n = x.size();
  double mean = 0.0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0.0;
  for (const double v : x) c0 += (v - mean) * (v - mean);
  std::vector<double> out;
  for (std::size_t lag = 0; lag <= max_lag && lag < n; ++lag) {
    double c = 0.0;
    for (std::size_t k = 0; k + lag < n; ++k) c += (x[k] - mean) * (x[k + lag] - mean);
    out.push_back(c0 > 0.0 ? c / c0 : 0.0);
  }
  return out;
}

}  // namespace eval
