// Micro-benchmarks of the rfu algorithms per sample (Google Benchmark): every orientation filter's
// Update() and every RFU method's streaming Update() on a synthetic rotating sensor pair. The bench
// (bench/) measures the same code in batch on simulated data; these isolate one call.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "rfu/filter.h"
#include "rfu/rfu_methods.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

constexpr double kDt = 0.0135;
constexpr std::size_t kSamples = 4096;

// A sensor swinging about a tilted hinge in the Earth field: exact gyro, accelerometer and
// magnetometer.
struct Synthetic {
  std::vector<Vec3> gyr, acc, mag;
  std::vector<Quat> q_WS;
};

Synthetic MakeSynthetic(double phase) {
  Synthetic s;
  const Vec3 axis = Vec3(0.2, 0.1, 1.0).normalized();
  const Vec3 g_W(0, 0, 9.81), m_W(0, 25, -43.3);
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double t = static_cast<double>(i) * kDt;
    const double angle = 0.8 * std::sin(2.0 * 3.14159265358979 * 0.9 * t + phase);
    const double rate =
        0.8 * 2.0 * 3.14159265358979 * 0.9 * std::cos(2.0 * 3.14159265358979 * 0.9 * t + phase);
    const Quat q(Eigen::AngleAxisd(angle, axis));
    s.q_WS.push_back(q);
    s.gyr.push_back(rate * axis);  // the axis is fixed in both frames
    s.acc.push_back(q.conjugate() * g_W);
    s.mag.push_back(q.conjugate() * m_W);
  }
  return s;
}

void FilterUpdate(benchmark::State& state, const std::string& name) {
  const Synthetic s = MakeSynthetic(0.0);
  const auto f = rfu::MakeFilter(name);
  std::size_t i = 0;
  for (auto _ : state) {
    f->Update(s.gyr[i], s.acc[i], s.mag[i], kDt);
    benchmark::DoNotOptimize(f->q_ES());
    if (++i == kSamples) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

void RfuStreamUpdate(benchmark::State& state, const std::string& method) {
  const Synthetic a = MakeSynthetic(0.0), b = MakeSynthetic(1.0);
  rfu::RfuStream stream(method, Vec3(0.2, 0.1, 1.0).normalized(), Vec3(0.2, 0.1, 1.0).normalized());
  std::size_t i = 0;
  double t = 0.0;
  for (auto _ : state) {
    rfu::PairSample p;
    p.t_s = t;
    p.q_E1S1 = a.q_WS[i];
    p.q_E2S2 = b.q_WS[i];
    p.gyr1 = a.gyr[i], p.gyr2 = b.gyr[i], p.acc1 = a.acc[i], p.acc2 = b.acc[i],
    p.mag1_uT = a.mag[i], p.mag2_uT = b.mag[i];
    benchmark::DoNotOptimize(stream.Update(p));
    t += kDt;
    if (++i == kSamples) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

const int kRegistered = [] {
  for (const auto& name : rfu::FilterNames()) {
    benchmark::RegisterBenchmark(("filter_update/" + name).c_str(), FilterUpdate, name);
  }
  for (const auto& m :
       {"none", "gravity", "fixed_fusion", "heading", "yi2021"}) {  // the causal methods
    benchmark::RegisterBenchmark((std::string("rfu_stream_update/") + m).c_str(), RfuStreamUpdate,
                                 std::string(m));
  }
  return 0;
}();

}  // namespace
