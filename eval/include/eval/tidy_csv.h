#pragma once
// Tidy result tables with text and number columns (one observation per row), as the eval outputs
// write them: header row, ',' separator, no quoting (cells are identifiers and numbers, checked to
// hold no ',' or newline), numbers in the shortest round-trip form (dataset::FormatNumber), so the
// same results give the same bytes.

#include <filesystem>
#include <string>
#include <vector>

namespace eval {

class TidyCsv {
 public:
  explicit TidyCsv(std::vector<std::string> columns);
  // Throws std::invalid_argument if the row has the wrong number of cells or a cell holds ',' or a
  // newline.
  void Row(std::vector<std::string> cells);
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return rows_.size(); }
  const std::vector<std::vector<std::string>>& cells() const { return rows_; }
  std::string Text() const;
  // Written atomically (dataset::WriteTextFile).
  void Write(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// A number cell: shortest round-trip text ("nan" for NaN).
std::string Num(double v);

// Reads a tidy CSV written by TidyCsv (header, then rows of exactly that many cells). Throws
// dataset::FormatError naming the file and line.
TidyCsv ReadTidyCsv(const std::filesystem::path& path);

}  // namespace eval
