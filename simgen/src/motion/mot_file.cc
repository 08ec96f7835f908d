#include "simgen/motion/mot_file.h"

#include <fmt/format.h>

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
  bool degrees = true, header_done = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "endheader") {
      header_done = true;
      break;
    }
    if (line.rfind("inDegrees=", 0) == 0) degrees = line.substr(10) == "yes";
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
  if (cols[0].size() < 4)
    throw ScenarioError(
        fmt::format("{}: needs at least 4 rows, has {}", path.string(), cols[0].size()));
  out.in_degrees = degrees;
  return out;
}

MotFile::MotFile(const fs::path& path) : path_(path) {
  MotTable table = ReadMotTable(path);
  columns_ = table.columns;
  const bool degrees = table.in_degrees;
  const std::vector<std::vector<double>>& cols = table.values;
  std::vector<double> t = cols[0];
  const double t0 = t.front();
  for (auto& v : t) v -= t0;
  auto splines = std::make_shared<SampledMotion>(std::move(t));
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    std::vector<double> y = cols[c];
    const std::string& name = columns_[c];
    const bool translation = name.size() > 3 && name[name.size() - 3] == '_' &&
                             name[name.size() - 2] == 't' &&
                             (name.back() == 'x' || name.back() == 'y' || name.back() == 'z');
    if (degrees && !translation && c > 0) {
      for (auto& v : y) v = DegToRad(v);
    }
    splines->AddCubic(std::move(y));
  }
  splines_ = std::move(splines);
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
