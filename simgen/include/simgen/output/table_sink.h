#pragma once
// Where the per-sample tables of a trial go (IMU, truth, angles and encoder rows). Generation
// streams every row to its table as soon as it is computed, so the memory a trial needs does not
// grow with its length. The default is the dataset's CSV files; the bench (bench/) discards the
// rows to time the simulation alone.

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dataset/dataset.h"

namespace simgen {

// One table, written row by row.
class TableSink {
 public:
  virtual ~TableSink() = default;
  // One row, as many values as the table has columns.
  void Row(std::span<const double> values) { Write(values); }
  void Row(std::initializer_list<double> values) {
    Write(std::span<const double>(values.begin(), values.size()));
  }
  // Flushes and closes; throws dataset::IoError if anything failed (CSV files).
  virtual void Close() = 0;

 protected:
  virtual void Write(std::span<const double> values) = 0;
};

// Opens the tables of a dataset. Open() may be called from several threads at once (trials in
// parallel); each sink it returns is used by one thread.
class TableOutput {
 public:
  virtual ~TableOutput() = default;
  virtual std::unique_ptr<TableSink> Open(const std::filesystem::path& path,
                                          const std::vector<std::string>& columns) = 0;
  // A trial's phases.csv (dataset::WritePhases); an output with a file of its own (HDF5) stores
  // them there.
  virtual void WritePhases(const std::filesystem::path& path,
                           const std::vector<dataset::Phase>& phases);
};

// CSV files (docs/dataset_format.md): the same bytes as dataset::CsvWriter writes, through a larger
// buffer.
TableOutput& CsvFiles();

// Writes nothing; counts the rows and values and keeps a checksum of them, so the work that
// produced them cannot be skipped.
class DiscardTables final : public TableOutput {
 public:
  std::unique_ptr<TableSink> Open(const std::filesystem::path& path,
                                  const std::vector<std::string>& columns) override;
  std::size_t rows() const { return rows_.load(); }
  std::size_t values() const { return values_.load(); }
  double checksum() const { return checksum_.load(); }

 private:
  class Sink;
  std::atomic<std::size_t> rows_{0}, values_{0};
  std::atomic<double> checksum_{0.0};
};

}  // namespace simgen
