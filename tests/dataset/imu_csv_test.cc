// Tests of dataset/imu_csv.h: BROAD-style files are read as they are, values land in the right
// vector components, round trips are exact, and bad IMU files get one-line errors naming file,
// line, column, value.

#include "dataset/imu_csv.h"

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

constexpr const char* kBroadHeader =
    "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_y_uT,"
    "mag_z_uT,"
    "ref_qw,ref_qx,ref_qy,ref_qz,movement";

std::string ImuReadError(const fs::path& p, const std::string& content) {
  WriteFile(p, content);
  const std::string msg = FormatErrorOf([&] { dataset::ReadImuCsv(p); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "error message is not one line: " << msg;
  return msg;
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// A BROAD-like recording: row i has t = i * 0.0035 written as BROAD writes it, distinct values per
// component (gyr 0.1i+{1,2,3}e-3 ..., acc, mag), the reference quaternion lost (nan) in rows 2
// and 3.
struct BroadRow {
  const char* t;
  double t_value;
};
const std::vector<BroadRow>& BroadTimes() {
  static const std::vector<BroadRow> rows = {{"0", 0.0},       {"0.0035", 0.0035},
                                             {"0.007", 0.007}, {"0.0105", 0.0105},
                                             {"0.014", 0.014}, {"0.0175", 0.0175}};
  return rows;
}

std::string BroadCsv() {
  std::ostringstream s;
  s << kBroadHeader << "\n";
  const auto& rows = BroadTimes();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    s << rows[i].t << ',' << "-0.00" << i + 1 << ",0.02" << i << ",0.3" << i  // gyr x, y, z
      << ",-0.236187" << i << ",-0.3631649,9.91931" << i                      // acc x, y, z
      << ",0.222606" << i << ",15.82182,-38.3378" << i;                       // mag x, y, z
    if (i == 2 || i == 3) {
      s << ",nan,nan,nan,nan";
    } else {
      s << ",0.9997327,-0.01964271,0.01212263,-0.00128893" << i;
    }
    s << ',' << (i >= 4 ? 1 : 0) << "\n";
  }
  return s.str();
}

TEST(ReadImuCsv, BroadLayoutWithExtraColumns) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "01_undisturbed_slow_rotation_A.csv";
  WriteFile(p, BroadCsv());
  const dataset::ImuRecording rec = dataset::ReadImuCsv(p);
  const auto& rows = BroadTimes();
  const std::size_t n = rows.size();
  ASSERT_EQ(rec.imu.size(), n);
  ASSERT_EQ(rec.imu.gyr.size(), n);
  ASSERT_EQ(rec.imu.acc.size(), n);
  ASSERT_EQ(rec.imu.mag_uT.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    const double k = static_cast<double>(i);
    EXPECT_EQ(Bits(rec.imu.t_s[i]), Bits(rows[i].t_value));
    EXPECT_DOUBLE_EQ(rec.imu.gyr[i].x(), -0.001 * (k + 1));
    EXPECT_DOUBLE_EQ(rec.imu.gyr[i].y(), 0.02 + 0.001 * k);
    EXPECT_DOUBLE_EQ(rec.imu.gyr[i].z(), 0.3 + 0.01 * k);
    EXPECT_DOUBLE_EQ(rec.imu.acc[i].x(), -(0.2361870 + 1e-7 * k));
    EXPECT_DOUBLE_EQ(rec.imu.acc[i].y(), -0.3631649);
    EXPECT_DOUBLE_EQ(rec.imu.acc[i].z(), 9.919310 + 1e-6 * k);
    EXPECT_DOUBLE_EQ(rec.imu.mag_uT[i].x(), 0.2226060 + 1e-7 * k);
    EXPECT_DOUBLE_EQ(rec.imu.mag_uT[i].y(), 15.82182);
    EXPECT_DOUBLE_EQ(rec.imu.mag_uT[i].z(), -(38.33780 + 1e-5 * k));
  }
  // Exactly the five extra columns, nothing of the ten IMU columns.
  std::vector<std::string> extra_names;
  for (const auto& [name, values] : rec.extra) {
    extra_names.push_back(name);
    EXPECT_EQ(values.size(), n) << name;
  }
  EXPECT_THAT(extra_names,
              ::testing::UnorderedElementsAre("ref_qw", "ref_qx", "ref_qy", "ref_qz", "movement"));
  for (const char* q : {"ref_qw", "ref_qx", "ref_qy", "ref_qz"}) {
    const auto& v = rec.extra.at(q);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(std::isnan(v[i]), i == 2 || i == 3) << q << " row " << i;
    }
  }
  EXPECT_DOUBLE_EQ(rec.extra.at("ref_qw")[0], 0.9997327);
  EXPECT_DOUBLE_EQ(rec.extra.at("ref_qx")[1], -0.01964271);
  EXPECT_DOUBLE_EQ(rec.extra.at("ref_qz")[5], -0.001288935);
  EXPECT_THAT(rec.extra.at("movement"), ElementsAre(0, 0, 0, 0, 1, 1));
}

TEST(ReadImuCsv, BroadLayoutWithCrlfAndBom) {
  rfutest::TempDir tmp;
  std::string csv = BroadCsv();
  std::string crlf = "\xEF\xBB\xBF";
  for (const char c : csv) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  WriteFile(tmp / "win.csv", crlf);
  const dataset::ImuRecording rec = dataset::ReadImuCsv(tmp / "win.csv");
  EXPECT_EQ(rec.imu.size(), BroadTimes().size());
  EXPECT_EQ(rec.extra.size(), 5u);
  EXPECT_DOUBLE_EQ(rec.imu.mag_uT[5].z(), -38.33785);
}

// A real BROAD recording (converted to CSV, docs/filters.md) where the environment names a folder
// of them: RFULAB_BROAD_DIR. The project ships none (BROAD is CC BY 4.0 but not ours to
// redistribute in the tests).
TEST(ReadImuCsv, RealBroadFileIfPresent) {
  const char* env = std::getenv("RFULAB_BROAD_DIR");
  if (env == nullptr || *env == '\0') GTEST_SKIP() << "RFULAB_BROAD_DIR not set";
  const fs::path p = fs::path(env) / "01_undisturbed_slow_rotation_A.csv";
  if (!fs::exists(p)) GTEST_SKIP() << p << " not found";
  const dataset::ImuRecording rec = dataset::ReadImuCsv(p);
  ASSERT_GT(rec.imu.size(), 1000u);
  EXPECT_EQ(rec.imu.t_s[0], 0.0);
  EXPECT_EQ(rec.imu.t_s[1], 0.0035);
  EXPECT_DOUBLE_EQ(rec.imu.acc[0].z(), 9.919315);
  EXPECT_DOUBLE_EQ(rec.imu.mag_uT[0].y(), 15.82182);
  ASSERT_TRUE(rec.extra.count("ref_qw"));
  std::size_t nans = 0;
  for (const double v : rec.extra.at("ref_qw")) nans += std::isnan(v) ? 1 : 0;
  EXPECT_GT(nans, 0u);
}

rfu::ImuSeries AwkwardSeries() {
  rfu::ImuSeries s;
  const double d = std::numeric_limits<double>::denorm_min();
  const double big = std::numeric_limits<double>::max();
  const std::vector<double> vals = {0.1, 1.0 / 3.0, 1e-300, -2.5e17,   big,
                                    d,   -d,        9.81,   -38.33789, 1e-7};
  for (std::size_t i = 0; i < 7; ++i) {
    s.t_s.push_back(0.0035 * static_cast<double>(i) + 12.5);
    auto v = [&](std::size_t k) { return vals[(i + k) % vals.size()]; };
    s.gyr.emplace_back(v(0), v(1), v(2));
    s.acc.emplace_back(v(3), v(4), v(5));
    s.mag_uT.emplace_back(v(6), v(7), v(8));
  }
  return s;
}

TEST(ImuCsvRoundTrip, Exact) {
  rfutest::TempDir tmp;
  const rfu::ImuSeries s = AwkwardSeries();
  dataset::WriteImuCsv(tmp / "imu.csv", s);
  const dataset::ImuRecording rec = dataset::ReadImuCsv(tmp / "imu.csv");
  EXPECT_TRUE(rec.extra.empty());
  ASSERT_EQ(rec.imu.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    EXPECT_EQ(Bits(rec.imu.t_s[i]), Bits(s.t_s[i]));
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(Bits(rec.imu.gyr[i][k]), Bits(s.gyr[i][k])) << "gyr " << k;
      EXPECT_EQ(Bits(rec.imu.acc[i][k]), Bits(s.acc[i][k])) << "acc " << k;
      EXPECT_EQ(Bits(rec.imu.mag_uT[i][k]), Bits(s.mag_uT[i][k])) << "mag " << k;
    }
  }
}

TEST(WriteImuCsv, HeaderAndComponentOrder) {
  rfutest::TempDir tmp;
  rfu::ImuSeries s;
  s.t_s = {0.0, 0.0035};
  s.gyr = {rfu::Vec3(1, 2, 3), rfu::Vec3(-1, -2, -3)};
  s.acc = {rfu::Vec3(4, 5, 6), rfu::Vec3(0.1, 0.2, 0.3)};
  s.mag_uT = {rfu::Vec3(7, 8, 9), rfu::Vec3(10, 20, 30)};
  dataset::WriteImuCsv(tmp / "imu.csv", s);
  EXPECT_EQ(ReadFile(tmp / "imu.csv"),
            "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_"
            "y_uT,mag_z_uT\n"
            "0,1,2,3,4,5,6,7,8,9\n"
            "0.0035,-1,-2,-3,0.1,0.2,0.3,10,20,30\n");
  // Same series, same bytes.
  dataset::WriteImuCsv(tmp / "imu2.csv", s);
  EXPECT_EQ(ReadFile(tmp / "imu.csv"), ReadFile(tmp / "imu2.csv"));
}

TEST(ReadImuCsv, ColumnsInAnyOrder) {
  rfutest::TempDir tmp;
  WriteFile(tmp / "shuffled.csv",
            "mag_z_uT,mag_y_uT,mag_x_uT,acc_z_m_s2,acc_y_m_s2,acc_x_m_s2,gyr_z_rad_s,gyr_y_rad_s,"
            "gyr_x_rad_s,t_s\n"
            "9,8,7,6,5,4,3,2,1,0.5\n");
  const dataset::ImuRecording rec = dataset::ReadImuCsv(tmp / "shuffled.csv");
  ASSERT_EQ(rec.imu.size(), 1u);
  EXPECT_EQ(rec.imu.t_s[0], 0.5);
  EXPECT_TRUE(rfutest::VecNear(rec.imu.gyr[0], rfu::Vec3(1, 2, 3), 0.0));
  EXPECT_TRUE(rfutest::VecNear(rec.imu.acc[0], rfu::Vec3(4, 5, 6), 0.0));
  EXPECT_TRUE(rfutest::VecNear(rec.imu.mag_uT[0], rfu::Vec3(7, 8, 9), 0.0));
}

// ---------------------------------------------------------------------------------------------------
// Rejected IMU files

TEST(ReadImuCsvError, NanInGyroColumn) {
  rfutest::TempDir tmp;
  std::string csv = BroadCsv();
  // Row 3 (line 4): gyr_y "0.022" -> "nan".
  const std::string needle = "0.007,-0.003,0.022,";
  const auto pos = csv.find(needle);
  ASSERT_NE(pos, std::string::npos);
  csv.replace(pos, needle.size(), "0.007,-0.003,nan,");
  const fs::path p = tmp / "nan_gyr.csv";
  const std::string msg = ImuReadError(p, csv);
  EXPECT_THAT(msg, HasSubstr(p.string() + ":4:"));
  EXPECT_THAT(msg, HasSubstr("column 'gyr_y_rad_s'"));
  EXPECT_THAT(msg, HasSubstr("'nan'"));
}

TEST(ReadImuCsvError, NanInEveryImuColumnIsRejected) {
  rfutest::TempDir tmp;
  for (std::size_t c = 0; c < dataset::kImuColumns.size(); ++c) {
    std::string header, row;
    for (std::size_t k = 0; k < dataset::kImuColumns.size(); ++k) {
      if (k > 0) {
        header += ',';
        row += ',';
      }
      header += dataset::kImuColumns[k];
      row += k == c ? "nan" : "1";
    }
    const fs::path p = tmp / ("nan_" + std::to_string(c) + ".csv");
    const std::string msg = ImuReadError(p, header + "\n" + row + "\n");
    EXPECT_THAT(msg, HasSubstr(p.string() + ":2:"));
    EXPECT_THAT(msg, HasSubstr(std::string("'") + dataset::kImuColumns[c] + "'"));
  }
}

TEST(ReadImuCsvError, WrongGyroUnit) {
  rfutest::TempDir tmp;
  std::string csv = BroadCsv();
  csv.replace(csv.find("gyr_x_rad_s"), 11, "gyr_x_dps");
  const fs::path p = tmp / "dps.csv";
  const std::string msg = ImuReadError(p, csv);
  EXPECT_THAT(msg, HasSubstr(p.string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("wrong unit"));
  EXPECT_THAT(msg, HasSubstr("'gyr_x_dps'"));
  EXPECT_THAT(msg, HasSubstr("'gyr_x_rad_s'"));
}

TEST(ReadImuCsvError, MissingMagnetometerColumn) {
  rfutest::TempDir tmp;
  const fs::path p = tmp / "nomag.csv";
  const std::string msg =
      ImuReadError(p,
                   "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,"
                   "mag_x_uT,mag_y_uT\n0,1,2,3,4,5,6,7,8\n");
  EXPECT_THAT(msg, HasSubstr(p.string() + ":1:"));
  EXPECT_THAT(msg, HasSubstr("'mag_z_uT'"));
}

TEST(ReadImuCsvError, TimeNotIncreasing) {
  rfutest::TempDir tmp;
  std::string csv = BroadCsv();
  csv.replace(csv.find("\n0.0105,"), 8, "\n0.007,");  // line 5 repeats line 4's time
  const fs::path p = tmp / "dup_t.csv";
  const std::string msg = ImuReadError(p, csv);
  EXPECT_THAT(msg, HasSubstr(p.string() + ":5:"));
  EXPECT_THAT(msg, HasSubstr("'t_s'"));
  EXPECT_THAT(msg, HasSubstr("0.007"));
}

TEST(ReadImuCsvError, NonNumericExtraColumn) {
  rfutest::TempDir tmp;
  std::string csv = BroadCsv();
  const auto last_nl = csv.rfind(",1\n");
  ASSERT_NE(last_nl, std::string::npos);
  csv.replace(last_nl, 3, ",walking\n");
  const fs::path p = tmp / "text.csv";
  const std::string msg = ImuReadError(p, csv);
  EXPECT_THAT(msg, HasSubstr(p.string() + ":7:"));
  EXPECT_THAT(msg, HasSubstr("column 'movement'"));
  EXPECT_THAT(msg, HasSubstr("'walking'"));
}

// ---------------------------------------------------------------------------------------------------
// Column names

TEST(ImuColumns, QuatAndVecColumns) {
  EXPECT_THAT(dataset::QuatColumns("q_WS"),
              ElementsAre("q_WS_qw", "q_WS_qx", "q_WS_qy", "q_WS_qz"));
  EXPECT_THAT(dataset::QuatColumns("ref"), ElementsAre("ref_qw", "ref_qx", "ref_qy", "ref_qz"));
  EXPECT_THAT(dataset::VecColumns("gyr", "rad_s"),
              ElementsAre("gyr_x_rad_s", "gyr_y_rad_s", "gyr_z_rad_s"));
  EXPECT_THAT(dataset::VecColumns("acc", "m_s2"),
              ElementsAre("acc_x_m_s2", "acc_y_m_s2", "acc_z_m_s2"));
  EXPECT_THAT(dataset::VecColumns("mag", "uT"), ElementsAre("mag_x_uT", "mag_y_uT", "mag_z_uT"));
  EXPECT_THAT(dataset::VecColumns("p_WS_W", "m"),
              ElementsAre("p_WS_W_x_m", "p_WS_W_y_m", "p_WS_W_z_m"));
}

TEST(ImuColumns, TheTenConventionColumns) {
  std::vector<std::string> cols(dataset::kImuColumns.begin(), dataset::kImuColumns.end());
  EXPECT_THAT(cols, ElementsAre("t_s", "gyr_x_rad_s", "gyr_y_rad_s", "gyr_z_rad_s", "acc_x_m_s2",
                                "acc_y_m_s2", "acc_z_m_s2", "mag_x_uT", "mag_y_uT", "mag_z_uT"));
}

}  // namespace
