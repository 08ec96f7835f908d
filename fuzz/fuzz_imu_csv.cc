// libFuzzer target: dataset::ReadImuCsv (dataset/imu_csv.h), the reader of simulated and recorded
// IMU files.

#include <cmath>

#include "dataset/imu_csv.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::Dir() / "imu.csv";
  fuzz::WriteInput(file, data, size);
  try {
    const dataset::ImuRecording rec = dataset::ReadImuCsv(file);
    const auto& s = rec.imu;
    fuzz::Check(!s.t_s.empty(), "samples");
    fuzz::Check(s.gyr.size() == s.t_s.size() && s.acc.size() == s.t_s.size() &&
                    s.mag_uT.size() == s.t_s.size(),
                "one sample of each signal per time");
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      fuzz::Check(std::isfinite(s.t_s[i]) && s.gyr[i].allFinite() && s.acc[i].allFinite(),
                  "time, gyroscope and accelerometer are finite");
      fuzz::Check(s.mag_uT[i].allFinite() || s.mag_uT[i].array().isNaN().all(),
                  "the magnetometer is three finite numbers or three nan (no new field sample)");
      if (i) fuzz::Check(s.t_s[i] > s.t_s[i - 1], "t_s strictly increasing");
    }
    for (const auto& [name, col] : rec.extra)
      fuzz::Check(col.size() == s.t_s.size(), "extra columns as long");
  } catch (const dataset::FormatError& e) {
    fuzz::CheckMessage(e.what());
  }
  return 0;
}
