#include "rfu/zero_lag_filter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rfu {

namespace {

constexpr double kPi = std::numbers::pi;

struct Biquad {
  double b0, b1, b2, a1, a2;
};

// The per-pass cutoff (as tan(pi f / fs)) that makes `passes` forward-backward runs -3 dB at
// cutoff_hz: (1 + (W / W_p)^4)^-passes = 1/sqrt(2).
double PassOmega(double rate_hz, double cutoff_hz, int passes) {
  const double w = std::tan(kPi * cutoff_hz / rate_hz);
  return w / std::pow(std::pow(2.0, 1.0 / (2.0 * passes)) - 1.0, 0.25);
}

void CheckFilter(double rate_hz, double cutoff_hz, int passes, int reflected) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || !(cutoff_hz > 0.0) ||
      !(cutoff_hz < rate_hz / 2.0)) {
    throw std::invalid_argument("low-pass cutoff " + std::to_string(cutoff_hz) + " Hz at " +
                                std::to_string(rate_hz) + " Hz: must be in (0, rate / 2)");
  }
  if (passes < 1)
    throw std::invalid_argument("passes = " + std::to_string(passes) + ": must be >= 1");
  if (reflected < 0)
    throw std::invalid_argument("reflected = " + std::to_string(reflected) + ": must be >= 0");
}

// The 2nd-order section of one run (bilinear transform at the per-pass cutoff).
Biquad Section(double rate_hz, double cutoff_hz, int passes) {
  const double K = PassOmega(rate_hz, cutoff_hz, passes);
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * K + K * K);
  return {K * K * norm, 2.0 * K * K * norm, K * K * norm, 2.0 * (K * K - 1.0) * norm,
          (1.0 - std::numbers::sqrt2 * K + K * K) * norm};
}

// One run of the biquad over x in place (direct form I, zero initial state).
void RunBiquad(const Biquad& f, std::vector<double>* x) {
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  for (double& v : *x) {
    const double y = f.b0 * v + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1;
    x1 = v;
    y2 = y1;
    y1 = y;
    v = y;
  }
}

// `passes` forward-backward runs over y in place.
void RunPasses(const Biquad& f, int passes, std::vector<double>* y) {
  for (int p = 0; p < passes; ++p) {
    RunBiquad(f, y);
    std::reverse(y->begin(), y->end());
    RunBiquad(f, y);
    std::reverse(y->begin(), y->end());
  }
}

// The largest pole magnitude of the section (z^2 + a1 z + a2): how fast its transients decay.
double PoleRadius(const Biquad& f) {
  const double disc = f.a1 * f.a1 - 4.0 * f.a2;
  if (disc < 0.0) return std::sqrt(f.a2);
  const double s = std::sqrt(disc);
  return std::max(std::abs(-f.a1 + s), std::abs(-f.a1 - s)) / 2.0;
}

}  // namespace

double ZeroLagButterworthGain(double f_hz, double rate_hz, double cutoff_hz, int passes) {
  CheckFilter(rate_hz, cutoff_hz, passes, 0);
  const double r = std::tan(kPi * f_hz / rate_hz) / PassOmega(rate_hz, cutoff_hz, passes);
  return std::pow(1.0 + r * r * r * r, -passes);
}

void ZeroLagButterworth(std::vector<double>* x, double rate_hz, double cutoff_hz, int passes,
                        int reflected) {
  CheckFilter(rate_hz, cutoff_hz, passes, reflected);
  const std::size_t n = x->size();
  if (n < 2) return;
  const Biquad f = Section(rate_hz, cutoff_hz, passes);
  // The line through the end samples out; what is left is zero at both ends and is reflected
  // oddly about them.
  const double x0 = x->front(), slope = (x->back() - x0) / static_cast<double>(n - 1);
  const std::size_t r = std::min(static_cast<std::size_t>(reflected), n - 1);
  std::vector<double> y(n + 2 * r);
  auto line = [&](std::size_t i) { return x0 + slope * static_cast<double>(i); };
  for (std::size_t i = 0; i < n; ++i) y[r + i] = (*x)[i] - line(i);
  for (std::size_t k = 1; k <= r; ++k) {
    y[r - k] = -y[r + k];
    y[r + n - 1 + k] = -y[r + n - 1 - k];
  }
  RunPasses(f, passes, &y);
  for (std::size_t i = 0; i < n; ++i) (*x)[i] = y[r + i] + line(i);
}

ZeroLagStream::ZeroLagStream(std::size_t channels, std::size_t n, std::vector<double> last,
                             double rate_hz, double cutoff_hz, int passes, int reflected)
    : channels_(channels), n_(n), last_(std::move(last)), passes_(passes) {
  CheckFilter(rate_hz, cutoff_hz, passes, reflected);
  if (last_.size() != channels_) {
    throw std::invalid_argument("ZeroLagStream: " + std::to_string(last_.size()) +
                                " last samples for " + std::to_string(channels_) + " channels");
  }
  const Biquad f = Section(rate_hz, cutoff_hz, passes);
  b0_ = f.b0, b1_ = f.b1, b2_ = f.b2, a1_ = f.a1, a2_ = f.a2;
  reflected_ = n_ < 2 ? 0 : std::min(static_cast<std::size_t>(reflected), n_ - 1);
  // Transients decay as rho^d (times a polynomial in d for the runs in series): 1e-50 is far
  // below a double's rounding of the filtered values for any d the polynomial could matter at.
  const double rho = PoleRadius(f);
  const double decay = rho > 0.0 && rho < 1.0 ? std::ceil(std::log(1e-50) / std::log(rho)) : 1e9;
  const double margin = std::min(decay + 64.0 + static_cast<double>(reflected_),
                                 static_cast<double>(std::max<std::size_t>(n_, 1)));
  margin_ = static_cast<std::size_t>(margin);
  block_ = std::max<std::size_t>(4 * margin_, 1024);
}

void ZeroLagStream::Push(const double* frame) {
  if (pushed_ >= n_)
    throw std::logic_error("ZeroLagStream: frame " + std::to_string(pushed_ + 1) + " of " +
                           std::to_string(n_));
  if (pushed_ == 0) first_.assign(frame, frame + channels_);
  if (pushed_ + 1 == n_ && !std::equal(frame, frame + channels_, last_.begin())) {
    throw std::logic_error("ZeroLagStream: the last frame is not the `last` it was given");
  }
  in_.insert(in_.end(), frame, frame + channels_);
  ++pushed_;
  while (done_ < n_ && pushed_ >= std::min(n_, done_ + block_ + margin_)) FilterBlock();
}

bool ZeroLagStream::Pop(double* frame) {
  if (popped_ >= done_) return false;
  const double* src = out_.data() + (popped_ - out_base_) * channels_;
  std::copy(src, src + channels_, frame);
  ++popped_;
  return true;
}

void ZeroLagStream::FilterBlock() {
  // What was handed out leaves the output buffer.
  out_.erase(out_.begin(),
             out_.begin() + static_cast<std::ptrdiff_t>((popped_ - out_base_) * channels_));
  out_base_ = popped_;
  const std::size_t a = done_, b = std::min(n_, done_ + block_);
  const std::size_t old = out_.size();
  out_.resize(old + (b - a) * channels_);
  double* out = out_.data() + old;
  auto x = [&](std::size_t i, std::size_t c) { return in_[(i - in_base_) * channels_ + c]; };
  if (n_ < 2) {  // left alone, as ZeroLagButterworth does
    for (std::size_t i = a; i < b; ++i)
      for (std::size_t c = 0; c < channels_; ++c) out[(i - a) * channels_ + c] = x(i, c);
  } else {
    // The extended series of ZeroLagButterworth: index J = r + i holds frame i, the r samples
    // before and after it the odd reflections about the ends.
    const std::size_t r = reflected_;
    const std::size_t j_lo = r + a >= margin_ ? r + a - margin_ : 0;
    const std::size_t j_hi = std::min(n_ + 2 * r - 1, r + b - 1 + margin_);
    const Biquad f{b0_, b1_, b2_, a1_, a2_};
    window_.resize(j_hi - j_lo + 1);
    for (std::size_t c = 0; c < channels_; ++c) {
      const double x0 = first_[c];
      const double slope = (last_[c] - x0) / static_cast<double>(n_ - 1);
      auto y = [&](std::size_t i) { return x(i, c) - (x0 + slope * static_cast<double>(i)); };
      for (std::size_t j = j_lo; j <= j_hi; ++j) {
        double v;
        if (j < r)
          v = -y(r - j);
        else if (j < r + n_)
          v = y(j - r);
        else
          v = -y(2 * n_ - 2 + r - j);
        window_[j - j_lo] = v;
      }
      RunPasses(f, passes_, &window_);
      for (std::size_t i = a; i < b; ++i)
        out[(i - a) * channels_ + c] =
            window_[r + i - j_lo] + (x0 + slope * static_cast<double>(i));
    }
  }
  done_ = b;
  // The next window starts `margin` frames before the next block (the reflections at the end
  // reach back r <= margin frames from the last one, inside that window).
  const std::size_t keep = b >= margin_ ? b - margin_ : 0;
  if (keep > in_base_) {
    in_.erase(in_.begin(),
              in_.begin() + static_cast<std::ptrdiff_t>((keep - in_base_) * channels_));
    in_base_ = keep;
  }
}

}  // namespace rfu
