#pragma once
// A generated dataset's tables in one HDF5 file, dataset.h5 beside manifest.json
// (docs/dataset_format.md, "HDF5"; dataset/hdf5.h): the table a CSV output would write to
// <root>/trials/<id>/<stream>.csv is the dataset /trials/<id>/<stream>.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dataset/hdf5.h"
#include "dataset/storage.h"
#include "simgen/output/table_sink.h"

namespace simgen {

struct GenerateOptions;

class Hdf5Tables final : public TableOutput {
 public:
  // Creates <root>/dataset.h5 (IoError if it cannot).
  Hdf5Tables(std::filesystem::path root, const dataset::StorageOptions& options);
  std::unique_ptr<TableSink> Open(const std::filesystem::path& path,
                                  const std::vector<std::string>& columns) override;
  void WritePhases(const std::filesystem::path& path,
                   const std::vector<dataset::Phase>& phases) override;
  // Closes the file (every sink closed first), removes the trial folders the generator created
  // and left empty, and adds the `storage` block to `manifest`.
  void Finish(nlohmann::json* manifest);

 private:
  // "trials/<id>/<stream>" of <root>/trials/<id>/<stream>.csv.
  std::string TableName(const std::filesystem::path& path) const;
  std::filesystem::path root_;
  dataset::StorageOptions options_;
  dataset::Hdf5Writer writer_;
};

// The HDF5 output of a generation into `root` where options.storage asks for one (and
// options.tables is not set), else null.
std::unique_ptr<Hdf5Tables> Hdf5Output(const std::filesystem::path& root,
                                       const GenerateOptions& options);

}  // namespace simgen
