#pragma once
// Allan deviation of a rate signal (IEEE Std 952, overlapping estimator): the standard way to read
// white noise density (slope -1/2: sigma(tau) = N / sqrt(tau)), bias instability (flat floor) and
// rate random walk (slope +1/2: sigma(tau) = K sqrt(tau / 3)) off a static recording, simulated or
// real.

#include <vector>

namespace eval {

struct AllanPoint {
  double tau_s = 0.0;
  double adev = 0.0;  // in the signal's unit
  int clusters = 0;   // number of overlapping differences used
};

// `rate`: samples at a constant period `dt_s`. `taus_s`: averaging times (rounded to whole samples;
// those shorter than one sample or longer than a third of the record are skipped).
std::vector<AllanPoint> AllanDeviation(const std::vector<double>& rate, double dt_s,
                                       const std::vector<double>& taus_s);

// Logarithmically spaced averaging times from tau_min to tau_max, `per_decade` per decade.
std::vector<double> LogTaus(double tau_min_s, double tau_max_s, int per_decade);

// Least-squares fit of sigma^2(tau) = N^2 / tau + K^2 tau / 3 (white noise + rate random walk),
// weighted by 1/sigma^4 so that every tau counts alike in relative terms. Returns {N, K}.
struct NoiseFit {
  double white_density = 0.0;  // N [unit/sqrt(Hz)] = [unit sqrt(s)]
  double random_walk = 0.0;    // K [unit/sqrt(s)]
};
NoiseFit FitWhiteAndRandomWalk(const std::vector<AllanPoint>& points);

// Sample autocorrelation (normalised, lag 0 = 1) of a zero-mean-corrected series up to `max_lag`.
std::vector<double> Autocorrelation(const std::vector<double>& x, std::size_t max_lag);

}  // namespace eval
