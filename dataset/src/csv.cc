#include "dataset/csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <unordered_set>

namespace dataset {
namespace {

std::vector<std::string_view> SplitCommas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      break;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

}  // namespace

namespace {

enum class Parsed { kOk, kNotANumber, kOutOfRange };

Parsed ParseCell(std::string_view s, double* out) {
  if (s.empty()) return Parsed::kNotANumber;
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (lower == "nan" || lower == "+nan" || lower == "-nan") {
    *out = std::nan("");
    return Parsed::kOk;
  }
  if (lower == "inf" || lower == "+inf" || lower == "infinity") {
    *out = HUGE_VAL;
    return Parsed::kOk;
  }
  if (lower == "-inf" || lower == "-infinity") {
    *out = -HUGE_VAL;
    return Parsed::kOk;
  }
  const char* begin = s.data();
  if (*begin == '+') {
    ++begin;
    // "+", "+-1", "++1"
    if (begin == s.data() + s.size() || *begin == '-' || *begin == '+') return Parsed::kNotANumber;
  }
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(begin, end, *out);
  if (ptr != end) return Parsed::kNotANumber;
  if (ec == std::errc::result_out_of_range) return Parsed::kOutOfRange;  // 1e400, 1e-400
  return ec == std::errc() ? Parsed::kOk : Parsed::kNotANumber;
}

}  // namespace

bool ParseNumber(std::string_view s, double* out) { return ParseCell(s, out) == Parsed::kOk; }

namespace {

// "gyr_x_rad_s" -> "gyr_x" for the unit check; known unit suffixes only.
std::string Stem(const std::string& column) {
  static const char* kSuffixes[] = {"_rad_s", "_m_s2", "_uT",    "_s", "_deg", "_dps",
                                    "_g",     "_mG",   "_G",     "_T", "_nT",  "_ms",
                                    "_rad",   "_m",    "_deg_s", "_mg"};
  std::string best;
  for (const char* suf : kSuffixes) {
    const std::string s(suf);
    if (column.size() > s.size() && column.compare(column.size() - s.size(), s.size(), s) == 0) {
      const std::string stem = column.substr(0, column.size() - s.size());
      if (best.empty() || stem.size() < best.size()) best = stem;
    }
  }
  return best;
}

// Each column's own NaN rule: nan_allowed, else allow_nan_everywhere_else unless required.
std::vector<bool> NanAllowed(const std::vector<std::string>& columns, const TableRules& rules) {
  std::vector<bool> nan_ok(columns.size(), rules.allow_nan_everywhere_else);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const bool listed = std::find(rules.nan_allowed.begin(), rules.nan_allowed.end(), columns[c]) !=
                        rules.nan_allowed.end();
    const bool required =
        std::find(rules.required.begin(), rules.required.end(), columns[c]) != rules.required.end();
    if (listed) nan_ok[c] = true;
    if (required && !listed) nan_ok[c] = false;
  }
  return nan_ok;
}

// Every required column is present; one of the same stem with another unit is named as such.
void CheckRequiredColumns(const std::vector<std::string>& columns, const TableRules& rules,
                          const std::string& where) {
  for (const auto& req : rules.required) {
    if (std::find(columns.begin(), columns.end(), req) != columns.end()) continue;
    if (rules.check_units) {
      const std::string stem = Stem(req);
      for (const auto& have : columns) {
        if (!stem.empty() && Stem(have) == stem) {
          throw FormatError(fmt::format("{}: column '{}' has the wrong unit: expected '{}'", where,
                                        Shown(have, 60), req));
        }
      }
    }
    throw FormatError(fmt::format("{}: missing required column '{}'", where, req));
  }
}

}  // namespace

bool Table::Has(const std::string& column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

const std::vector<double>& Table::Col(const std::string& column) const {
  const auto it = std::find(columns.begin(), columns.end(), column);
  if (it == columns.end()) {
    throw FormatError(fmt::format("{}: missing column '{}'", path.string(), Shown(column, 60)));
  }
  return values[static_cast<std::size_t>(it - columns.begin())];
}

Table ReadTable(const std::filesystem::path& path, const TableRules& rules) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw FormatError(fmt::format("{}: is a directory, not a CSV file", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(fmt::format("{}: cannot open file", path.string()));
  Table table;
  table.path = path;
  std::string line;
  if (!std::getline(in, line))
    throw FormatError(fmt::format("{}:1: empty file (no header row)", path.string()));
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte order mark
  {
    std::unordered_set<std::string_view>
        names;  // views into `line`, unchanged in this block (no O(n^2) search)
    for (const auto cell : SplitCommas(line)) {
      const std::string_view name = Trim(cell);
      if (name.empty()) {
        throw FormatError(fmt::format("{}:1: column {}: empty column name in header", path.string(),
                                      table.columns.size() + 1));
      }
      if (!names.insert(name).second) {
        throw FormatError(
            fmt::format("{}:1: duplicate column '{}'", path.string(), Shown(name, 60)));
      }
      table.columns.emplace_back(name);
    }
  }
  CheckRequiredColumns(table.columns, rules, path.string() + ":1");
  const std::size_t ncols = table.columns.size();
  const std::vector<bool> nan_ok = NanAllowed(table.columns, rules);
  int time_col = -1;
  if (!rules.time_column.empty()) {
    const auto it = std::find(table.columns.begin(), table.columns.end(), rules.time_column);
    if (it != table.columns.end()) time_col = static_cast<int>(it - table.columns.begin());
  }
  table.values.assign(ncols, {});
  std::size_t lineno = 1;
  double prev_t = -HUGE_VAL;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty()) {
      if (in.peek() == std::char_traits<char>::eof()) break;  // trailing newline
      throw FormatError(fmt::format("{}:{}: empty row", path.string(), lineno));
    }
    const auto cells = SplitCommas(trimmed);
    if (cells.size() != ncols) {
      throw FormatError(
          fmt::format("{}:{}: row has {} cells, header has {} columns (truncated row?)",
                      path.string(), lineno, cells.size(), ncols));
    }
    for (std::size_t c = 0; c < ncols; ++c) {
      double v = 0.0;
      const std::string_view cell = Trim(cells[c]);
      const Parsed parsed = ParseCell(cell, &v);
      if (parsed != Parsed::kOk) {
        throw FormatError(fmt::format(
            "{}:{}: column '{}': value '{}' {}", path.string(), lineno, Shown(table.columns[c], 60),
            Shown(cell),
            parsed == Parsed::kOutOfRange ? "is out of the range of a double" : "is not a number"));
      }
      if (!std::isfinite(v) && !nan_ok[c]) {
        throw FormatError(fmt::format("{}:{}: column '{}': value '{}' is not finite", path.string(),
                                      lineno, Shown(table.columns[c], 60), Shown(cell)));
      }
      table.values[c].push_back(v);
    }
    if (time_col >= 0) {
      const double t = table.values[static_cast<std::size_t>(time_col)].back();
      if (!(t > prev_t)) {
        throw FormatError(fmt::format("{}:{}: column '{}': time {} does not increase (previous {})",
                                      path.string(), lineno, rules.time_column, FormatNumber(t),
                                      FormatNumber(prev_t)));
      }
      prev_t = t;
    }
  }
  if (table.rows() == 0)
    throw FormatError(fmt::format("{}:2: no data rows after the header", path.string()));
  return table;
}

void CheckTable(const Table& table, const TableRules& rules, const std::string& where) {
  std::set<std::string> names;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (table.columns[c].empty())
      throw FormatError(fmt::format("{}: column {}: empty column name", where, c + 1));
    if (!names.insert(table.columns[c]).second) {
      throw FormatError(
          fmt::format("{}: duplicate column '{}'", where, Shown(table.columns[c], 60)));
    }
  }
  CheckRequiredColumns(table.columns, rules, where);
  const std::vector<bool> nan_ok = NanAllowed(table.columns, rules);
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (nan_ok[c]) continue;
    const auto& col = table.values[c];
    for (std::size_t r = 0; r < col.size(); ++r) {
      if (!std::isfinite(col[r])) {
        throw FormatError(fmt::format("{}: row {}: column '{}': value '{}' is not finite", where,
                                      r + 1, Shown(table.columns[c], 60), FormatNumber(col[r])));
      }
    }
  }
  const auto it = std::find(table.columns.begin(), table.columns.end(), rules.time_column);
  if (!rules.time_column.empty() && it != table.columns.end()) {
    const auto& t = table.values[static_cast<std::size_t>(it - table.columns.begin())];
    for (std::size_t r = 1; r < t.size(); ++r) {
      if (!(t[r] > t[r - 1])) {
        throw FormatError(
            fmt::format("{}: row {}: column '{}': time {} does not increase (previous {})", where,
                        r + 1, rules.time_column, FormatNumber(t[r]), FormatNumber(t[r - 1])));
      }
    }
  }
  if (table.rows() == 0) throw FormatError(fmt::format("{}: no data rows", where));
}

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";  // also folds -0 so that signs of zero never change the bytes
  return fmt::format("{}", v);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns)
    : path_(path), ncols_(columns.size()) {
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw IoError(fmt::format("{}: cannot create file", path.string()));
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) header += ',';
    header += columns[i];
  }
  header += '\n';
  out_ << header;
}

void CsvWriter::Row(std::span<const double> values) {
  if (values.size() != ncols_) {
    throw std::logic_error(fmt::format("{}: row with {} values for {} columns", path_.string(),
                                       values.size(), ncols_));
  }
  line_.clear();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    line_ += FormatNumber(values[i]);
  }
  line_ += '\n';
  out_ << line_;
  ++rows_;
}

void CsvWriter::Close() {
  if (!out_.is_open()) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw IoError(fmt::format("{}: write failed", path_.string()));
}

CsvWriter::~CsvWriter() {
  if (out_.is_open()) out_.close();
}

}  // namespace dataset
