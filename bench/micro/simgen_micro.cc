// Micro-benchmarks of simgen's per-sample pieces (Google Benchmark): MuJoCo's kinematics and sensor
// stages, the walking motion, the magnetic field, the IMU error model, seeded normals and number
// formatting.
#include <benchmark/benchmark.h>

#include <array>
#include <filesystem>
#include <vector>

#include "dataset/csv.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/kinds/walking.h"
#include "simgen/sensors/imu_error_model.h"
#include "simgen/sensors/magnetic_field.h"

namespace {

namespace fs = std::filesystem;
constexpr std::size_t kN = simgen::kLimbDofs.size();

void KinematicSensorsEvaluate(benchmark::State& state) {
  const fs::path file = fs::path(rfulab::kModelsDir) / "lower_limb.xml";
  const simgen::MjModelPtr m = simgen::LoadModel(file);
  simgen::KinematicSensors ks(m.get(), file, {"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"});
  const auto subjects = simgen::MakePopulation(1, {}, 3);
  const simgen::WalkingMotion motion(subjects[0], {}, 30, 5);
  std::array<double, kN> q{}, qd{}, qdd{};
  motion.Eval(40.0, q.data(), qd.data(), qdd.data());
  const simgen::LimbLayout layout = simgen::LimbQposLayout(m.get(), file);
  const auto nq = static_cast<std::size_t>(m->nq);
  std::vector<double> mq(nq, 0.0), mqd(nq, 0.0), mqdd(nq, 0.0);
  layout.Scatter(q.data(), 0.0, mq.data());
  layout.Scatter(qd.data(), 0.0, mqd.data());
  layout.Scatter(qdd.data(), 0.0, mqdd.data());
  for (auto _ : state) {
    ks.Evaluate(mq.data(), mqd.data(), mqdd.data());
    benchmark::DoNotOptimize(ks.data()->sensordata[0]);
  }
}
BENCHMARK(KinematicSensorsEvaluate);

void WalkingMotionEval(benchmark::State& state) {
  const auto subjects = simgen::MakePopulation(1, {}, 3);
  const simgen::WalkingMotion motion(subjects[0], {}, 30, 5);
  std::array<double, kN> q{}, qd{}, qdd{};
  double t = 30.0;
  for (auto _ : state) {
    motion.Eval(t, q.data(), qd.data(), qdd.data());
    benchmark::DoNotOptimize(q[9]);
    t += 0.0135;
  }
}
BENCHMARK(WalkingMotionEval);

void MagneticFieldEval(benchmark::State& state) {
  const simgen::MagneticField field(simgen::FieldParams::Preset("plates_treadmill", {}));
  rfu::Vec3 p(0.1, -0.1, 0.5);
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.Eval(p));
    p.x() += 1e-5;
  }
}
BENCHMARK(MagneticFieldEval);

void ImuErrorModelApply(benchmark::State& state) {
  simgen::ImuErrorModel model(simgen::ImuErrorParams::TrignoAvanti(), 0.0135, 7);
  const simgen::ImuTruth truth{rfu::Vec3(0.1, 0.2, 0.3), rfu::Vec3(0.0, 0.5, 9.8),
                               rfu::Vec3(20, 10, -40)};
  for (auto _ : state) benchmark::DoNotOptimize(model.Apply(truth));
}
BENCHMARK(ImuErrorModelApply);

void RngNormal(benchmark::State& state) {
  simgen::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(rng.Normal());
}
BENCHMARK(RngNormal);

void FormatNumber(benchmark::State& state) {
  double v = 0.0021305288720633907;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dataset::FormatNumber(v));
    v *= 1.0000001;
  }
}
BENCHMARK(FormatNumber);

}  // namespace
