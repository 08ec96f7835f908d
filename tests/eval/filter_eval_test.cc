// The BROAD error metric on planted errors, and filter-eval on a small recording the test writes.

#include <filesystem>
namespace fs = std::filesystem;

#include <fmt/format.h>

#include <fstream>

#include "dataset/dataset.h"
#include "dataset/hdf5.h"
#include "eval/filter_eval.h"
#include "rfu/euler.h"
#include "test_util.h"

namespace {

using rfu::Quat;
using rfu::Vec3;

TEST(BroadError, PlantedHeadingAndInclinationErrorsAreSeparated) {
  std::mt19937_64 rng(1);
  std::vector<Quat> ref, heading, tilt;
  for (int i = 0; i < 100; ++i) {
    const Quat r = rfutest::RandomQuat(rng);
    ref.push_back(r);
    heading.push_back(rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(5)) *
                      r);  // about E's vertical
    tilt.push_back(rfu::QuatFromAxisAngle(Vec3::UnitX(), rfu::DegToRad(3)) * r);
  }
  const std::vector<bool> all(100, true);
  const auto h = eval::BroadError(heading, ref, all);
  EXPECT_NEAR(h.total_rmse_deg, 5, 1e-9);
  EXPECT_NEAR(h.heading_rmse_deg, 5, 1e-9);
  EXPECT_NEAR(h.inclination_rmse_deg, 0, 1e-6);
  const auto t = eval::BroadError(tilt, ref, all);
  EXPECT_NEAR(t.total_rmse_deg, 3, 1e-9);
  EXPECT_NEAR(t.heading_rmse_deg, 0, 1e-6);
  EXPECT_NEAR(t.inclination_rmse_deg, 3, 1e-9);
  // Invalid samples are skipped: half of them perfect and invalid, the RMSE is that of the valid
  // half.
  std::vector<Quat> mixed = heading;
  std::vector<bool> valid(100, true);
  for (int i = 0; i < 50; ++i) {
    mixed[static_cast<std::size_t>(i)] = ref[static_cast<std::size_t>(i)];
    valid[static_cast<std::size_t>(i)] = false;
  }
  const auto m = eval::BroadError(mixed, ref, valid);
  EXPECT_EQ(m.samples, 50u);
  EXPECT_NEAR(m.total_rmse_deg, 5, 1e-9);
}

TEST(FilterEval, WritesTheDocumentedTableForARecordingLikeBroad) {
  rfutest::TempDir dir;
  fs::create_directories(dir / "in");
  {
    std::ofstream f(dir / "in/rec.csv");
    f << "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_y_"
         "uT,mag_z_uT,"
         "ref_qw,ref_qx,ref_qy,ref_qz,movement\n";
    const Quat q = rfu::QuatFromCardanZXY(0.3, 0.1, 0.0);
    const Vec3 a = q.conjugate() * Vec3(0, 0, 9.81), m = q.conjugate() * Vec3(0, 25, -43.3);
    for (int i = 0; i < 400; ++i) {
      f << 0.01 * i << ",0,0,0," << a.x() << ',' << a.y() << ',' << a.z() << ',' << m.x() << ','
        << m.y() << ',' << m.z() << ',';
      if (i % 10 == 0)
        f << "nan,nan,nan,nan,1\n";
      else
        f << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << ',' << (i > 100 ? 1 : 0)
          << '\n';
    }
  }
  const auto rows = eval::RunFilterEval(dir / "in", dir / "out", {"complementary", "madgwick"});
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.trial, "rec");
    EXPECT_LT(r.error.total_rmse_deg, 0.1);  // a static sensor with exact readings
    // movement = 1 for i = 101..399 (299 samples), minus the 29 with a NaN reference (i = 110, 120,
    // ..., 390).
    EXPECT_EQ(r.error.samples, 270u);
  }
  std::ifstream in(dir / "out/filter_eval.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "trial,filter,mode,total_rmse_deg,heading_rmse_deg,inclination_rmse_deg");
  EXPECT_THROW(eval::RunFilterEval(dir / "in", dir / "out", {"nope"}), std::invalid_argument);
  EXPECT_THROW(eval::RunFilterEval(dir / "empty", dir / "out", {"madgwick"}), dataset::FormatError);
}

// Output like every other command's: refused if it exists (unless overwrite), staged under
// <out>.partial so a failed run leaves the old results as they were and nothing half-written.
TEST(FilterEval, StagesItsOutputAndRefusesToOverwriteUnlessAsked) {
  rfutest::TempDir dir;
  fs::create_directories(dir / "in");
  std::string csv =
      "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_y_uT,"
      "mag_z_uT,ref_qw,ref_qx,ref_qy,ref_qz,movement\n";
  for (int i = 0; i < 50; ++i)
    csv += fmt::format("{},0,0,0,0,0,9.81,0,20,-40,1,0,0,0,1\n", 0.01 * i);
  rfutest::WriteFile(dir / "in/a.csv", csv);
  const fs::path out = dir / "out";
  fs::create_directories(out);
  rfutest::WriteFile(out / "old.txt", "earlier results");
  EXPECT_THROW(eval::RunFilterEval(dir / "in", out, {"madgwick"}), dataset::IoError);
  EXPECT_EQ(rfutest::ReadFile(out / "old.txt"), "earlier results");
  EXPECT_FALSE(fs::exists(out / "filter_eval.csv"));
  // A bad second file fails the run after the first was evaluated: the old results stay, no staging
  // is left.
  rfutest::WriteFile(dir / "in/b.csv", csv.substr(0, csv.find('\n') + 1) + "0,1,2\n");
  EXPECT_THROW(eval::RunFilterEval(dir / "in", out, {"madgwick"}, true), dataset::FormatError);
  EXPECT_EQ(rfutest::ReadFile(out / "old.txt"), "earlier results");
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  fs::remove(dir / "in/b.csv");
  const auto rows = eval::RunFilterEval(dir / "in", out, {"madgwick"}, true);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(fs::exists(out / "old.txt"));
  EXPECT_TRUE(fs::exists(out / "filter_eval.csv"));
  EXPECT_TRUE(fs::exists(out / "filter_eval_summary.csv"));
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  EXPECT_FALSE(fs::exists(dir / "out.lock"));
}

// 6D: the same recording without the magnetometer. The estimate starts at heading 0 while the
// sensor's is 0.3 rad (17.2 deg), so its heading is wrong by construction and only its inclination
// is scored: exact here.
TEST(FilterEval, SixDFiltersAreScoredOnInclinationAlone) {
  rfutest::TempDir dir;
  fs::create_directories(dir / "in");
  const Quat q = rfu::QuatFromCardanZXY(0.3, 0.1, 0.0);
  const Vec3 a = q.conjugate() * Vec3(0, 0, 9.81), m = q.conjugate() * Vec3(0, 25, -43.3);
  std::string csv =
      "t_s,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_m_s2,acc_y_m_s2,acc_z_m_s2,mag_x_uT,mag_y_uT,"
      "mag_z_uT,ref_qw,ref_qx,ref_qy,ref_qz,movement\n";
  for (int i = 0; i < 200; ++i) {
    csv += fmt::format("{},0,0,0,{},{},{},{},{},{},{},{},{},{},1\n", 0.01 * i, a.x(), a.y(), a.z(),
                       m.x(), m.y(), m.z(), q.w(), q.x(), q.y(), q.z());
  }
  rfutest::WriteFile(dir / "in/rec.csv", csv);
  const auto rows =
      eval::RunFilterEval(dir / "in", dir / "out", {"robust", "robust_6d", "mahony_6d"});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_TRUE(rows[0].heading_scored);
  EXPECT_LT(rows[0].error.total_rmse_deg, 0.1);
  for (const auto* r : {&rows[1], &rows[2]}) {
    EXPECT_FALSE(r->heading_scored) << r->filter;
    EXPECT_LT(r->error.inclination_rmse_deg, 1e-6) << r->filter;
    EXPECT_NEAR(r->error.heading_rmse_deg, 0.3 * 180.0 / M_PI, 0.05)
        << r->filter;  // drifted by construction
  }
  const std::string table = rfutest::ReadFile(dir / "out/filter_eval.csv");
  EXPECT_THAT(table, ::testing::HasSubstr("\nrec,robust_6d,6d,,,"));
  EXPECT_THAT(rfutest::ReadFile(dir / "out/filter_eval_summary.csv"),
              ::testing::HasSubstr("\nrobust_6d,6d,1,,,"));
}

}  // namespace

namespace {

// The same recording as a table at the root of an HDF5 file (dataset/hdf5.h) scores the same, and
// the trial is named by the table.
TEST(FilterEval, AnHdf5FileOfRecordingsScoresLikeTheCsvFolder) {
  rfutest::TempDir dir;
  fs::create_directories(dir / "in");
  const std::vector<std::string> cols = {"t_s",        "gyr_x_rad_s", "gyr_y_rad_s", "gyr_z_rad_s",
                                         "acc_x_m_s2", "acc_y_m_s2",  "acc_z_m_s2",  "mag_x_uT",
                                         "mag_y_uT",   "mag_z_uT",    "ref_qw",      "ref_qx",
                                         "ref_qy",     "ref_qz",      "movement"};
  const Quat q = rfu::QuatFromCardanZXY(0.3, 0.1, 0.0);
  const Quat turn = rfu::QuatFromAxisAngle(Vec3::UnitZ(), rfu::DegToRad(10));
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 300; ++i) {
    // A filter that starts with a heading 10 deg off converges: a non-zero error to compare.
    const Quat r = i < 150 ? q : turn * q;
    const Vec3 a = r.conjugate() * Vec3(0, 0, 9.81), m = r.conjugate() * Vec3(0, 25, -43.3);
    rows.push_back({0.01 * i, 0, 0, 0, a.x(), a.y(), a.z(), m.x(), m.y(), m.z(), r.w(), r.x(),
                    r.y(), r.z(), 1.0});
  }
  {
    dataset::CsvWriter w(dir / "in" / "rec.csv", cols);
    for (const auto& r : rows) w.Row(r);
    w.Close();
    dataset::StorageOptions o;
    o.format = dataset::StorageFormat::kHdf5;
    dataset::Hdf5Writer h(dir / "rec.h5", o);
    h.WriteTable("rec", cols, rows);
    h.Close();
  }
  const auto csv = eval::RunFilterEval(dir / "in", dir / "out_csv", {"complementary", "robust"});
  const auto h5 = eval::RunFilterEval(dir / "rec.h5", dir / "out_h5", {"complementary", "robust"});
  ASSERT_EQ(h5.size(), csv.size());
  for (std::size_t i = 0; i < csv.size(); ++i) {
    EXPECT_EQ(h5[i].trial, "rec");
    EXPECT_EQ(h5[i].error.samples, 300u);
    EXPECT_GT(h5[i].error.total_rmse_deg, 0.1);
    EXPECT_EQ(h5[i].error.total_rmse_deg, csv[i].error.total_rmse_deg);
  }
  EXPECT_EQ(rfutest::ReadFile(dir / "out_h5" / "filter_eval.csv"),
            rfutest::ReadFile(dir / "out_csv" / "filter_eval.csv"));
}

}  // namespace
