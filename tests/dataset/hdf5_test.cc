// Tests of dataset/hdf5.h and dataset/table_store.h: tables written to HDF5 read back with the
// exact values (float64), rounded to float (float32) and unchanged by compression; the attributes
// a reader without rfulab uses (columns, units); phases; a dataset stored in HDF5 read through
// ReadManifest/ReadTrial like its CSV twin; and every defect (a foreign or truncated file, a
// missing table, wrong shapes, types and attributes, the CSV rules) as a one-line FormatError
// naming the file, the table and the value. Malformed files are written with the HDF5 C API
// directly, as another program would.

#include "dataset/hdf5.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dataset/table_store.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfutest::TempDir;
using rfutest::WriteFile;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string FormatErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const dataset::FormatError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a FormatError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected a FormatError, nothing was thrown";
  return {};
}

dataset::StorageOptions Hdf5(bool float32 = false, int level = 0) {
  dataset::StorageOptions o;
  o.format = dataset::StorageFormat::kHdf5;
  o.float32 = float32;
  o.compression_level = level;
  return o;
}

// Values no decimal text would keep without 17 digits, plus the edge cases of a double.
std::vector<std::vector<double>> Rows(std::size_t n) {
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.01 * static_cast<double>(i);
    rows.push_back({t, std::sin(t) / 3.0, -0.0, 1e-310 * static_cast<double>(i + 1),
                    std::numeric_limits<double>::max() / static_cast<double>(i + 1)});
  }
  return rows;
}
const std::vector<std::string> kCols = {"t_s", "gyr_x_rad_s", "acc_z_m_s2", "mag_x_uT", "q_qw"};

TEST(Hdf5, Float64TablesReadBackBitForBitAcrossChunks) {
  TempDir tmp;
  const fs::path file = tmp / "t.h5";
  const auto rows = Rows(2500);  // more than two 1024-row chunks
  {
    dataset::Hdf5Writer w(file, Hdf5());
    w.WriteTable("trials/a/x", kCols, rows);
    w.Close();
  }
  const dataset::Hdf5Reader r(file);
  const dataset::Table t = r.ReadTable("trials/a/x");
  EXPECT_EQ(t.columns, kCols);
  ASSERT_EQ(t.rows(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t c = 0; c < kCols.size(); ++c) {
      ASSERT_EQ(std::signbit(t.values[c][i]), std::signbit(rows[i][c]));
      ASSERT_EQ(t.values[c][i], rows[i][c]) << "row " << i << " column " << kCols[c];
    }
  }
  EXPECT_EQ(t.path, file.string() + ":/trials/a/x");
}

TEST(Hdf5, Float32StoresEachValueRoundedToFloat) {
  TempDir tmp;
  const fs::path file = tmp / "t.h5";
  const std::vector<std::vector<double>> rows = {{0.0, 0.1, 1.0 / 3.0}, {1.0, -2.5e-3, 123456.789}};
  {
    dataset::Hdf5Writer w(file, Hdf5(true));
    w.WriteTable("x", {"t_s", "a", "b"}, rows);
    w.Close();
  }
  const dataset::Table t = dataset::Hdf5Reader(file).ReadTable("x");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_EQ(t.values[c][i], static_cast<double>(static_cast<float>(rows[i][c])));
    }
  }
}

TEST(Hdf5, CompressionKeepsTheValuesAndShrinksTheFile) {
  TempDir tmp;
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 5000; ++i) rows.push_back({0.005 * i, 9.81, 0.0, std::round(i / 100.0)});
  for (const int level : {0, 6}) {
    dataset::Hdf5Writer w(tmp / fmt::format("l{}.h5", level), Hdf5(false, level));
    w.WriteTable("x", {"t_s", "a", "b", "c"}, rows);
    w.Close();
  }
  const dataset::Table plain = dataset::Hdf5Reader(tmp / "l0.h5").ReadTable("x");
  const dataset::Table packed = dataset::Hdf5Reader(tmp / "l6.h5").ReadTable("x");
  EXPECT_EQ(plain.values, packed.values);
  EXPECT_EQ(plain.values[1][4999], 9.81);
  EXPECT_LT(fs::file_size(tmp / "l6.h5") * 4, fs::file_size(tmp / "l0.h5"));
}

// The attributes, read with the plain C API (as h5py or MATLAB would).
std::vector<std::string> StringAttribute(const fs::path& file, const char* dataset,
                                         const char* name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  const hid_t a = H5Aopen(d, name, H5P_DEFAULT);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);  // as written
  const hid_t space = H5Aget_space(a);
  std::vector<char*> p(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Aread(a, type, p.data());
  std::vector<std::string> out(p.begin(), p.end());
  H5Dvlen_reclaim(type, space, H5P_DEFAULT, p.data());
  H5Sclose(space);
  H5Tclose(type);
  H5Aclose(a);
  H5Dclose(d);
  H5Fclose(f);
  return out;
}

TEST(Hdf5, ColumnsAndUnitsAreAttributesOfEachTable) {
  TempDir tmp;
  {
    dataset::Hdf5Writer w(tmp / "t.h5", Hdf5());
    w.WriteTable("trials/a/x", kCols, Rows(3));
    w.Close();
  }
  EXPECT_EQ(StringAttribute(tmp / "t.h5", "/trials/a/x", "columns"), kCols);
  EXPECT_THAT(StringAttribute(tmp / "t.h5", "/trials/a/x", "units"),
              ElementsAre("s", "rad/s", "m/s^2", "uT", "1"));
  EXPECT_EQ(dataset::ColumnUnit("p_WS_W_x_m"), "m");
  EXPECT_EQ(dataset::ColumnUnit("knee_flexion_deg"), "deg");
}

TEST(Hdf5, PhasesRoundTripAsACompoundTable) {
  TempDir tmp;
  const std::vector<dataset::Phase> phases = {{"static_pre", 0.0, 5.0}, {"walking", 5.0, 65.25}};
  {
    dataset::Hdf5Writer w(tmp / "t.h5", Hdf5());
    w.WritePhases("trials/a/phases", phases);
    w.Close();
  }
  const auto back = dataset::Hdf5Reader(tmp / "t.h5").ReadPhases("trials/a/phases");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].label, "walking");
  EXPECT_EQ(back[1].t_start_s, 5.0);
  EXPECT_EQ(back[1].t_end_s, 65.25);
}

TEST(Hdf5, ListAndHasSeeGroupsAndTables) {
  TempDir tmp;
  {
    dataset::Hdf5Writer w(tmp / "t.h5", Hdf5());
    w.WriteTable("trials/b/x", {"t_s"}, {{0.0}});
    w.WriteTable("trials/a/y", {"t_s"}, {{0.0}});
    w.Close();
  }
  const dataset::Hdf5Reader r(tmp / "t.h5");
  EXPECT_THAT(r.List("trials"), ElementsAre("a", "b"));
  EXPECT_TRUE(r.Has("trials/a/y"));
  EXPECT_TRUE(r.Has("trials/a"));
  EXPECT_FALSE(r.Has("trials/a/x"));
  EXPECT_FALSE(r.Has("nothing/here/at/all"));
}

// ---- defects ----

TEST(Hdf5, AForeignOrTruncatedFileIsAFormatErrorNamingIt) {
  TempDir tmp;
  WriteFile(tmp / "csv.h5", "t_s,a\n0,1\n");
  EXPECT_THAT(FormatErrorOf([&] { dataset::Hdf5Reader r(tmp / "csv.h5"); }),
              HasSubstr((tmp / "csv.h5").string() + ": not a readable HDF5 file"));
  {
    dataset::Hdf5Writer w(tmp / "full.h5", Hdf5());
    w.WriteTable("x", kCols, Rows(3000));
    w.Close();
  }
  const std::string bytes = rfutest::ReadFile(tmp / "full.h5");
  // Cut anywhere: the open or the read fails with a FormatError, never a crash or wrong numbers.
  for (const double share : {0.001, 0.01, 0.3, 0.6, 0.9, 0.999}) {
    const auto n = static_cast<std::size_t>(share * static_cast<double>(bytes.size()));
    WriteFile(tmp / "cut.h5", bytes.substr(0, n));
    const std::string msg = FormatErrorOf([&] {
      const dataset::Hdf5Reader r(tmp / "cut.h5");
      r.ReadTable("x");
    });
    EXPECT_THAT(msg, HasSubstr((tmp / "cut.h5").string())) << "cut at " << n;
  }
  EXPECT_THAT(FormatErrorOf([&] { dataset::Hdf5Reader r(tmp / "none.h5"); }),
              HasSubstr("cannot open file"));
}

// A file another program wrote: `make` gets the open file.
fs::path Foreign(const TempDir& tmp, const std::function<void(hid_t)>& make) {
  const fs::path file = tmp / "foreign.h5";
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  make(f);
  H5Fclose(f);
  return file;
}

hid_t Dataset2d(hid_t f, const char* name, hid_t type, hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t d = H5Dcreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<double> zeros(rows * cols, 0.0);
  for (hsize_t r = 0; r < rows; ++r) zeros[r * cols] = static_cast<double>(r);  // increasing t_s
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data());
  H5Sclose(space);
  return d;
}

void Columns(hid_t d, const std::vector<const char*>& names) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const hsize_t n = names.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(d, "columns", type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, names.data());
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

TEST(Hdf5, EachDefectOfAForeignTableNamesFileTableAndValue) {
  TempDir tmp;
  const auto error = [&](const std::function<void(hid_t)>& make,
                         const dataset::TableRules& rules = {}) {
    const fs::path file = Foreign(tmp, make);
    const std::string msg = FormatErrorOf([&] { dataset::Hdf5Reader(file).ReadTable("x", rules); });
    EXPECT_THAT(msg, HasSubstr(file.string() + ":/x"));
    return msg;
  };
  EXPECT_THAT(error([](hid_t) {}), HasSubstr("table is missing"));
  EXPECT_THAT(
      error([](hid_t f) { H5Gclose(H5Gcreate2(f, "x", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)); }),
      HasSubstr("is not a dataset"));
  EXPECT_THAT(error([](hid_t f) { H5Dclose(Dataset2d(f, "x", H5T_NATIVE_INT, 2, 2)); }),
              HasSubstr("not floating point"));
  EXPECT_THAT(error([](hid_t f) { H5Dclose(Dataset2d(f, "x", H5T_IEEE_F64LE, 2, 2)); }),
              HasSubstr("attribute 'columns' is missing"));
  EXPECT_THAT(error([](hid_t f) {
                const hid_t d = Dataset2d(f, "x", H5T_IEEE_F64LE, 2, 3);
                Columns(d, {"t_s", "a"});
                H5Dclose(d);
              }),
              HasSubstr("attribute 'columns' has 2 names for 3 columns"));
  EXPECT_THAT(
      error([](hid_t f) {
        const hsize_t n = 4;
        const hid_t space = H5Screate_simple(1, &n, nullptr);
        H5Dclose(H5Dcreate2(f, "x", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
        H5Sclose(space);
      }),
      HasSubstr("is not a 2-D array"));
  EXPECT_THAT(error([](hid_t f) {
                const hid_t d = Dataset2d(f, "x", H5T_IEEE_F64LE, 2, 2);
                Columns(d, {"t_s", "t_s"});
                H5Dclose(d);
              }),
              HasSubstr("duplicate column 't_s'"));
  dataset::TableRules rules;
  rules.required = {"t_s", "gyr_x_rad_s"};
  EXPECT_THAT(error(
                  [](hid_t f) {
                    const hid_t d = Dataset2d(f, "x", H5T_IEEE_F64LE, 2, 2);
                    Columns(d, {"t_s", "gyr_x_dps"});
                    H5Dclose(d);
                  },
                  rules),
              HasSubstr("column 'gyr_x_dps' has the wrong unit: expected 'gyr_x_rad_s'"));
}

TEST(Hdf5, TheCsvRulesHoldForHdf5Tables) {
  TempDir tmp;
  const auto write = [&](const std::vector<std::vector<double>>& rows) {
    dataset::Hdf5Writer w(tmp / "t.h5", Hdf5());
    w.WriteTable("x", {"t_s", "a"}, rows);
    w.Close();
    return tmp / "t.h5";
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(FormatErrorOf([&] {
                dataset::Hdf5Reader(write({{0, 1}, {1, nan}})).ReadTable("x");
              }),
              HasSubstr(":/x: row 2: column 'a': value 'nan' is not finite"));
  EXPECT_THAT(FormatErrorOf([&] {
                dataset::Hdf5Reader(write({{0, 1}, {0, 2}})).ReadTable("x");
              }),
              HasSubstr(":/x: row 2: column 't_s': time 0 does not increase (previous 0)"));
  EXPECT_THAT(FormatErrorOf([&] { dataset::Hdf5Reader(write({})).ReadTable("x"); }),
              HasSubstr(":/x: no data rows"));
  dataset::TableRules nan_ok;
  nan_ok.nan_allowed = {"a"};
  EXPECT_TRUE(
      std::isnan(dataset::Hdf5Reader(write({{0, nan}})).ReadTable("x", nan_ok).values[1][0]));
}

TEST(Hdf5, StorageOptionsRefuseWhatCsvCannotStore) {
  dataset::StorageOptions o;
  o.float32 = true;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = Hdf5(false, 10);
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  EXPECT_NO_THROW(Hdf5(true, 9).Validate());
  EXPECT_THROW(dataset::StorageFormatFromName("parquet", "--format"), std::invalid_argument);
}

// ---- a dataset in HDF5, read like its CSV twin ----

nlohmann::json Manifest() {
  return {{"format", "rfulab-dataset"},
          {"format_version", 1},
          {"complete", true},
          {"units", dataset::UnitsJson()},
          {"model", {{"name", "gimbal"}}},
          {"imus", nlohmann::json::array({{{"name", "imu1"}}})},
          {"trials", nlohmann::json::array({{{"id", "trial01"}, {"duration_s", 1.0}}})}};
}

TEST(Hdf5Dataset, ReadTrialGivesTheSameNumbersAsTheCsvTwin) {
  TempDir tmp;
  const std::vector<std::string> imu_cols(dataset::kImuColumns.begin(), dataset::kImuColumns.end());
  std::vector<std::vector<double>> imu;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 10; ++i) {
    const bool field = i % 2 == 0;  // a magnetometer at half the rate: nan rows between
    imu.push_back({0.01 * i, 0.1 / 3, 0.2, 0.3, 0.0, 0.0, 9.81, field ? 20.0 : nan,
                   field ? 0.0 : nan, field ? -40.0 : nan});
  }
  const std::vector<dataset::Phase> phases = {{"rest", 0.0, 0.05}, {"manual_motion", 0.05, 0.09}};
  // CSV twin.
  const fs::path csv = tmp / "csv";
  fs::create_directories(csv / "trials" / "trial01");
  {
    dataset::CsvWriter w(csv / "trials" / "trial01" / "imu1.csv", imu_cols);
    for (const auto& r : imu) w.Row(r);
    w.Close();
    dataset::CsvWriter a(csv / "trials" / "trial01" / "angles.csv", {"t_s", "x_deg"});
    for (int i = 0; i < 10; ++i) a.Row({0.01 * i, 1.0 / 7 * i});
    a.Close();
  }
  dataset::WritePhases(csv / "trials" / "trial01" / "phases.csv", phases);
  dataset::WriteJsonFile(csv / "manifest.json", Manifest());
  // HDF5.
  const fs::path h5 = tmp / "h5";
  fs::create_directories(h5);
  {
    dataset::Hdf5Writer w(h5 / "dataset.h5", Hdf5());
    w.WriteTable("trials/trial01/imu1", imu_cols, imu);
    std::vector<std::vector<double>> angles;
    for (int i = 0; i < 10; ++i) angles.push_back({0.01 * i, 1.0 / 7 * i});
    w.WriteTable("trials/trial01/angles", {"t_s", "x_deg"}, angles);
    w.WritePhases("trials/trial01/phases", phases);
    w.Close();
  }
  nlohmann::json m = Manifest();
  m["storage"] = Hdf5().ToJson("dataset.h5");
  dataset::WriteJsonFile(h5 / "manifest.json", m);

  const dataset::Manifest mc = dataset::ReadManifest(csv);
  const dataset::Manifest mh = dataset::ReadManifest(h5);
  EXPECT_EQ(mh.storage.format, dataset::StorageFormat::kHdf5);
  const dataset::TrialData c = dataset::ReadTrial(mc, mc.trials[0]);
  const dataset::TrialData h = dataset::ReadTrial(mh, mh.trials[0]);
  ASSERT_EQ(h.imu.at("imu1").imu.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(h.imu.at("imu1").imu.gyr[i], c.imu.at("imu1").imu.gyr[i]);
    EXPECT_EQ(h.imu.at("imu1").imu.gyr[i].x(), 0.1 / 3);
    EXPECT_EQ(std::isnan(h.imu.at("imu1").imu.mag_uT[i].x()), i % 2 == 1);
  }
  EXPECT_EQ(h.angles.values, c.angles.values);
  ASSERT_EQ(h.phases.size(), 2u);
  EXPECT_EQ(h.phases[1].label, "manual_motion");
  EXPECT_EQ(h.phases[1].t_end_s, 0.09);

  // A table the manifest lists but the file lacks, and a storage block naming no file.
  nlohmann::json bad = m;
  bad["imus"] = nlohmann::json::array({{{"name", "imu2"}}});
  dataset::WriteJsonFile(h5 / "manifest.json", bad);
  EXPECT_THAT(
      FormatErrorOf([&] { dataset::ReadManifest(h5); }),
      HasSubstr("table " + (h5 / "dataset.h5").string() + ":/trials/trial01/imu2 is missing"));
  bad = m;
  bad["storage"]["file"] = "other.h5";
  dataset::WriteJsonFile(h5 / "manifest.json", bad);
  EXPECT_THAT(FormatErrorOf([&] { dataset::ReadManifest(h5); }),
              HasSubstr("field 'storage.file': value \"other.h5\": file"));
  bad["storage"] = {{"format", "zarr"}};
  dataset::WriteJsonFile(h5 / "manifest.json", bad);
  EXPECT_THAT(FormatErrorOf([&] { dataset::ReadManifest(h5); }),
              HasSubstr("field 'storage.format': value \"zarr\""));
}

}  // namespace
