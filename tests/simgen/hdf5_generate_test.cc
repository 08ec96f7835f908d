// Generation into HDF5 (simgen/output/hdf5_tables.h): the same scenario and seed give the same
// numbers as the CSV dataset, bit for bit, for every table of every trial and each kind (gimbal,
// walking, rig). The CSV files are shortest round-trip text and pinned by the golden hashes
// (streaming_test.cc), so equality here means HDF5 stores the exact doubles. Also: float32 stores
// each value rounded to float, the dataset has no trial folders, and the manifest says how the
// tables are stored.

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <string>

#include "dataset/dataset.h"
#include "dataset/hdf5.h"
#include "rfulab/version.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

simgen::Scenario Load(const rfutest::TempDir& dir, const std::string& name,
                      const std::string& yaml) {
  std::ofstream(dir / (name + ".yaml")) << yaml;
  return simgen::LoadScenario(dir / (name + ".yaml"));
}

const char* kGimbal =
    "name: h5_gimbal\nkind: gimbal\nseed: 5\ntrials: 2\nduration_s: 3\n"
    "imu: {preset: mpu9250, jitter_sigma_us: 50}\nfield: {preset: lab}\nanalysis: {subset_s: 1}\n"
    "motion: {j1: {rest_start_s: 0.5, active_min_s: 1, active_max_s: 2}, "
    "j2: {rest_start_s: 0.5, active_min_s: 1, active_max_s: 2}, j3: {rest_start_s: 0.5, "
    "active_min_s: 1, active_max_s: 2}}\n";
const char* kWalking =
    "name: h5_walking\nkind: walking\nseed: 9\nsubjects: 2\ntrials: 1\nduration_s: 2\n"
    "imu: {preset: xsens_mtw}\nfield: {preset: plates_treadmill}\n"
    "walking: {static_s: 0.5, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";

simgen::GenerateOptions Options(bool hdf5, bool float32 = false) {
  simgen::GenerateOptions o;
  o.jobs = 2;
  if (hdf5) {
    o.storage.format = dataset::StorageFormat::kHdf5;
    o.storage.float32 = float32;
  }
  return o;
}

// Every table of every trial equal (`round`: the CSV value as the HDF5 file should hold it).
void ExpectSameTables(const fs::path& csv_dir, const fs::path& h5_dir, double (*round)(double)) {
  const dataset::Manifest mc = dataset::ReadManifest(csv_dir);
  const dataset::Manifest mh = dataset::ReadManifest(h5_dir);
  ASSERT_EQ(mh.trials.size(), mc.trials.size());
  for (std::size_t k = 0; k < mc.trials.size(); ++k) {
    const dataset::TrialData c = dataset::ReadTrial(mc, mc.trials[k]);
    const dataset::TrialData h = dataset::ReadTrial(mh, mh.trials[k]);
    const auto same = [&](const dataset::Table& a, const dataset::Table& b,
                          const std::string& what) {
      ASSERT_EQ(a.columns, b.columns) << what;
      ASSERT_EQ(a.rows(), b.rows()) << what;
      ASSERT_GT(a.rows(), 0u) << what;
      for (std::size_t col = 0; col < a.columns.size(); ++col) {
        for (std::size_t r = 0; r < a.rows(); ++r) {
          const double want = round(a.values[col][r]);
          const double got = b.values[col][r];
          ASSERT_TRUE(got == want || (std::isnan(got) && std::isnan(want)))
              << what << " " << a.columns[col] << " row " << r << ": " << got << " vs " << want;
        }
      }
    };
    for (const auto& [imu, rec] : c.imu) {
      const auto& hi = h.imu.at(imu).imu;
      ASSERT_EQ(hi.size(), rec.imu.size());
      for (std::size_t i = 0; i < hi.size(); ++i) {
        ASSERT_EQ(hi.t_s[i], round(rec.imu.t_s[i]));
        for (int a = 0; a < 3; ++a) {
          ASSERT_EQ(hi.gyr[i][a], round(rec.imu.gyr[i][a]));
          ASSERT_EQ(hi.acc[i][a], round(rec.imu.acc[i][a]));
          const double m = round(rec.imu.mag_uT[i][a]);
          ASSERT_TRUE(hi.mag_uT[i][a] == m || (std::isnan(m) && std::isnan(hi.mag_uT[i][a])));
        }
      }
      same(c.truth.at(imu), h.truth.at(imu), "truth_" + imu);
    }
    same(c.angles, h.angles, "angles");
    if (c.encoders.rows() > 0) same(c.encoders, h.encoders, "encoders");
    ASSERT_EQ(h.phases.size(), c.phases.size());
    for (std::size_t p = 0; p < c.phases.size(); ++p) {
      EXPECT_EQ(h.phases[p].label, c.phases[p].label);
      EXPECT_EQ(h.phases[p].t_start_s, c.phases[p].t_start_s);
    }
  }
}

double Exact(double v) { return v; }
double ToFloat(double v) { return static_cast<double>(static_cast<float>(v)); }

TEST(Hdf5Generate, EveryKindGivesTheCsvDatasetsNumbersBitForBit) {
  rfutest::TempDir dir;
  const fs::path shipped = fs::path(RFULAB_SOURCE_DIR) / "simgen" / "scenarios";
  simgen::Scenario rig = simgen::LoadScenario(shipped / "arm_rig.yaml");
  rig.duration_s = std::min(rig.duration_s, 3.0);
  const struct {
    const char* name;
    simgen::Scenario scenario;
  } cases[] = {
      {"gimbal", Load(dir, "g", kGimbal)}, {"walking", Load(dir, "w", kWalking)}, {"rig", rig}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path csv = dir / fmt::format("{}_csv", c.name);
    const fs::path h5 = dir / fmt::format("{}_h5", c.name);
    simgen::GenerateDataset(c.scenario, csv, Options(false));
    simgen::GenerateDataset(c.scenario, h5, Options(true));
    ExpectSameTables(csv, h5, Exact);
    // One file beside the manifest, no trial folders.
    std::vector<std::string> entries;
    for (const auto& e : fs::directory_iterator(h5)) entries.push_back(e.path().filename());
    std::sort(entries.begin(), entries.end());
    EXPECT_EQ(entries, (std::vector<std::string>{"dataset.h5", "manifest.json"}));
    const nlohmann::json m = nlohmann::json::parse(std::ifstream(h5 / "manifest.json"));
    EXPECT_EQ(m.at("storage").at("format"), "hdf5");
    EXPECT_EQ(m.at("storage").at("value_type"), "float64");
  }
}

TEST(Hdf5Generate, Float32HoldsEachValueRoundedToFloat) {
  rfutest::TempDir dir;
  const simgen::Scenario sc = Load(dir, "w", kWalking);
  simgen::GenerateDataset(sc, dir / "csv", Options(false));
  simgen::GenerateDataset(sc, dir / "f32", Options(true, true));
  ExpectSameTables(dir / "csv", dir / "f32", ToFloat);
  EXPECT_LT(fs::file_size(dir / "f32" / "dataset.h5") * 3, 2 * fs::file_size([&] {
                                                             simgen::GenerateDataset(
                                                                 sc, dir / "f64", Options(true));
                                                             return dir / "f64" / "dataset.h5";
                                                           }()));
}

}  // namespace
