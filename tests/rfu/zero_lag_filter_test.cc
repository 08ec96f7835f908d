// The zero-lag Butterworth over frames that arrive one at a time (rfu::ZeroLagStream): over
// long series it gives the whole-series filter's values (rfu::ZeroLagButterworth, whose gain
// and phase omc_test.cc checks against the closed form) up to rounding while holding a bounded
// window; a series that fits one window gives them bit for bit; bad use is refused.

#include "rfu/zero_lag_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

constexpr double kPi = std::numbers::pi;

// channels x n: a trend, gait-like harmonics and white noise, different per channel [m].
std::vector<std::vector<double>> Series(std::size_t channels, std::size_t n, double rate_hz) {
  std::mt19937_64 gen(7);
  std::normal_distribution<double> noise(0.0, 3e-4);
  std::vector<std::vector<double>> x(channels, std::vector<double>(n));
  for (std::size_t c = 0; c < channels; ++c) {
    const double k = static_cast<double>(c);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / rate_hz;
      x[c][i] = 0.5 + 0.8 * k + 1.2 * t + 0.2 * std::sin(2 * kPi * (0.9 + 0.1 * k) * t + k) +
                0.05 * std::sin(2 * kPi * 7.3 * t) + noise(gen);
    }
  }
  return x;
}

struct Streamed {
  std::vector<std::vector<double>> out;
  std::size_t most_buffered = 0, margin = 0, block = 0;
};

// Feeds the series frame by frame, popping whatever is ready after each push.
Streamed Stream(const std::vector<std::vector<double>>& x, double rate_hz, double cutoff_hz,
                int passes, int reflected) {
  const std::size_t channels = x.size(), n = x.front().size();
  std::vector<double> last(channels), frame(channels);
  for (std::size_t c = 0; c < channels; ++c) last[c] = x[c].back();
  rfu::ZeroLagStream f(channels, n, last, rate_hz, cutoff_hz, passes, reflected);
  Streamed r;
  r.out.assign(channels, {});
  r.margin = f.margin();
  r.block = f.block();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < channels; ++c) frame[c] = x[c][i];
    f.Push(frame.data());
    r.most_buffered = std::max(r.most_buffered, f.buffered_frames());
    while (f.Pop(frame.data())) {
      for (std::size_t c = 0; c < channels; ++c) r.out[c].push_back(frame[c]);
    }
  }
  EXPECT_FALSE(f.Pop(frame.data()));
  return r;
}

TEST(ZeroLagStream, LongSeriesGetTheWholeSeriesFilterUpToRoundingInABoundedWindow) {
  struct Case {
    double rate_hz, cutoff_hz;
    int passes, reflected;
  } cases[] = {{100, 6, 1, 6}, {100, 6, 2, 6}, {1000, 10, 2, 20}, {100, 45, 4, 0}, {200, 2, 3, 50}};
  for (const Case& k : cases) {
    const auto x = Series(3, 30000, k.rate_hz);
    const Streamed r = Stream(x, k.rate_hz, k.cutoff_hz, k.passes, k.reflected);
    SCOPED_TRACE(testing::Message() << k.rate_hz << " Hz, cutoff " << k.cutoff_hz << " Hz, "
                                    << k.passes << " passes, " << k.reflected << " reflected");
    // Windows were really used: the buffer stayed far below the series.
    EXPECT_LE(r.most_buffered, r.block + 2 * r.margin + 1);
    EXPECT_LT(r.block + 2 * r.margin, x.front().size() / 2);
    for (std::size_t c = 0; c < x.size(); ++c) {
      std::vector<double> whole = x[c];
      rfu::ZeroLagButterworth(&whole, k.rate_hz, k.cutoff_hz, k.passes, k.reflected);
      ASSERT_EQ(r.out[c].size(), whole.size());
      double worst = 0, scale = 0;
      for (std::size_t i = 0; i < whole.size(); ++i) {
        worst = std::max(worst, std::abs(r.out[c][i] - whole[i]));
        scale = std::max(scale, std::abs(whole[i]));
      }
      // At most a rounding or two of values up to `scale` (40-360 m here; most outputs are the
      // same bits): the truncated windows' own transients are 1e-50 of the signal.
      EXPECT_LE(worst, 4 * std::numeric_limits<double>::epsilon() * scale) << "channel " << c;
    }
  }
}

TEST(ZeroLagStream, ASeriesThatFitsOneWindowGetsTheWholeSeriesFilterBitForBit) {
  for (std::size_t n : {2u, 3u, 7u, 100u, 1500u}) {
    const auto x = Series(2, n, 100);
    const Streamed r = Stream(x, 100, 6, 1, 6);
    for (std::size_t c = 0; c < x.size(); ++c) {
      std::vector<double> whole = x[c];
      rfu::ZeroLagButterworth(&whole, 100, 6, 1, 6);
      EXPECT_EQ(r.out[c], whole) << n << " samples, channel " << c;
    }
  }
  // One sample is left alone, as ZeroLagButterworth leaves it.
  const Streamed one = Stream({{5.0}}, 100, 6, 1, 6);
  EXPECT_EQ(one.out[0], std::vector<double>{5.0});
}

TEST(ZeroLagStream, RefusesBadParametersAndALastFrameThatIsNotTheOneGiven) {
  EXPECT_THROW(rfu::ZeroLagStream(2, 10, {0.0, 0.0}, 100, 50), std::invalid_argument);
  EXPECT_THROW(rfu::ZeroLagStream(2, 10, {0.0, 0.0}, 100, 6, 0), std::invalid_argument);
  EXPECT_THROW(rfu::ZeroLagStream(2, 10, {0.0, 0.0}, 100, 6, 1, -1), std::invalid_argument);
  EXPECT_THROW(rfu::ZeroLagStream(2, 10, {0.0}, 100, 6), std::invalid_argument);
  rfu::ZeroLagStream f(1, 3, {2.0}, 100, 6);
  const double a = 1.0, b = 3.0;
  f.Push(&a);
  f.Push(&a);
  EXPECT_THROW(f.Push(&b), std::logic_error);  // the last frame was said to be 2
  rfu::ZeroLagStream g(1, 1, {1.0}, 100, 6);
  g.Push(&a);
  EXPECT_THROW(g.Push(&a), std::logic_error);  // more frames than n
}

}  // namespace
