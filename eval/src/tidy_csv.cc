#include "eval/tidy_csv.h"

#include <fmt/format.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "dataset/error.h"

namespace eval {

namespace {
void CheckCell(const std::string& c) {
  if (c.find_first_of(",\n\r") != std::string::npos) {
    throw std::invalid_argument(fmt::format("table cell '{}' holds a ',' or a line break", c));
  }
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t k = line.find(',', start);
    out.push_back(line.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 1;
  }
  return out;
}
}  // namespace

TidyCsv::TidyCsv(std::vector<std::string> columns) : columns_(std::move(columns)) {
  for (const auto& c : columns_) CheckCell(c);
}

void TidyCsv::Row(std::vector<std::string> cells) {
  if (cells.size() != columns_.size()) {
    throw std::invalid_argument(
        fmt::format("table row has {} cells, expected {}", cells.size(), columns_.size()));
  }
  for (const auto& c : cells) CheckCell(c);
  rows_.push_back(std::move(cells));
}

std::string TidyCsv::Text() const {
  std::string out;
  auto line = [&out](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) out += ',';
      out += cells[i];
    }
    out += '\n';
  };
  line(columns_);
  for (const auto& r : rows_) line(r);
  return out;
}

void TidyCsv::Write(const std::filesystem::path& path) const {
  dataset::WriteTextFile(path, Text());
}

std::string Num(double v) { return dataset::FormatNumber(v); }

TidyCsv ReadTidyCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw dataset::FormatError(fmt::format("{}: cannot open", path.string()));
  std::string line;
  if (!std::getline(in, line) || line.empty()) {
    throw dataset::FormatError(fmt::format("{}: line 1: missing header", path.string()));
  }
  TidyCsv t(Split(line));
  std::size_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    std::vector<std::string> cells = Split(line);
    if (cells.size() != t.columns().size()) {
      throw dataset::FormatError(fmt::format("{}: line {}: {} cells, expected {} (truncated row?)",
                                             path.string(), n, cells.size(), t.columns().size()));
    }
    t.Row(std::move(cells));
  }
  return t;
}

}  // namespace eval
