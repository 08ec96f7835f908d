// `--format hdf5` on the command line: generate, estimate, score, study and sweep give the same
// results as with CSV (score's rmse.csv byte for byte); bad storage options and damaged HDF5 files
// (a truncated or foreign dataset.h5, a missing table, a wrong `columns` attribute) exit 2 with one
// line naming the file, the table and the value, and leave no output behind. The damage is done
// with the HDF5 C API, as another program would.

#include <hdf5.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include "run_rfulab.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using rfutest::Lines;
using rfutest::Rfulab;

const std::string kWalking =
    "kind: walking\nseed: 4\nsubjects: 1\ntrials: 1\nduration_s: 3\n"
    "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";

class Hdf5Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    rfutest::WriteFile(dir_ / "w.yaml", kWalking);
    ASSERT_EQ(Rfulab("generate " + Path("w.yaml") + " --out " + Path("csv")).status, 0);
    const rfutest::RfulabRun r =
        Rfulab("generate " + Path("w.yaml") + " --out " + Path("h5") + " --format hdf5");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // A copy of the HDF5 dataset whose file `damage` changes.
  std::string Damaged(const std::string& name, void (*damage)(hid_t)) {
    fs::copy(dir_ / "h5", dir_ / name, fs::copy_options::recursive);
    const std::string file = (dir_ / name / "dataset.h5").string();
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    damage(f);
    H5Fclose(f);
    return Path(name);
  }
  // The command fails with exit 2, one line containing `want`, and no output directory.
  void ExpectRefused(const std::string& args, const std::string& out, const std::string& want) {
    const rfutest::RfulabRun r = Rfulab(args + " --out " + Path(out));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(Lines(r.output), 1u) << r.output;
    EXPECT_THAT(r.output, HasSubstr(want));
    EXPECT_FALSE(fs::exists(dir_ / out));
    EXPECT_FALSE(fs::exists(dir_ / (out + ".partial")));
  }
  rfutest::TempDir dir_;
};

TEST_F(Hdf5Cli, EstimateAndScoreGiveTheCsvResultsByteForByte) {
  ASSERT_EQ(Rfulab("estimate " + Path("csv") + " --out " + Path("ec")).status, 0);
  rfutest::RfulabRun r =
      Rfulab("estimate " + Path("h5") + " --out " + Path("eh") + " --format hdf5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "eh" / "estimates.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "eh" / "s01_t1" / "knee_yi2021.csv"));
  ASSERT_EQ(Rfulab("score " + Path("csv") + " " + Path("ec") + " --out " + Path("sc")).status, 0);
  r = Rfulab("score " + Path("h5") + " " + Path("eh") + " --out " + Path("sh"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"rmse.csv", "dispersion.csv", "correction_error.csv"}) {
    EXPECT_EQ(rfutest::ReadFile(dir_ / "sh" / f), rfutest::ReadFile(dir_ / "sc" / f)) << f;
  }
  // The CSV estimates of the HDF5 dataset score the same too (the formats mix).
  ASSERT_EQ(Rfulab("score " + Path("h5") + " " + Path("ec") + " --out " + Path("sm")).status, 0);
  EXPECT_EQ(rfutest::ReadFile(dir_ / "sm" / "rmse.csv"),
            rfutest::ReadFile(dir_ / "sc" / "rmse.csv"));
}

TEST_F(Hdf5Cli, StudyAndSweepResultsDoNotDependOnTheFormat) {
  rfutest::RfulabRun r =
      Rfulab("study " + Path("w.yaml") + " --out " + Path("rc") + " --no-figures --jobs 1");
  ASSERT_EQ(r.status, 0) << r.output;
  r = Rfulab("study " + Path("w.yaml") + " --out " + Path("rh") +
             " --no-figures --jobs 1 --format hdf5 --keep-data");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(rfutest::ReadFile(dir_ / "rh" / "rmse.csv"),
            rfutest::ReadFile(dir_ / "rc" / "rmse.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "rh" / "dataset" / "dataset.h5"));
  // Without --keep-data a walking study stores nothing, so a storage flag is refused by name.
  r = Rfulab("study " + Path("w.yaml") + " --out " + Path("rx") +
             " --no-figures --format hdf5 --float32");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--format hdf5 --float32: a walking or rig study stores its "
                                  "data only with --keep-data"));
  EXPECT_FALSE(fs::exists(dir_ / "rx"));
  rfutest::WriteFile(dir_ / "s.yaml",
                     "base: w.yaml\nmethods: [none, gravity]\naxes:\n  - key: imu.preset\n"
                     "    values: [ideal, mpu9250]\n");
  ASSERT_EQ(Rfulab("sweep " + Path("s.yaml") + " --out " + Path("wc") + " --no-figures").status, 0);
  r = Rfulab("sweep " + Path("s.yaml") + " --out " + Path("wh") + " --no-figures --format hdf5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(rfutest::ReadFile(dir_ / "wh" / "results.csv"),
            rfutest::ReadFile(dir_ / "wc" / "results.csv"));
}

TEST_F(Hdf5Cli, StorageOptionsThatCsvCannotHonourAreRefused) {
  ExpectRefused("generate " + Path("w.yaml") + " --float32", "x", "--float32: needs --format hdf5");
  ExpectRefused("generate " + Path("w.yaml") + " --format hdf5 --compression 12", "x",
                "--compression: value 12");
  ExpectRefused("generate " + Path("w.yaml") + " --format parquet", "x", "--format");
}

TEST_F(Hdf5Cli, DamagedFilesExitWith2NamingFileTableAndValue) {
  const std::string file = (dir_ / "h5" / "dataset.h5").string();
  // Truncated.
  fs::copy(dir_ / "h5", dir_ / "cut", fs::copy_options::recursive);
  fs::resize_file(dir_ / "cut" / "dataset.h5", fs::file_size(dir_ / "cut" / "dataset.h5") / 2);
  ExpectRefused("estimate " + Path("cut"), "e1", (dir_ / "cut" / "dataset.h5").string());
  // Foreign: a CSV file under the name.
  fs::copy(dir_ / "h5", dir_ / "foreign", fs::copy_options::recursive);
  rfutest::WriteFile(dir_ / "foreign" / "dataset.h5", "t_s,a\n0,1\n");
  ExpectRefused("estimate " + Path("foreign"), "e2",
                (dir_ / "foreign" / "dataset.h5").string() + ": not a readable HDF5 file");
  // A missing table: the thigh's IMU samples (the manifest lists them) and the angles (score).
  ExpectRefused(
      "estimate " +
          Damaged("no_thigh", [](hid_t f) { H5Ldelete(f, "/trials/s01_t1/thigh", H5P_DEFAULT); }),
      "e3",
      "table " + (dir_ / "no_thigh" / "dataset.h5").string() + ":/trials/s01_t1/thigh is missing");
  // A `columns` attribute with one name too few.
  const std::string bad_cols = Damaged("bad_columns", [](hid_t f) {
    const hid_t d = H5Dopen2(f, "/trials/s01_t1/shank", H5P_DEFAULT);
    H5Adelete(d, "columns");
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hsize_t n = 2;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t a = H5Acreate2(d, "columns", type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* names[] = {"t_s", "gyr_x_rad_s"};
    H5Awrite(a, type, names);
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(d);
  });
  ExpectRefused("estimate " + bad_cols, "e4",
                ":/trials/s01_t1/shank: attribute 'columns' has 2 names for 10 columns");
  // The manifest naming another file.
  fs::copy(dir_ / "h5", dir_ / "renamed", fs::copy_options::recursive);
  fs::rename(dir_ / "renamed" / "dataset.h5", dir_ / "renamed" / "other.h5");
  ExpectRefused("estimate " + Path("renamed"), "e5", "field 'storage.file': value \"dataset.h5\"");
  EXPECT_TRUE(fs::exists(file));
}

}  // namespace
