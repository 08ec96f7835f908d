// Tests of dataset/csv.h: bit-exact round trips, deterministic bytes, and the one-line errors of
// ReadTable (file, line, column and value).

#include "dataset/csv.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "dataset/test_format_error.h"
#include "test_util.h"

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;
using rfutest::FormatErrorOf;
using rfutest::Listing;
using rfutest::ReadFile;
using rfutest::WriteFile;

// Writes `content` to <tmp>/<name> and returns the ReadTable error message.
std::string ReadError(const rfutest::TempDir& tmp, const std::string& name,
                      const std::string& content, const dataset::TableRules& rules = {}) {
  const fs::path p = tmp / name;
  WriteFile(p, content);
  const std::string msg = FormatErrorOf([&] { dataset::ReadTable(p, rules); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "error message is not one line: " << msg;
  return msg;
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

const std::vector<double>& AwkwardValues() {
  static const std::vector<double> v = {
      0.1,
      1.0 / 3.0,
      1e-300,
      -2.5e17,
      std::numeric_limits<double>::max(),
      -std::numeric_limits<double>::max(),
      std::numeric_limits<double>::denorm_min(),  // smallest denormal
      2.2250738585072009e-308,                    // largest denormal
      std::numeric_limits<double>::min(),         // smallest normal
      std::numeric_limits<double>::epsilon(),
      123456789.123456789,
      -0.30000000000000004,
      9007199254740993.0,  // 2^53 + 1 (rounds to 2^53)
      5e-324 * 3,
      1.0,
      -7.0,
  };
  return v;
}

// ---------------------------------------------------------------------------------------------------
// FormatNumber

TEST(FormatNumber, SpecialValues) {
  EXPECT_EQ(dataset::FormatNumber(-0.0), "0");
  EXPECT_EQ(dataset::FormatNumber(0.0), "0");
  EXPECT_EQ(dataset::FormatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(dataset::FormatNumber(-std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(dataset::FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(dataset::FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(FormatNumber, ShortestForm) {
  EXPECT_EQ(dataset::FormatNumber(0.1), "0.1");
  EXPECT_EQ(dataset::FormatNumber(1.0), "1");
  EXPECT_EQ(dataset::FormatNumber(-7.0), "-7");
  EXPECT_EQ(dataset::FormatNumber(0.0035), "0.0035");
  EXPECT_EQ(dataset::FormatNumber(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(dataset::FormatNumber(-0.30000000000000004), "-0.30000000000000004");
}

TEST(FormatNumber, ReadsBackBitExact) {
  for (const double v : AwkwardValues()) {
    const std::string s = dataset::FormatNumber(v);
    EXPECT_EQ(s.find(','), std::string::npos) << s;
    EXPECT_EQ(Bits(std::strtod(s.c_str(), nullptr)), Bits(v)) << "value " << s;
  }
}

// ---------------------------------------------------------------------------------------------------
// CsvWriter -> ReadTable

TEST(CsvRoundTrip, AwkwardDoublesAreBitExact) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "values.csv";
  const auto& values = AwkwardValues();
  {
    dataset::CsvWriter w(p, {"t_s", "v", "neg"});
    for (std::size_t i = 0; i < values.size(); ++i) {
      w.Row({static_cast<double>(i) * 0.0035, values[i], -values[i]});
    }
    EXPECT_EQ(w.rows(), values.size());
    w.Close();
  }
  const dataset::Table t = dataset::ReadTable(p);
  EXPECT_EQ(t.path, p);
  EXPECT_THAT(t.columns, ElementsAre("t_s", "v", "neg"));
  ASSERT_EQ(t.rows(), values.size());
  ASSERT_EQ(t.values.size(), 3u);
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(Bits(t.Col("t_s")[i]), Bits(static_cast<double>(i) * 0.0035)) << "row " << i;
    EXPECT_EQ(Bits(t.Col("v")[i]), Bits(values[i]))
        << "row " << i << ": " << dataset::FormatNumber(values[i]);
    EXPECT_EQ(Bits(t.Col("neg")[i]), Bits(-values[i])) << "row " << i;
  }
}

TEST(CsvRoundTrip, NegativeZeroAndNan) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "z.csv";
  {
    dataset::CsvWriter w(p, {"t_s", "a", "b"});
    w.Row({0.0, -0.0, std::numeric_limits<double>::quiet_NaN()});
    w.Row({1.0, 0.0, 2.0});
    w.Close();
  }
  EXPECT_EQ(ReadFile(p), "t_s,a,b\n0,0,nan\n1,0,2\n");
  dataset::TableRules rules;
  rules.nan_allowed = {"b"};
  const dataset::Table t = dataset::ReadTable(p, rules);
  EXPECT_EQ(t.Col("a")[0], 0.0);
  EXPECT_TRUE(std::isnan(t.Col("b")[0]));
  EXPECT_EQ(t.Col("b")[1], 2.0);
}

TEST(CsvWriter, SameValuesGiveSameBytes) {
  rfutest::TempDir tmp;
  auto write = [](const fs::path& p) {
    dataset::CsvWriter w(p, {"t_s", "x", "y"});
    double t = 0.0;
    for (const double v : AwkwardValues()) {
      w.Row({t, v, v * 0.5});
      t += 0.0035;
    }
    w.Row({t, -0.0, std::numeric_limits<double>::quiet_NaN()});
    w.Close();
  };
  write(tmp / "a.csv");
  write(tmp / "b.csv");
  const std::string a = ReadFile(tmp / "a.csv");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, ReadFile(tmp / "b.csv"));
  // Rewriting the same file gives the same bytes, too (truncates, does not append).
  write(tmp / "a.csv");
  EXPECT_EQ(a, ReadFile(tmp / "a.csv"));
}

TEST(CsvWriter, ExactBytes) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "exact.csv";
  dataset::CsvWriter w(p, {"t_s", "gyr_x_rad_s"});
  w.Row({0.0, 0.1});
  w.Row({0.0035, 1.0 / 3.0});
  w.Close();
  EXPECT_EQ(ReadFile(p), "t_s,gyr_x_rad_s\n0,0.1\n0.0035,0.3333333333333333\n");
}

TEST(CsvWriter, RowWithWrongNumberOfValuesThrows) {
  rfutest::TempDir tmp;
  dataset::CsvWriter w(tmp / "w.csv", {"t_s", "a"});
  EXPECT_THROW(w.Row({1.0}), std::logic_error);
  EXPECT_THROW(w.Row({1.0, 2.0, 3.0}), std::logic_error);
  EXPECT_EQ(w.rows(), 0u);
}

TEST(CsvWriter, CannotCreateFileIsIoError) {
  rfutest::TempDir tmp;
  EXPECT_THROW(dataset::CsvWriter(tmp / "no_such_dir" / "x.csv", {"t_s"}), dataset::IoError);
}

// ---------------------------------------------------------------------------------------------------
// ReadTable: accepted inputs

TEST(ReadTable, PlainTable) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "p.csv", "t_s,a,b\n0,1.5,-2\n0.5,3e2,+4\n");
  const dataset::Table t = dataset::ReadTable(tmp / "p.csv");
  EXPECT_THAT(t.columns, ElementsAre("t_s", "a", "b"));
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_TRUE(t.Has("a"));
  EXPECT_FALSE(t.Has("c"));
  EXPECT_THAT(t.Col("t_s"), ElementsAre(0.0, 0.5));
  EXPECT_THAT(t.Col("a"), ElementsAre(1.5, 300.0));
  EXPECT_THAT(t.Col("b"), ElementsAre(-2.0, 4.0));
}

TEST(ReadTable, CrlfLineEndings) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "crlf.csv", "t_s,a,b\r\n0,1,2\r\n1,3,4\r\n");
  const dataset::Table t = dataset::ReadTable(tmp / "crlf.csv");
  EXPECT_THAT(t.columns, ElementsAre("t_s", "a", "b"));
  EXPECT_THAT(t.Col("t_s"), ElementsAre(0.0, 1.0));
  EXPECT_THAT(t.Col("b"), ElementsAre(2.0, 4.0));
}

TEST(ReadTable, Utf8Bom) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "bom.csv", "\xEF\xBB\xBFt_s,a\n0,1\n1,2\n");
  dataset::TableRules rules;
  rules.required = {"t_s", "a"};
  const dataset::Table t = dataset::ReadTable(tmp / "bom.csv", rules);
  EXPECT_THAT(t.columns, ElementsAre("t_s", "a"));  // the BOM is not part of the first name
  EXPECT_THAT(t.Col("t_s"), ElementsAre(0.0, 1.0));
}

TEST(ReadTable, BomAndCrlfTogether) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "both.csv", "\xEF\xBB\xBFt_s,a\r\n0,1\r\n1,2\r\n");
  dataset::TableRules rules;
  rules.required = {"t_s", "a"};
  const dataset::Table t = dataset::ReadTable(tmp / "both.csv", rules);
  EXPECT_THAT(t.columns, ElementsAre("t_s", "a"));
  EXPECT_THAT(t.Col("a"), ElementsAre(1.0, 2.0));
}

TEST(ReadTable, NoTrailingNewline) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "nonl.csv", "t_s,a\n0,1\n1,2");
  const dataset::Table t = dataset::ReadTable(tmp / "nonl.csv");
  EXPECT_THAT(t.Col("a"), ElementsAre(1.0, 2.0));
}

TEST(ReadTable, NanAllowedInNanAllowedColumns) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "n.csv", "t_s,ref_qw,a\n0,nan,1\n1,0.5,2\n2,NaN,3\n");
  dataset::TableRules rules;
  rules.nan_allowed = {"ref_qw"};
  const dataset::Table t = dataset::ReadTable(tmp / "n.csv", rules);
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_TRUE(std::isnan(t.Col("ref_qw")[0]));
  EXPECT_EQ(t.Col("ref_qw")[1], 0.5);
  EXPECT_TRUE(std::isnan(t.Col("ref_qw")[2]));
}

TEST(ReadTable, AllowNanEverywhereElse) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "n.csv", "t_s,a\n0,nan\n1,inf\n");
  dataset::TableRules rules;
  rules.allow_nan_everywhere_else = true;
  const dataset::Table t = dataset::ReadTable(tmp / "n.csv", rules);
  EXPECT_TRUE(std::isnan(t.Col("a")[0]));
  EXPECT_TRUE(std::isinf(t.Col("a")[1]));
}

TEST(ReadTable, TimeCheckCanBeSwitchedOff) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "t.csv", "t_s,a\n1,1\n0,2\n");
  dataset::TableRules rules;
  rules.time_column = "";
  EXPECT_THAT(dataset::ReadTable(tmp / "t.csv", rules).Col("t_s"), ElementsAre(1.0, 0.0));
}

TEST(ReadTable, OtherTimeColumn) {
  rfutest::TempDir tmp;
  const std::string msg = [&] {
    dataset::TableRules rules;
    rules.time_column = "time";
    return ReadError(tmp, "tc.csv", "time,a\n0,1\n0,2\n", rules);
  }();
  EXPECT_THAT(msg, HasSubstr((tmp / "tc.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("'time'"));
}

TEST(Table, ColOfMissingColumnNamesFileAndColumn) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "c.csv", "t_s,a\n0,1\n");
  const dataset::Table t = dataset::ReadTable(tmp / "c.csv");
  const std::string msg = FormatErrorOf([&] { t.Col("gyr_x_rad_s"); });
  EXPECT_THAT(msg, HasSubstr((tmp / "c.csv").string()));
  EXPECT_THAT(msg, HasSubstr("'gyr_x_rad_s'"));
}

// ---------------------------------------------------------------------------------------------------
// ReadTable: rejected inputs. Each message names the file and line as "file:LINE:", the column and
// the offending value.

TEST(ReadTableError, MissingRequiredColumn) {
  rfutest::TempDir tmp;
  dataset::TableRules rules;
  rules.required = {"t_s", "a", "b"};
  const std::string msg = ReadError(tmp, "m.csv", "t_s,a\n0,1\n", rules);
  EXPECT_THAT(msg, HasSubstr((tmp / "m.csv").string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("missing required column 'b'"));
}

TEST(ReadTableError, WrongUnit) {
  rfutest::TempDir tmp;
  dataset::TableRules rules;
  rules.required = {"t_s", "gyr_x_rad_s"};
  const std::string msg = ReadError(tmp, "u.csv", "t_s,gyr_x_dps\n0,1\n", rules);
  EXPECT_THAT(msg, HasSubstr((tmp / "u.csv").string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("wrong unit"));
  EXPECT_THAT(msg, HasSubstr("'gyr_x_dps'"));
  EXPECT_THAT(msg, HasSubstr("'gyr_x_rad_s'"));
}

TEST(ReadTableError, WrongUnitOfTimeAndField) {
  rfutest::TempDir tmp;
  dataset::TableRules rules;
  rules.required = {"t_s", "mag_x_uT"};
  std::string msg = ReadError(tmp, "t.csv", "t_ms,mag_x_uT\n0,1\n", rules);
  EXPECT_THAT(msg, HasSubstr("wrong unit"));
  EXPECT_THAT(msg, HasSubstr("'t_ms'"));
  EXPECT_THAT(msg, HasSubstr("'t_s'"));
  msg = ReadError(tmp, "m.csv", "t_s,mag_x_mG\n0,1\n", rules);
  EXPECT_THAT(msg, HasSubstr("wrong unit"));
  EXPECT_THAT(msg, HasSubstr("'mag_x_mG'"));
  EXPECT_THAT(msg, HasSubstr("'mag_x_uT'"));
}

TEST(ReadTableError, NoUnitCheckGivesPlainMissingColumn) {
  rfutest::TempDir tmp;
  dataset::TableRules rules;
  rules.required = {"gyr_x_rad_s"};
  rules.check_units = false;
  const std::string msg = ReadError(tmp, "u.csv", "t_s,gyr_x_dps\n0,1\n", rules);
  EXPECT_THAT(msg, HasSubstr((tmp / "u.csv").string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("missing required column 'gyr_x_rad_s'"));
  EXPECT_THAT(msg, ::testing::Not(HasSubstr("wrong unit")));
}

TEST(ReadTableError, TruncatedRow) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "tr.csv", "t_s,a,b\n0,1,2\n1,2\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "tr.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("2 cells"));
  EXPECT_THAT(msg, HasSubstr("3 columns"));
}

TEST(ReadTableError, RowWithTooManyCells) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "long.csv", "t_s,a\n0,1\n1,2,3\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "long.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("3 cells"));
  EXPECT_THAT(msg, HasSubstr("2 columns"));
}

TEST(ReadTableError, NonNumericCell) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "nn.csv", "t_s,a,b\n0,1,2\n1,2,abc\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "nn.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("column 'b'"));
  EXPECT_THAT(msg, HasSubstr("'abc'"));
  EXPECT_THAT(msg, HasSubstr("not a number"));
}

TEST(ReadTableError, PartlyNumericAndEmptyCells) {
  rfutest::TempDir tmp;
  std::string msg = ReadError(tmp, "p.csv", "t_s,a\n0,1.5x\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "p.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("'1.5x'"));
  msg = ReadError(tmp, "e.csv", "t_s,a\n0,\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "e.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("column 'a'"));
  msg = ReadError(tmp, "comma.csv", "t_s,a\n0,1\n1,\"2,5\"\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "comma.csv").string() + ":3:"));
  msg = ReadError(tmp, "decimal.csv", "t_s,a\n0,1\n1,2;5\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "decimal.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("'2;5'"));
}

// A sign may appear once: "+-1" and "-+1" are not numbers.
TEST(ReadTableError, DoubleSignIsNotANumber) {
  rfutest::TempDir tmp;
  std::string msg = ReadError(tmp, "pm.csv", "t_s,a\n0,+-1\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "pm.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("'+-1'"));
  msg = ReadError(tmp, "mp.csv", "t_s,a\n0,-+1\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "mp.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("'-+1'"));
}

TEST(ReadTableError, LineNumberAfterManyRows) {
  rfutest::TempDir tmp;
  std::ostringstream s;
  s << "t_s,a\n";
  for (int i = 0; i < 1000; ++i) s << i << ",1\n";
  s << "1000,oops\n";  // line 1002
  const std::string msg = ReadError(tmp, "many.csv", s.str());
  EXPECT_THAT(msg, HasSubstr((tmp / "many.csv").string() + ":1002:"));
  EXPECT_THAT(msg, HasSubstr("'oops'"));
}

TEST(ReadTableError, NanWhereNotAllowed) {
  rfutest::TempDir tmp;
  dataset::TableRules rules;
  rules.nan_allowed = {"b"};
  const std::string msg = ReadError(tmp, "nan.csv", "t_s,a,b\n0,1,nan\n1,nan,2\n", rules);
  EXPECT_THAT(msg, HasSubstr((tmp / "nan.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("column 'a'"));
  EXPECT_THAT(msg, HasSubstr("'nan'"));
  EXPECT_THAT(msg, HasSubstr("not finite"));
}

TEST(ReadTableError, InfWhereNotAllowed) {
  rfutest::TempDir tmp;
  std::string msg = ReadError(tmp, "inf.csv", "t_s,a\n0,1\n1,inf\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "inf.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("column 'a'"));
  EXPECT_THAT(msg, HasSubstr("'inf'"));
  EXPECT_THAT(msg, HasSubstr("not finite"));
  msg = ReadError(tmp, "ninf.csv", "t_s,a\n0,-inf\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "ninf.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("'-inf'"));
  // Overflowing literals are not silently turned into infinity either.
  msg = ReadError(tmp, "big.csv", "t_s,a\n0,1e999\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "big.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("'1e999'"));
}

TEST(ReadTableError, NanInRequiredColumnEvenIfAllowedElsewhere) {
  rfutest::TempDir tmp;
  dataset::TableRules rules;
  rules.required = {"t_s", "a"};
  rules.allow_nan_everywhere_else = true;
  const std::string msg = ReadError(tmp, "rq.csv", "t_s,a,extra\n0,1,nan\n1,nan,nan\n", rules);
  EXPECT_THAT(msg, HasSubstr((tmp / "rq.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("column 'a'"));
  EXPECT_THAT(msg, HasSubstr("'nan'"));
}

TEST(ReadTableError, DecreasingTimestamps) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "dec.csv", "t_s,a\n0,1\n0.2,1\n0.1,1\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "dec.csv").string() + ":4:"));
  EXPECT_THAT(msg, HasSubstr("'t_s'"));
  EXPECT_THAT(msg, HasSubstr("0.1"));
  EXPECT_THAT(msg, HasSubstr("0.2"));
  EXPECT_THAT(msg, HasSubstr("does not increase"));
}

TEST(ReadTableError, DuplicateTimestamps) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "dup.csv", "t_s,a\n0,1\n0.0035,1\n0.0035,2\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "dup.csv").string() + ":4:"));
  EXPECT_THAT(msg, HasSubstr("'t_s'"));
  EXPECT_THAT(msg, HasSubstr("0.0035"));
  EXPECT_THAT(msg, HasSubstr("does not increase"));
}

TEST(ReadTableError, DuplicateColumnNames) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "dc.csv", "t_s,a,b,a\n0,1,2,3\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "dc.csv").string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("duplicate column 'a'"));
}

TEST(ReadTableError, EmptyColumnName) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "ec.csv", "t_s,,b\n0,1,2\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "ec.csv").string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("empty column name"));
}

TEST(ReadTableError, EmptyFile) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "empty.csv", "");
  EXPECT_THAT(msg, HasSubstr((tmp / "empty.csv").string()));
  EXPECT_THAT(msg, HasSubstr("empty file"));
}

TEST(ReadTableError, HeaderOnly) {
  rfutest::TempDir tmp;
  std::string msg = ReadError(tmp, "header.csv", "t_s,a\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "header.csv").string()));
  EXPECT_THAT(msg, HasSubstr("no data rows"));
  msg = ReadError(tmp, "header_nonl.csv", "t_s,a");
  EXPECT_THAT(msg, HasSubstr((tmp / "header_nonl.csv").string()));
  EXPECT_THAT(msg, HasSubstr("no data rows"));
}

TEST(ReadTableError, EmptyRowInTheMiddle) {
  rfutest::TempDir tmp;
  const std::string msg = ReadError(tmp, "gap.csv", "t_s,a\n0,1\n\n1,2\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "gap.csv").string() + ":3:"));
  EXPECT_THAT(msg, HasSubstr("empty row"));
}

TEST(ReadTableError, MissingFile) {
  rfutest::TempDir tmp;
  const std::string msg = FormatErrorOf([&] { dataset::ReadTable(tmp / "absent.csv"); });
  EXPECT_THAT(msg, HasSubstr((tmp / "absent.csv").string()));
  EXPECT_THAT(msg, HasSubstr("cannot open"));
}

TEST(ReadTableError, LongValueIsShortenedInTheMessage) {
  rfutest::TempDir tmp;
  const std::string junk(500, 'x');
  const std::string msg = ReadError(tmp, "long.csv", "t_s,a\n0," + junk + "\n");
  EXPECT_THAT(msg, HasSubstr((tmp / "long.csv").string() + ":2:"));
  EXPECT_THAT(msg, HasSubstr("xxxxxxxxxx"));
  EXPECT_LT(msg.size(), 300u) << msg;
}

// ---------------------------------------------------------------------------------------------------
// Robustness (docs/robustness.md): what the bad-input catalogue and the fuzzers found

TEST(ReadTableError, OutOfRangeLiteralIsNamedAsSuch) {
  rfutest::TempDir tmp;
  std::string msg = ReadError(tmp, "big.csv", "t_s,a\n0,1e400\n");
  EXPECT_THAT(msg, HasSubstr("column 'a': value '1e400' is out of the range of a double"));
  msg = ReadError(tmp, "tiny.csv", "t_s,a\n0,-1e-400\n");
  EXPECT_THAT(msg, HasSubstr("value '-1e-400' is out of the range of a double"));
  // The smallest denormal still reads (FormatNumber writes it).
  WriteFile(tmp / "denorm.csv", "t_s,a\n0,5e-324\n");
  EXPECT_EQ(dataset::ReadTable(tmp / "denorm.csv").Col("a")[0],
            std::numeric_limits<double>::denorm_min());
}

TEST(ReadTableError, ControlCharactersAreEscapedSoTheMessageStaysOneLine) {
  rfutest::TempDir tmp;
  std::string nul = "t_s,a\n0,1";
  nul += '\0';
  nul += "2\n";
  std::string msg = ReadError(tmp, "nul.csv", nul);
  EXPECT_THAT(msg, HasSubstr("value '1\\x002'"));
  msg = ReadError(tmp, "cr.csv", "t_s,a\n0,1\r2\n");
  EXPECT_THAT(msg, HasSubstr("value '1\\r2'"));
  msg = ReadError(tmp, "col.csv",
                  "t_s,a\x01"
                  "b\n0,x\n");
  EXPECT_THAT(msg, HasSubstr("column 'a\\x01b'"));
}

TEST(ReadTableError, LongColumnNamesAreShortenedInTheMessage) {
  rfutest::TempDir tmp;
  const std::string name(5000, 'c');
  const std::string msg = ReadError(tmp, "longname.csv", "t_s," + name + "," + name + "\n0,1,2\n");
  EXPECT_THAT(msg, HasSubstr("duplicate column 'cccc"));
  EXPECT_LT(msg.size(), 300u) << msg;
}

TEST(ReadTableError, ManyColumnsAreReadWithoutQuadraticCost) {
  // 100000 distinct names used to be checked pairwise for duplicates (5e9 comparisons).
  rfutest::TempDir tmp;
  std::string header = "t_s", row = "0";
  for (int i = 0; i < 100000; ++i) {
    header += ",c" + std::to_string(i);
    row += ",1";
  }
  WriteFile(tmp / "wide.csv", header + "\n" + row + "\n");
  const auto t = dataset::ReadTable(tmp / "wide.csv");
  EXPECT_EQ(t.columns.size(), 100001u);
  const std::string msg = ReadError(tmp, "wide_dup.csv", header + ",c99999\n" + row + ",1\n");
  EXPECT_THAT(msg, HasSubstr("duplicate column 'c99999'"));
}

TEST(ReadTableError, ADirectoryIsNotAFile) {
  rfutest::TempDir tmp;
  fs::create_directories(tmp / "imu.csv");
  const std::string msg = FormatErrorOf([&] { dataset::ReadTable(tmp / "imu.csv"); });
  EXPECT_THAT(msg, HasSubstr((tmp / "imu.csv").string() + ": is a directory"));
}

TEST(OneLine, EscapesControlCharactersOnly) {
  EXPECT_EQ(dataset::OneLine("a\nb\rc\td"), "a\\nb\\rc\\td");
  EXPECT_EQ(dataset::OneLine(std::string("\0\x1f\x7f", 3)), "\\x00\\x1f\\x7f");
  EXPECT_EQ(dataset::OneLine("µT, ° and ünïcode"), "µT, ° and ünïcode");
  EXPECT_EQ(dataset::Shown("abcdef", 3), "abc...");
  EXPECT_EQ(dataset::Shown("abc", 3), "abc");
  EXPECT_EQ(std::string(dataset::FormatError("x\ny").what()), "x\\ny");
  // Bytes that are not UTF-8 are escaped too: a message is always valid text.
  EXPECT_EQ(dataset::OneLine("a\xd6"
                             "b\xff\xe2\x82"),
            "a\\xd6b\\xff\\xe2\\x82");
  EXPECT_EQ(dataset::OneLine("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_TRUE(dataset::ValidUtf8("µT \xf0\x9f\x98\x80"));
  EXPECT_FALSE(dataset::ValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(dataset::ValidUtf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_EQ(std::string(dataset::IoError("x\ny").what()), "x\\ny");
}

}  // namespace
