#pragma once
// HDF5 storage of rfulab's tables (docs/dataset_format.md, "HDF5"), on the HDF5 C library.
//
// A table named "trials/<id>/<stream>" (the CSV file trials/<id>/<stream>.csv without its
// extension) is the 2-D dataset /trials/<id>/<stream>: one row per CSV row, one column per CSV
// column in the same order, chunked along the rows, float64 (exact) or float32, optionally
// shuffled + deflated. Its attributes: `columns` (the column names, an array of UTF-8 strings) and
// `units` (each column's unit, from its name's suffix: "rad/s", "m/s^2", "uT", "s", "deg", "m",
// "1"). A phases table (phases.csv) is a 1-D compound dataset with the fields phase (a UTF-8
// string), t_start_s and t_end_s.
//
// The library is thread-safe as Debian builds it (H5_HAVE_THREADSAFE): several threads may write
// tables of one file at once; the library serialises them.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "dataset/storage.h"

namespace dataset {

// The unit of a column, from its name's suffix ("gyr_x_rad_s" -> "rad/s"; "1" for none).
std::string ColumnUnit(const std::string& column);

// One numeric table being written row by row; rows are buffered and written a chunk at a time.
class Hdf5TableWriter {
 public:
  ~Hdf5TableWriter();
  Hdf5TableWriter(const Hdf5TableWriter&) = delete;
  Hdf5TableWriter& operator=(const Hdf5TableWriter&) = delete;
  // As many values as the table has columns (std::logic_error otherwise).
  void Row(std::span<const double> values);
  std::size_t rows() const { return rows_; }
  // Writes the buffered rows and closes the dataset; throws IoError if anything failed.
  void Close();

 private:
  friend class Hdf5Writer;
  Hdf5TableWriter(std::int64_t dataset, std::string where, std::size_t ncols,
                  std::size_t chunk_rows);
  void Flush();
  std::int64_t dataset_;  // hid_t
  std::string where_;     // "<file>:/<name>" for messages
  std::size_t ncols_;
  std::size_t chunk_rows_;
  std::vector<double> buffer_;  // row-major, at most chunk_rows_ rows
  std::size_t rows_ = 0;        // rows written to the file
  bool closed_ = false;
};

// A new HDF5 file (truncating any file of that name) that tables are written into.
class Hdf5Writer {
 public:
  // `options.format` must be kHdf5; throws IoError if the file cannot be created.
  Hdf5Writer(const std::filesystem::path& path, const StorageOptions& options);
  ~Hdf5Writer();
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // A numeric table "a/b/c" (groups created as needed). May be called from several threads.
  std::unique_ptr<Hdf5TableWriter> OpenTable(const std::string& name,
                                             const std::vector<std::string>& columns);
  void WriteTable(const std::string& name, const std::vector<std::string>& columns,
                  const std::vector<std::vector<double>>& rows);
  void WritePhases(const std::string& name, const std::vector<Phase>& phases);
  // Closes the file (every table writer must be closed first); throws IoError if anything failed.
  void Close();

 private:
  std::filesystem::path path_;
  StorageOptions options_;
  std::int64_t file_ = -1;  // hid_t
};

// An HDF5 file opened for reading. Every error is a FormatError naming the file, the dataset and
// the value: a file that is not HDF5 (foreign or truncated), a missing table, a table that is not
// a 2-D floating-point array, a `columns` attribute that is missing, not strings or of the wrong
// length, and every rule of TableRules as for CSV (row numbers are 1-based data rows).
class Hdf5Reader {
 public:
  explicit Hdf5Reader(const std::filesystem::path& path);
  ~Hdf5Reader();
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Whether the table "a/b/c" exists (as any object).
  bool Has(const std::string& name) const;
  Table ReadTable(const std::string& name, const TableRules& rules = {}) const;
  std::vector<Phase> ReadPhases(const std::string& name) const;
  // The names of the objects directly under group "a/b" ("" = the root), sorted.
  std::vector<std::string> List(const std::string& group) const;

 private:
  std::filesystem::path path_;
  std::int64_t file_ = -1;  // hid_t
};

}  // namespace dataset
