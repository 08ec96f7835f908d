#include "dataset/storage.h"

#include <fmt/format.h>

#include <stdexcept>

#include "dataset/error.h"

namespace dataset {

namespace fs = std::filesystem;

const char* ToString(StorageFormat format) {
  return format == StorageFormat::kHdf5 ? "hdf5" : "csv";
}

StorageFormat StorageFormatFromName(const std::string& name, const std::string& what) {
  if (name == "csv") return StorageFormat::kCsv;
  if (name == "hdf5") return StorageFormat::kHdf5;
  throw std::invalid_argument(
      fmt::format("{}: value '{}': must be csv or hdf5", what, Shown(name, 40)));
}

void StorageOptions::Validate() const {
  if (format == StorageFormat::kCsv && float32) {
    throw std::invalid_argument("--float32: needs --format hdf5 (CSV stores every double exactly)");
  }
  if (format == StorageFormat::kCsv && compression_level != 0) {
    throw std::invalid_argument(fmt::format(
        "--compression: value {}: needs --format hdf5 (CSV is not compressed)", compression_level));
  }
  if (compression_level < 0 || compression_level > 9) {
    throw std::invalid_argument(
        fmt::format("--compression: value {}: must be 0 (none) to 9", compression_level));
  }
}

StorageOptions StorageOptions::FromFlags(const std::string& format, bool float32,
                                         int compression_level, const std::string& format_flag) {
  StorageOptions o;
  o.format = StorageFormatFromName(format, format_flag);
  o.float32 = float32;
  o.compression_level = compression_level;
  o.Validate();
  return o;
}

nlohmann::json StorageOptions::ToJson(const std::string& file) const {
  nlohmann::json j = {{"format", ToString(format)}};
  if (format == StorageFormat::kHdf5) {
    j["file"] = file;
    j["value_type"] = float32 ? "float32" : "float64";
    j["compression"] = compression_level == 0
                           ? nlohmann::json("none")
                           : nlohmann::json(fmt::format("shuffle+deflate:{}", compression_level));
  }
  return j;
}

StorageInfo ReadStorage(const nlohmann::json& manifest, const fs::path& dir,
                        const fs::path& manifest_file) {
  StorageInfo info;
  if (!manifest.contains("storage")) return info;
  const nlohmann::json& s = manifest.at("storage");
  const auto bad = [&](const std::string& field, const std::string& what) {
    throw FormatError(
        fmt::format("{}: field 'storage{}': {}", manifest_file.string(), field, what));
  };
  if (!s.is_object()) bad("", "must be an object");
  if (!s.contains("format") || !s.at("format").is_string())
    bad(".format", "missing or not a string");
  const std::string format = s.at("format").get<std::string>();
  if (format == "csv") return info;
  if (format != "hdf5") {
    bad(".format", fmt::format("value \"{}\": must be \"csv\" or \"hdf5\"", Shown(format)));
  }
  info.format = StorageFormat::kHdf5;
  if (!s.contains("file") || !s.at("file").is_string()) bad(".file", "missing or not a string");
  const std::string file = s.at("file").get<std::string>();
  if (file.empty() || file == "." || file == ".." || file.find('/') != std::string::npos ||
      file.find('\\') != std::string::npos) {
    bad(".file", fmt::format("value \"{}\" is not a plain file name", Shown(file)));
  }
  info.file = dir / file;
  std::error_code ec;
  if (!fs::is_regular_file(info.file, ec)) {
    bad(".file", fmt::format("value \"{}\": file {} is missing", Shown(file), info.file.string()));
  }
  return info;
}

}  // namespace dataset
