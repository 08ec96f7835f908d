// A program outside rfulab that links the installed libraries: rfu's quaternions and a filter,
// dataset's IMU CSV and manifest reader, simgen's scenario reader.
// usage: consumer <work dir> <dataset dir> <scenario.yaml>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numbers>

#include "dataset/dataset.h"
#include "dataset/imu_csv.h"
#include "rfu/complementary_filter.h"
#include "rfu/quat.h"
#include "rfulab/version.h"
#include "simgen/scenario/scenario.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: consumer <work dir> <dataset dir> <scenario.yaml>\n");
    return 2;
  }
  try {
    constexpr double kDeg = std::numbers::pi / 180.0;
    std::printf("rfulab %s\n", rfulab::kVersion);

    // A quarter turn about z takes x onto y.
    const rfu::Vec3 y = rfu::QuatFromAxisAngle(rfu::Vec3::UnitZ(), 90 * kDeg) * rfu::Vec3::UnitX();
    const auto r = [](double v) { return std::round(v * 1e6) / 1e6 + 0.0; };  // no "-0.000000"
    std::printf("rotated x: %.6f %.6f %.6f\n", r(y.x()), r(y.y()), r(y.z()));

    // A sensor at rest, tilted 30 deg about East, written and read back as an IMU CSV: the
    // complementary filter finds the tilt.
    const rfu::Quat q_ES = rfu::QuatFromAxisAngle(rfu::Vec3::UnitX(), 30 * kDeg);
    rfu::ImuSeries imu;
    for (int i = 0; i < 200; ++i) {
      imu.t_s.push_back(0.01 * i);
      imu.gyr.push_back(rfu::Vec3::Zero());
      imu.acc.push_back(q_ES.conjugate() * rfu::Vec3(0, 0, 9.81));
      imu.mag_uT.push_back(q_ES.conjugate() * rfu::Vec3(0, 20, -40));
    }
    const fs::path csv = fs::path(argv[1]) / "imu.csv";
    dataset::WriteImuCsv(csv, imu);
    const rfu::ImuSeries read = dataset::ReadImuCsv(csv).imu;
    rfu::ComplementaryFilter filter;
    const rfu::Quat last = rfu::EstimateBatch(filter, read).back();
    std::printf("samples read: %zu\n", read.size());
    std::printf("estimated tilt: %.3f deg\n", rfu::RotationAngle(last) / kDeg);
    std::printf("error below 1e-6 deg: %s\n",
                rfu::AngleBetween(last, q_ES) / kDeg < 1e-6 ? "yes" : "no");

    // A dataset the installed CLI generated.
    const dataset::Manifest m = dataset::ReadManifest(argv[2]);
    std::printf("dataset: model %s, %zu trials\n", m.model.name.c_str(), m.trials.size());

    // A scenario naming a shipped model: the path simgen resolved it to.
    std::printf("model file: %s\n", simgen::LoadScenario(argv[3]).model.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
