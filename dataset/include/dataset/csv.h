#pragma once
// CSV tables as rfulab writes and reads them: one header row of column names, numeric cells, '.'
// decimal point, no quoting. Numbers are written in the shortest form that reads back to the same
// double, so the same values always give the same bytes.

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dataset/error.h"

namespace dataset {

// A numeric table read from CSV, column-major.
struct Table {
  std::filesystem::path path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[column][row]

  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
  bool Has(const std::string& column) const;
  // Column by name; throws FormatError naming the file and column if it is missing.
  const std::vector<double>& Col(const std::string& column) const;
};

struct TableRules {
  std::vector<std::string> required;  // columns that must be present
  std::vector<std::string>
      nan_allowed;  // columns where "nan" is a valid cell (e.g. lost references)
  bool allow_nan_everywhere_else = false;  // if false, NaN/Inf in any other column is an error
  std::string time_column = "t_s";         // must be strictly increasing if present ("" = no check)
  // Columns whose names end in one of these suffixes but are not in `required` are reported as
  // "wrong unit" when the required column of the same stem is missing (e.g. gyr_x_dps vs
  // gyr_x_rad_s).
  bool check_units = true;
};

// Reads a numeric CSV and validates it against `rules`. Every problem is a FormatError whose
// message names the file, the line (1-based, header = line 1), the column and the offending value.
Table ReadTable(const std::filesystem::path& path, const TableRules& rules = {});

// The rules of `rules` for a table read from elsewhere than CSV (HDF5, dataset/hdf5.h): column
// names non-empty and unique, required columns (and wrong units), NaN/Inf where not allowed, the
// time column strictly increasing, at least one row. Each FormatError starts with `where` and names
// the row (1-based), column and value.
void CheckTable(const Table& table, const TableRules& rules, const std::string& where);

// Streams rows to a CSV file.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns);
  void Row(std::span<const double> values);
  void Row(std::initializer_list<double> values) {
    Row(std::span<const double>(values.begin(), values.size()));
  }
  std::size_t rows() const { return rows_; }
  // Flushes and closes; throws IoError if anything failed.
  void Close();
  ~CsvWriter();

 private:
  std::filesystem::path path_;
  std::size_t ncols_;
  std::size_t rows_ = 0;
  std::ofstream out_;
  std::string line_;
};

// Parses one numeric cell: a decimal number, "nan", "inf", "-inf" (case-insensitive), an optional
// single leading '+'. Returns false for anything else.
bool ParseNumber(std::string_view cell, double* out);

// Shortest round-trip text for a double ("nan", "inf", "-inf" for non-finite values).
std::string FormatNumber(double v);

}  // namespace dataset
