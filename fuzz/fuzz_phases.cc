// libFuzzer target: dataset::ReadPhases (dataset/dataset.h), the protocol phase labels of a trial.

#include <cmath>

#include "dataset/dataset.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::Dir() / "phases.csv";
  fuzz::WriteInput(file, data, size);
  try {
    for (const auto& p : dataset::ReadPhases(file)) {
      fuzz::Check(
          std::isfinite(p.t_start_s) && std::isfinite(p.t_end_s) && p.t_end_s >= p.t_start_s,
          "finite phases that do not end before they start");
    }
  } catch (const dataset::FormatError& e) {
    fuzz::CheckMessage(e.what());
  }
  return 0;
}
