// libFuzzer target: dataset::ReadManifest (dataset/dataset.h). The input is <dir>/manifest.json of
// a folder that holds the trial folders and IMU files of the seed manifests, so that valid inputs
// get past the file checks and into everything after them.

#include <filesystem>

#include "dataset/dataset.h"
#include "fuzz_util.h"

namespace {

const std::filesystem::path& DatasetDir() {
  static const std::filesystem::path dir = [] {
    const auto d = fuzz::Dir() / "dataset";
    const char* trials[] = {"trial01", "trial02", "trial_001", "s01_t1", "s02_t1"};
    const char* imus[] = {"imu1",   "imu2",  "imu3",  "imu4", "imu_outer",
                          "pelvis", "thigh", "shank", "foot"};
    for (const char* t : trials) {
      std::filesystem::create_directories(d / "trials" / t);
      for (const char* i : imus) std::ofstream(d / "trials" / t / (std::string(i) + ".csv"));
    }
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = DatasetDir();
  fuzz::WriteInput(dir / "manifest.json", data, size);
  try {
    const dataset::Manifest m = dataset::ReadManifest(dir);
    fuzz::Check(!m.imus.empty() && !m.trials.empty(), "IMUs and trials");
    for (const auto& t : m.trials) {
      fuzz::Check(t.duration_s > 0.0, "positive duration");
      fuzz::Check(t.dir.parent_path() == m.dir / "trials", "trial folders inside the dataset");
    }
    for (const auto& imu : m.imus) {
      fuzz::Check((m.dir / (imu.name + ".csv")).parent_path() == m.dir,
                  "IMU files inside the trial folder");
    }
    (void)m.json.dump();  // what a caller may print
  } catch (const dataset::FormatError& e) {
    fuzz::CheckMessage(e.what());
  }
  return 0;
}
