#include "simgen/output/hdf5_tables.h"

#include <fmt/format.h>

#include <stdexcept>
#include <system_error>

#include "simgen/output/generate_options.h"

namespace simgen {
namespace {

namespace fs = std::filesystem;

class Hdf5Sink final : public TableSink {
 public:
  explicit Hdf5Sink(std::unique_ptr<dataset::Hdf5TableWriter> w) : w_(std::move(w)) {}
  void Close() override { w_->Close(); }

 private:
  void Write(std::span<const double> values) override { w_->Row(values); }
  std::unique_ptr<dataset::Hdf5TableWriter> w_;
};

}  // namespace

Hdf5Tables::Hdf5Tables(fs::path root, const dataset::StorageOptions& options)
    : root_(std::move(root)),
      options_(options),
      writer_(root_ / dataset::kDatasetHdf5File, options) {}

std::string Hdf5Tables::TableName(const fs::path& path) const {
  const fs::path rel = path.lexically_relative(root_);
  if (rel.empty() || *rel.begin() == "..") {
    throw std::logic_error(
        fmt::format("{}: table outside the dataset {}", path.string(), root_.string()));
  }
  return fs::path(rel).replace_extension().generic_string();
}

std::unique_ptr<TableSink> Hdf5Tables::Open(const fs::path& path,
                                            const std::vector<std::string>& columns) {
  return std::make_unique<Hdf5Sink>(writer_.OpenTable(TableName(path), columns));
}

void Hdf5Tables::WritePhases(const fs::path& path, const std::vector<dataset::Phase>& phases) {
  writer_.WritePhases(TableName(path), phases);
}

void Hdf5Tables::Finish(nlohmann::json* manifest) {
  writer_.Close();
  std::error_code ec;
  // The folders WriteTrial made for the tables that went into the file instead.
  for (const char* group : {"trials", "calibrations"}) {
    const fs::path dir = root_ / group;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_directory() && fs::is_empty(e.path())) fs::remove(e.path());
    }
    if (fs::is_empty(dir)) fs::remove(dir);
  }
  (*manifest)["storage"] = options_.ToJson(dataset::kDatasetHdf5File);
}

std::unique_ptr<Hdf5Tables> Hdf5Output(const fs::path& root, const GenerateOptions& options) {
  if (options.tables || options.storage.format != dataset::StorageFormat::kHdf5) return nullptr;
  return std::make_unique<Hdf5Tables>(root, options.storage);
}

}  // namespace simgen
