#include "simgen/motion/mot_file.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "dataset/csv.h"
#include "rfu/units.h"
#include "simgen/core/error.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::DegToRad;

MotTable ReadMotTable(const fs::path& path) {
  MotTable out;
  std::ifstream in(path);
  if (!in) throw ScenarioError(fmt::format("{}: cannot open motion file", path.string()));
  std::string line;
  std::size_t lineno = 0;
  bool header_done = false;
  // The header's declared counts (OpenSim: nRows/nColumns; older files: datarows/datacolumns).
  struct Declared {
    long long value = -1;
    std::size_t line = 0;
    std::string key;
  };
  Declared rows, cols_declared;
  auto declared = [&](const std::string& key, Declared* d) {
    const std::string v = line.substr(key.size() + 1);
    long long n = -1;
    try {
      std::size_t used = 0;
      n = std::stoll(v, &used);
      if (used != v.size() || n < 0) n = -1;
    } catch (const std::exception&) {
      n = -1;
    }
    if (n < 0) {
      throw ScenarioError(fmt::format("{}:{}: header '{}': value '{}' is not a count",
                                      path.string(), lineno, key, v));
    }
    *d = {n, lineno, key};
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "endheader") {
      header_done = true;
      break;
    }
    if (line.rfind("inDegrees=", 0) == 0) {
      const std::string v = line.substr(10);
      if (v != "yes" && v != "no") {
        throw ScenarioError(fmt::format("{}:{}: header 'inDegrees': value '{}': must be yes or no",
                                        path.string(), lineno, v));
      }
      out.in_degrees = v == "yes";
    }
    for (const char* key : {"nRows", "datarows"}) {
      if (line.rfind(std::string(key) + "=", 0) == 0) declared(key, &rows);
    }
    for (const char* key : {"nColumns", "datacolumns"}) {
      if (line.rfind(std::string(key) + "=", 0) == 0) declared(key, &cols_declared);
    }
  }
  if (!header_done)
    throw ScenarioError(
        fmt::format("{}: no 'endheader' line (not an OpenSim .mot file)", path.string()));
  if (!std::getline(in, line))
    throw ScenarioError(fmt::format("{}:{}: no column names", path.string(), lineno + 1));
  ++lineno;
  std::vector<std::string>& columns = out.columns;
  {
    std::istringstream names(line);
    std::string c;
    while (names >> c) columns.push_back(c);
  }
  if (columns.empty() || columns.front() != "time") {
    throw ScenarioError(
        fmt::format("{}:{}: the first column must be 'time'", path.string(), lineno));
  }
  std::vector<std::vector<double>>& cols = out.values;
  cols.resize(columns.size());
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream row(line);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::string cell;
      double v = 0;
      if (!(row >> cell) || !dataset::ParseNumber(cell, &v) || !std::isfinite(v)) {
        throw ScenarioError(fmt::format("{}:{}: column '{}': value '{}' is not a finite number",
                                        path.string(), lineno, columns[c], cell));
      }
      cols[c].push_back(v);
    }
    if (cols[0].size() > 1 && !(cols[0].back() > cols[0][cols[0].size() - 2])) {
      throw ScenarioError(fmt::format("{}:{}: column 'time': value {} does not increase",
                                      path.string(), lineno, cols[0].back()));
    }
  }
  if (cols_declared.value >= 0 && static_cast<std::size_t>(cols_declared.value) != columns.size()) {
    throw ScenarioError(fmt::format("{}:{}: header '{}': value {}, but the file has {} columns",
                                    path.string(), cols_declared.line, cols_declared.key,
                                    cols_declared.value, columns.size()));
  }
  if (rows.value >= 0 && static_cast<std::size_t>(rows.value) != cols[0].size()) {
    throw ScenarioError(fmt::format(
        "{}:{}: header '{}': value {}, but the file has {} data rows (a cut or edited file?)",
        path.string(), rows.line, rows.key, rows.value, cols[0].size()));
  }
  if (cols[0].size() < 4)
    throw ScenarioError(
        fmt::format("{}: needs at least 4 rows, has {}", path.string(), cols[0].size()));
  return out;
}

bool IsMotTranslation(const std::string& name) {
  return name.size() > 3 && name[name.size() - 3] == '_' && name[name.size() - 2] == 't' &&
         (name.back() == 'x' || name.back() == 'y' || name.back() == 'z');
}

MotUnits ResolveMotUnits(const fs::path& path, const MotTable& table,
                         const MotConventions& conventions, const std::string& field) {
  if (conventions.in_degrees) return {*conventions.in_degrees, "scenario"};
  if (table.in_degrees) return {*table.in_degrees, "header"};
  throw ScenarioError(fmt::format(
      "{}: no 'inDegrees' line in the header, so its angles may be degrees or radians: set {} "
      "(yes or no)",
      path.string(), field));
}

MotFile::MotFile(const fs::path& path, const MotConventions& conventions, const std::string& field)
    : path_(path) {
  MotTable table = ReadMotTable(path);
  units_ = ResolveMotUnits(path, table, conventions, field);
  columns_ = table.columns;
  for (const auto& [column, sign] : conventions.signs) {
    if (std::find(columns_.begin() + 1, columns_.end(), column) == columns_.end()) {
      throw ScenarioError(fmt::format("{}: has no column '{}' (to give a sign; its columns: {})",
                                      path.string(), column,
                                      fmt::join(columns_.begin() + 1, columns_.end(), ", ")));
    }
  }
  std::vector<double> t = table.values[0];
  const double t0 = t.front();
  for (auto& v : t) v -= t0;
  auto splines = std::make_shared<SampledMotion>(std::move(t));
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    std::vector<double> y = table.values[c];
    const std::string& name = columns_[c];
    if (c > 0) {
      if (units_.in_degrees && !IsMotTranslation(name)) {
        for (auto& v : y) v = DegToRad(v);
      }
      const auto sign = conventions.signs.find(name);
      if (sign != conventions.signs.end() && sign->second != 1.0) {
        for (auto& v : y) v *= sign->second;  // exact: +-1
      }
    }
    values_.push_back(y);
    splines->AddCubic(std::move(y));
  }
  splines_ = std::move(splines);
}

const std::vector<double>& MotFile::Values(const std::string& column) const {
  const auto it = std::find(columns_.begin(), columns_.end(), column);
  if (it == columns_.end()) throw std::out_of_range("MotFile::Values: no column " + column);
  return values_[static_cast<std::size_t>(it - columns_.begin())];
}

double MotFile::duration_s() const { return splines_->duration_s(); }

bool MotFile::Has(const std::string& column) const {
  return std::find(columns_.begin(), columns_.end(), column) != columns_.end();
}

Kin1 MotFile::Eval(const std::string& column, double t) const {
  const auto it = std::find(columns_.begin(), columns_.end(), column);
  if (it == columns_.end()) return {};
  return splines_->Eval(static_cast<std::size_t>(it - columns_.begin()), t);
}

}  // namespace simgen
