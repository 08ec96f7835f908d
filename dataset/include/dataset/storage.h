#pragma once
// How a dataset's (or an estimates directory's) tables are stored (docs/dataset_format.md,
// "Storage"): CSV files, one per table, or one HDF5 file holding every table as a dataset of the
// same name. The manifest's `storage` block says which; no block means CSV.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace dataset {

enum class StorageFormat { kCsv, kHdf5 };
// "csv", "hdf5".
const char* ToString(StorageFormat format);
// "csv" or "hdf5"; throws std::invalid_argument "<what>: value '<name>': must be csv or hdf5".
StorageFormat StorageFormatFromName(const std::string& name, const std::string& what);

// The HDF5 file of a dataset (beside manifest.json) and of an estimates directory.
inline constexpr const char* kDatasetHdf5File = "dataset.h5";
inline constexpr const char* kEstimatesHdf5File = "estimates.h5";

struct StorageOptions {
  StorageFormat format = StorageFormat::kCsv;
  // HDF5 only: values stored as IEEE float32 (about 7 significant digits) instead of float64, which
  // is exact.
  bool float32 = false;
  // HDF5 only: deflate level 0 (none) .. 9, with the byte-shuffle filter before it.
  int compression_level = 0;

  // The options a command line (or a Python call) gives: `format` "csv" or "hdf5" (the name
  // `format_flag` in the message otherwise), validated.
  static StorageOptions FromFlags(const std::string& format, bool float32, int compression_level,
                                  const std::string& format_flag = "--format");
  // Throws std::invalid_argument naming the field and value (float32 or compression with CSV, a
  // level outside 0..9).
  void Validate() const;
  // The manifest's `storage` block: {"format", and for HDF5 "file", "value_type", "compression"}.
  nlohmann::json ToJson(const std::string& file) const;
};

// Where a directory's tables are: its format, and for HDF5 the file.
struct StorageInfo {
  StorageFormat format = StorageFormat::kCsv;
  std::filesystem::path file;  // HDF5: the absolute path of the file; CSV: empty
};

// The `storage` block of the manifest `manifest_file` (in directory `dir`); CSV where there is
// none. Throws FormatError naming the file, field and value (an unknown format, a file name that
// is not plain, a file that does not exist).
StorageInfo ReadStorage(const nlohmann::json& manifest, const std::filesystem::path& dir,
                        const std::filesystem::path& manifest_file);

}  // namespace dataset
