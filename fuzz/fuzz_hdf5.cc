// libFuzzer target: dataset::Hdf5Reader (dataset/hdf5.h), the HDF5 storage of datasets and
// estimates. The input is an HDF5 file; every table under /trials/<id>/ and at the root is read as
// a table (and phases as phases). Invariants: a table that reads has as many columns as names and
// equal-length columns, finite values where the rules say, and every error is a one-line
// FormatError naming the file. The HDF5 library itself is not instrumented (Debian's build): a
// crash inside it on a malformed file is reported like any other (docs/robustness.md).

#include <cmath>
#include <string>

#include "dataset/hdf5.h"
#include "dataset/imu_csv.h"
#include "fuzz_util.h"

namespace {

void ReadAll(const dataset::Hdf5Reader& r, const std::string& group) {
  for (const auto& name : r.List(group)) {
    const std::string table = group.empty() ? name : group + "/" + name;
    try {
      if (name == "phases") {
        for (const auto& p : r.ReadPhases(table)) {
          fuzz::Check(std::isfinite(p.t_start_s) && p.t_end_s >= p.t_start_s, "ordered phases");
        }
      } else {
        const dataset::Table t = r.ReadTable(table, dataset::ImuTableRules());
        fuzz::Check(t.columns.size() == t.values.size(), "one column per name");
        for (const auto& c : t.values) fuzz::Check(c.size() == t.rows(), "equal-length columns");
        for (std::size_t i = 1; i < t.rows(); ++i)
          fuzz::Check(t.Col("t_s")[i] > t.Col("t_s")[i - 1], "increasing t_s");
      }
    } catch (const dataset::FormatError& e) {
      fuzz::CheckMessage(e.what());
      fuzz::Check(std::string(e.what()).find(r.path().string()) == 0, "the message names the file");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::Dir() / "dataset.h5";
  fuzz::WriteInput(file, data, size);
  try {
    const dataset::Hdf5Reader r(file);
    ReadAll(r, "");
    for (const auto& trial : r.List("trials")) ReadAll(r, "trials/" + trial);
  } catch (const dataset::FormatError& e) {
    fuzz::CheckMessage(e.what());
  }
  return 0;
}
