// Generation streams every row to its table as it is computed, and the faster paths of simgen
// (shared kinematics per instant, the buffered CSV writer, the number cache, skipped zero-sigma
// draws, shared gait harmonics, the small mjData, the envelope's binary search) give exactly the
// bytes the straightforward code gave.

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <vector>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/generate.h"
#include "simgen/kinds/walking.h"
#include "simgen/motion/gait_cycle.h"
#include "simgen/motion/motion.h"
#include "simgen/output/table_sink.h"
#include "simgen/scenario/scenario.h"
#include "simgen/sensors/imu_error_model.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using rfutest::ReadFile;

// Golden scenarios: clock error, jitter, an attached magnet and the lab field (gimbal: every IMU
// its own instant); shared instants and the treadmill plates (walking); jitter, overground, two
// subjects.
constexpr const char* kGoldenGimbal =
    "name: golden_gimbal\nkind: gimbal\nseed: 5\ntrials: 2\nduration_s: 4\n"
    "imu: {preset: mpu9250, jitter_sigma_us: 50, attached: {imu3: {moment_Am2: [0.1, 0, 0.05]}}}\n"
    "field: {preset: lab}\nanalysis: {subset_s: 2}\n"
    "motion: {j1: {rest_start_s: 0.5, active_min_s: 1, active_max_s: 2}, "
    "j2: {rest_start_s: 0.5, active_min_s: 1, active_max_s: 2}, j3: {rest_start_s: 0.5, "
    "active_min_s: 1, active_max_s: 2}}\n";
constexpr const char* kGoldenWalking =
    "name: golden_walking\nkind: walking\nseed: 9\nsubjects: 1\ntrials: 1\nduration_s: 3\n"
    "imu: {preset: trigno_avanti}\nfield: {preset: plates_treadmill}\n"
    "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n";
// Every realistic effect and the optical reference (omc_angles.csv), which the others leave out.
constexpr const char* kGoldenRealistic =
    "name: golden_realistic\nkind: walking\nseed: 12\nsubjects: 1\ntrials: 1\nduration_s: 3\n"
    "imu: {preset: xsens_mtw}\n"
    "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n"
    "realism: {preset: realistic}\n";
constexpr const char* kGoldenOverground =
    "name: golden_overground\nkind: walking\nseed: 10\nsubjects: 2\ntrials: 1\nduration_s: 2\n"
    "imu: {preset: xsens_mtw, jitter_sigma_us: 100}\nfield: {preset: plates_walkway}\n"
    "walking: {mode: overground, static_s: 0.5, functional_s: 2, hip_abduction_s: 2, transition_s: "
    "0.5}\n";

simgen::Scenario Load(const rfutest::TempDir& dir, const std::string& name,
                      const std::string& yaml) {
  std::ofstream(dir / (name + ".yaml")) << yaml;
  return simgen::LoadScenario(dir / (name + ".yaml"));
}

// FNV-1a over every CSV file of a dataset (relative path, NUL, bytes, NUL; paths in byte order):
// the manifest is left out, so that a new software version does not change the figure.
struct CsvHash {
  std::uint64_t hash = 0xCBF29CE484222325ull;
  std::size_t files = 0;
};
CsvHash HashCsvFiles(const fs::path& root) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file() && e.path().extension() == ".csv")
      files.push_back(fs::relative(e.path(), root).generic_string());
  }
  std::sort(files.begin(), files.end());
  CsvHash h;
  auto add = [&](const std::string& bytes) {
    for (const char c : bytes) {
      h.hash ^= static_cast<unsigned char>(c);
      h.hash *= 0x100000001B3ull;
    }
  };
  for (const auto& f : files) {
    add(f + std::string(1, '\0'));
    add(ReadFile(root / f) + std::string(1, '\0'));
  }
  h.files = files.size();
  return h;
}

// The datasets of generator version 2 (simgen/output/trial_writer.h; `rfulab generate --jobs 1`),
// regenerated once, in the commit that made version 2, from version 1's figures (those of commit
// ea5ab59, before the performance work): the datasets must stay byte for byte what they are. A
// change that means to alter the output raises the generator version and updates them.
TEST(SimgenEquivalence, DatasetsAreByteForByteThoseOfTheReferenceCodeForAnyJobs) {
  rfutest::TempDir dir;
  const struct {
    const char* name;
    const char* yaml;
    std::uint64_t hash;
    std::size_t files;
  } cases[] = {{"gimbal", kGoldenGimbal, 0x5a15fe2e93f5b963ull, 22},
               {"walking", kGoldenWalking, 0x5b1ae8f654a38824ull, 10},
               {"overground", kGoldenOverground, 0xa94295421fe753efull, 20},
               {"realistic", kGoldenRealistic, 0xabec7a630319e63eull, 11}};
  for (const auto& c : cases) {
    const simgen::Scenario sc = Load(dir, c.name, c.yaml);
    for (const int jobs : {1, 2}) {
      simgen::GenerateOptions o;
      o.jobs = jobs;
      const fs::path out = dir / fmt::format("{}_{}", c.name, jobs);
      simgen::GenerateDataset(sc, out, o);
      const CsvHash h = HashCsvFiles(out);
      EXPECT_EQ(h.files, c.files) << c.name;
      EXPECT_EQ(h.hash, c.hash) << c.name << " --jobs " << jobs << ": got 0x" << std::hex << h.hash;
    }
  }
}

// Records the order in which rows reach the tables.
class RecordingTables final : public simgen::TableOutput {
 public:
  struct Event {
    std::string table;
    std::size_t row;
  };
  std::unique_ptr<simgen::TableSink> Open(const fs::path& path,
                                          const std::vector<std::string>& cols) override {
    return std::make_unique<Sink>(this, path.filename().string(), cols.size());
  }
  std::vector<Event> events;
  std::map<std::string, std::size_t> columns;

 private:
  class Sink final : public simgen::TableSink {
   public:
    Sink(RecordingTables* owner, std::string name, std::size_t ncols)
        : owner_(owner), name_(std::move(name)) {
      std::lock_guard<std::mutex> lock(owner_->mutex_);
      owner_->columns[name_] = ncols;
    }
    void Close() override {}

   private:
    void Write(std::span<const double> values) override {
      std::lock_guard<std::mutex> lock(owner_->mutex_);
      EXPECT_EQ(values.size(), owner_->columns[name_]) << name_;
      owner_->events.push_back({name_, rows_++});
    }
    RecordingTables* owner_;
    std::string name_;
    std::size_t rows_ = 0;
  };
  std::mutex mutex_;
};

TEST(SimgenStreaming, EveryRowReachesItsTableAsSoonAsItsSampleIsSimulated) {
  rfutest::TempDir dir;
  const simgen::Scenario sc = Load(dir, "walking", kGoldenWalking);
  RecordingTables rec;
  simgen::GenerateOptions o;
  o.jobs = 1;
  o.tables = &rec;
  simgen::GenerateDataset(sc, dir / "out", o);
  // The per-sample tables (IMU, truth, angles) advance together: no table is ever more than one row
  // ahead of another, so nothing of the trial is held back in memory.
  std::map<std::string, std::size_t> rows;
  for (const auto& e : rec.events) {
    rows[e.table] = e.row + 1;
    std::size_t lo = std::numeric_limits<std::size_t>::max(), hi = 0;
    for (const auto& [name, n] : rows) {
      lo = std::min(lo, n);
      hi = std::max(hi, n);
    }
    if (rows.size() == 9) {
      ASSERT_LE(hi - lo, 1u) << "at " << e.table << " row " << e.row;
    }
  }
  ASSERT_EQ(rows.size(), 9u);  // 4 IMU + 4 truth + angles
  // Only the manifest and phases.csv went to disk.
  EXPECT_TRUE(fs::exists(dir / "out/manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "out/trials/s01_t1/phases.csv"));
  EXPECT_FALSE(fs::exists(dir / "out/trials/s01_t1/thigh.csv"));
  const auto manifest = nlohmann::json::parse(ReadFile(dir / "out/manifest.json"));
  EXPECT_EQ(rows["thigh.csv"], manifest.at("trials").at(0).at("imu_samples").get<std::size_t>());
}

TEST(SimgenStreaming, DiscardTablesCountsWhatTheCsvFilesHold) {
  rfutest::TempDir dir;
  const simgen::Scenario sc = Load(dir, "gimbal", kGoldenGimbal);
  simgen::GenerateDataset(sc, dir / "csv");
  simgen::DiscardTables discard;
  simgen::GenerateOptions o;
  o.tables = &discard;
  simgen::GenerateDataset(sc, dir / "none", o);
  std::size_t rows = 0, values = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "csv")) {
    if (!e.is_regular_file() || e.path().extension() != ".csv" ||
        e.path().filename() == "phases.csv")
      continue;
    const dataset::Table t = dataset::ReadTable(e.path());
    rows += t.rows();
    values += t.rows() * t.columns.size();
  }
  EXPECT_EQ(discard.rows(), rows);
  EXPECT_EQ(discard.values(), values);
  EXPECT_TRUE(std::isfinite(discard.checksum()));
  EXPECT_NE(discard.checksum(), 0.0);
}

// The CSV writer of simgen and dataset::CsvWriter give the same bytes for any double.
TEST(CsvFiles, WritesTheBytesOfDatasetCsvWriter) {
  rfutest::TempDir dir;
  std::vector<double> v = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.1,
                           1e-4,
                           1e-5,
                           9.999e-5,
                           1e15,
                           1e16,
                           9999999999999998.0,
                           1234567890123456.0,
                           12345678901234567.0,
                           1e21,
                           1e22,
                           1e100,
                           1e-100,
                           5e-324,
                           -5e-324,
                           2.2250738585072014e-308,
                           1.7976931348623157e308,
                           -1.7976931348623157e308,
                           std::numeric_limits<double>::quiet_NaN(),
                           -std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           0.0021305288720633907,
                           9.81,
                           123.456,
                           100.0,
                           1.5e300,
                           3.0e-7};
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i)
    v.push_back(u(rng) * std::pow(10.0, static_cast<int>(rng() % 48) - 24));
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t bits = rng();
    v.push_back(std::bit_cast<double>(bits));  // any pattern, NaNs and subnormals included
  }
  for (int i = 0; i < 5000; ++i) v.push_back(v[rng() % v.size()]);  // repeats: the number cache
  constexpr std::size_t kCols = 7;
  while (v.size() % kCols) v.push_back(0.5);
  const std::vector<std::string> cols = {"t_s", "a", "b", "c", "d", "e", "f"};
  {
    dataset::CsvWriter ref(dir / "ref.csv", cols);
    const auto fast = simgen::CsvFiles().Open(dir / "fast.csv", cols);
    for (std::size_t i = 0; i < v.size(); i += kCols) {
      const std::span<const double> row(v.data() + i, kCols);
      ref.Row(row);
      fast->Row(row);
    }
    ref.Close();
    fast->Close();
  }
  const std::string a = ReadFile(dir / "ref.csv"), b = ReadFile(dir / "fast.csv");
  EXPECT_GT(a.size(), std::size_t{1} << 17);  // more than one buffer's worth
  EXPECT_TRUE(a == b) << "first difference at byte "
                      << std::mismatch(a.begin(), a.end(), b.begin(), b.end()).first - a.begin();
}

TEST(CsvFiles, RefusesWrongRowsAndMissingFolders) {
  rfutest::TempDir dir;
  const auto sink = simgen::CsvFiles().Open(dir / "x.csv", {"t_s", "a"});
  EXPECT_THROW(sink->Row({1.0}), std::logic_error);
  sink->Row({1.0, 2.0});
  sink->Close();
  EXPECT_EQ(ReadFile(dir / "x.csv"), "t_s,a\n1,2\n");
  EXPECT_THROW(simgen::CsvFiles().Open(dir / "missing" / "x.csv", {"t_s"}), dataset::IoError);
}

TEST(KinematicSensors, SmallDataGivesTheValuesOfAFullMjDataWithAWideStackMargin) {
  const fs::path file = fs::path(rfulab::kModelsDir) / "lower_limb.xml";
  const simgen::MjModelPtr m = simgen::LoadModel(file);
  simgen::KinematicSensors ks(m.get(), file, {"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"});
  int sites[4];
  for (std::size_t i = 0; i < 4; ++i) {
    const char* names[] = {"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"};
    sites[i] = mj_name2id(m.get(), mjOBJ_SITE, names[i]);
  }
  const simgen::MjDataPtr full(mj_makeData(m.get()));
  const auto subjects = simgen::MakePopulation(1, {}, 3);
  const simgen::WalkingMotion motion(subjects[0], {}, 30, 5);
  constexpr std::size_t kN = simgen::kLimbDofs.size();
  const simgen::LimbLayout layout = simgen::LimbQposLayout(m.get(), file);
  const auto nq = static_cast<std::size_t>(m->nq);
  for (double t = 0.0; t < motion.duration_s(); t += 0.37) {
    std::array<double, kN> lq{}, lqd{}, lqdd{};
    motion.Eval(t, lq.data(), lqd.data(), lqdd.data());
    // The knee's slide off 0, so that its terms count too.
    const double x = 0.004 * std::sin(t);
    std::vector<double> q(nq), qd(nq), qdd(nq);
    layout.Scatter(lq.data(), x, q.data());
    layout.Scatter(lqd.data(), 0.004 * std::cos(t), qd.data());
    layout.Scatter(lqdd.data(), -x, qdd.data());
    ks.Evaluate(q.data(), qd.data(), qdd.data());
    mjData* d = full.get();
    std::copy(q.begin(), q.end(), d->qpos);
    std::copy(qd.begin(), qd.end(), d->qvel);
    std::copy(qdd.begin(), qdd.end(), d->qacc);
    mj_kinematics(m.get(), d);
    mj_comPos(m.get(), d);
    mj_comVel(m.get(), d);
    mj_sensorVel(m.get(), d);
    mj_sensorAcc(m.get(), d);
    // Each site's signals are MuJoCo's own gyro and accelerometer readings, bit for bit.
    for (int s = 0; s < m->nsensor; ++s) {
      ASSERT_EQ(m->sensor_objtype[s], mjOBJ_SITE);
      const auto i = static_cast<std::size_t>(
          std::find(std::begin(sites), std::end(sites), m->sensor_objid[s]) - std::begin(sites));
      ASSERT_LT(i, std::size(sites));
      const simgen::SiteState site = ks.Site(i);
      const bool gyro = m->sensor_type[s] == mjSENS_GYRO;
      ASSERT_TRUE(gyro || m->sensor_type[s] == mjSENS_ACCELEROMETER);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(gyro ? site.gyr[c] : site.acc[c], d->sensordata[m->sensor_adr[s] + c])
            << t << " sensor " << s;
      }
    }
    for (int i = 0; i < 3 * m->nsite; ++i) ASSERT_EQ(ks.data()->site_xpos[i], d->site_xpos[i]) << t;
    for (int i = 0; i < 9 * m->nsite; ++i) ASSERT_EQ(ks.data()->site_xmat[i], d->site_xmat[i]) << t;
  }
  EXPECT_LT(ks.data()->nstack, m->nstack);
  EXPECT_LT(100 * ks.data()->maxuse_stack, ks.data()->nstack);  // 1 % of the stack is plenty
}

TEST(ManualMotion, PositionIsExactlyEvalsPosition) {
  const simgen::ManualMotion motion({}, 60.0, 17);
  for (double t = 0.0; t < 60.0; t += 0.0123) ASSERT_EQ(motion.Position(t), motion.Eval(t).q) << t;
}

// The envelope as it was evaluated before the binary search: every knot in turn.
simgen::Kin1 WalkEnvelope(const simgen::ActivityEnvelope& env, double t) {
  double level = env.knots().empty() ? 0.0 : env.knots().front().from;
  for (const auto& k : env.knots()) {
    if (t < k.t_s) break;
    if (t >= k.t_s + env.ramp_s()) {
      level = k.to;
      continue;
    }
    const double u = (t - k.t_s) / env.ramp_s();
    const double s = u * u * u * (u * (6.0 * u - 15.0) + 10.0);
    const double ds = 30.0 * u * u * (u - 1.0) * (u - 1.0);
    const double dds = 60.0 * u * (2.0 * u * u - 3.0 * u + 1.0);
    const double d = k.to - k.from;
    return {k.from + d * s, d * ds / env.ramp_s(), d * dds / (env.ramp_s() * env.ramp_s())};
  }
  return {level, 0.0, 0.0};
}

TEST(ActivityEnvelope, FindsTheKnotByBinarySearchWithExactlyTheValuesOfTheWalk) {
  const simgen::ManualMotion motion({}, 300.0, 23);
  const simgen::ActivityEnvelope& env = motion.envelope();
  ASSERT_GT(env.knots().size(), 10u);
  // Knots that touch (a pause of exactly zero) and knots whose transitions overlap (the walk is
  // kept for them).
  const simgen::ActivityEnvelope touching({{1.0, 0.0, 1.0}, {2.5, 1.0, 0.0}, {4.0, 0.0, 1.0}}, 1.5);
  const simgen::ActivityEnvelope overlapping({{1.0, 0.0, 1.0}, {1.5, 1.0, 0.0}, {1.6, 0.0, 0.5}},
                                             1.5);
  for (const simgen::ActivityEnvelope* e : {&env, &touching, &overlapping}) {
    for (double t = -1.0; t < 310.0; t += 0.0137) {
      const simgen::Kin1 a = e->Eval(t), b = WalkEnvelope(*e, t);
      ASSERT_EQ(a.q, b.q) << t;
      ASSERT_EQ(a.qd, b.qd) << t;
      ASSERT_EQ(a.qdd, b.qdd) << t;
    }
    for (const auto& k : e->knots()) {  // at the knots and the ends of their transitions
      for (const double t : {k.t_s, k.t_s + e->ramp_s(), std::nextafter(k.t_s, -1.0),
                             std::nextafter(k.t_s + e->ramp_s(), -1.0)}) {
        ASSERT_EQ(e->Eval(t).q, WalkEnvelope(*e, t).q) << t;
      }
    }
  }
}

// The harmonics by angle addition (generator version 2) against cos(k phase) and sin(k phase) from
// the C library, and the curve through them against the curve evaluated with those. The bound: each
// addition step rounds by about an ulp, and the library's reference has k phase's own rounding, an
// ulp of k phase (3.6e-15 at k phase = 30, 5.7e-14 at 240).
TEST(GaitCycle, SharedHarmonicsGiveTheCurveValuesToRounding) {
  for (double phase = -7.0; phase < 40.0; phase += 0.731) {
    const simgen::GaitHarmonics h(phase);
    for (std::size_t k = 1; k <= simgen::kGaitHarmonics; ++k) {
      const double kp = static_cast<double>(k) * phase;
      const double tol =
          8 * std::numeric_limits<double>::epsilon() * (static_cast<double>(k) + std::abs(kp));
      ASSERT_NEAR(h.cos_k[k - 1], std::cos(kp), tol) << "k " << k << " phase " << phase;
      ASSERT_NEAR(h.sin_k[k - 1], std::sin(kp), tol) << "k " << k << " phase " << phase;
    }
  }
  for (const auto& curve : simgen::NormativeGaitCurves()) {
    double scale = std::abs(curve.coef_deg[0]);
    for (std::size_t k = 1; k <= simgen::kGaitHarmonics; ++k)
      scale += static_cast<double>(k * k) *
               (std::abs(curve.coef_deg[2 * k - 1]) + std::abs(curve.coef_deg[2 * k]));
    for (double phase = -7.0; phase < 40.0; phase += 0.731) {
      const simgen::CurveValue a = simgen::EvalCurve(curve, simgen::GaitHarmonics(phase));
      simgen::CurveValue b;
      b.f = curve.coef_deg[0];
      for (std::size_t k = 1; k <= simgen::kGaitHarmonics; ++k) {
        const double kd = static_cast<double>(k);
        const double c = std::cos(kd * phase), s = std::sin(kd * phase);
        const double ak = curve.coef_deg[2 * k - 1], bk = curve.coef_deg[2 * k];
        b.f += ak * c + bk * s;
        b.df += kd * (-ak * s + bk * c);
        b.ddf += -kd * kd * (ak * c + bk * s);
      }
      const double tol = 1e-13 * scale * (1 + std::abs(phase));
      ASSERT_NEAR(a.f, b.f, tol) << curve.name;
      ASSERT_NEAR(a.df, b.df, tol) << curve.name;
      ASSERT_NEAR(a.ddf, b.ddf, tol) << curve.name;
    }
  }
}

// The modulations' angle addition holds one grid cell's sines (walking_motion.cc, Sines): the state
// at an instant must still be a function of the instant alone, bit for bit, whatever was evaluated
// before (the IMUs that share an instant share its evaluation). Forward, backward and shuffled
// across cells, in one object and in a fresh one; with stride and amplitude variation on.
TEST(WalkingMotion, StateAtAnInstantDoesNotDependOnTheInstantsBefore) {
  simgen::WalkingParams p;
  p.stride_variability_pct = 3.0;
  const auto subjects = simgen::MakePopulation(1, p, 3);
  const simgen::WalkingMotion a(subjects[0], p, 30, 5);
  constexpr std::size_t kN = simgen::kLimbDofs.size();
  std::vector<double> times;
  for (double t = 0.0; t < a.duration_s(); t += 0.0137) times.push_back(t);
  auto eval = [&](const simgen::WalkingMotion& m, double t) {
    std::array<double, 3 * kN> out{};
    m.Eval(t, out.data(), out.data() + kN, out.data() + 2 * kN);
    return out;
  };
  std::vector<std::array<double, 3 * kN>> forward;
  for (const double t : times) forward.push_back(eval(a, t));
  std::vector<std::size_t> order(times.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937_64(1));
  const simgen::WalkingMotion b(subjects[0], p, 30, 5);
  for (const std::size_t i : order) {
    const auto x = eval(a, times[i]), y = eval(b, times[i]);
    for (std::size_t j = 0; j < x.size(); ++j) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(x[j]), std::bit_cast<std::uint64_t>(forward[i][j]))
          << "t " << times[i] << " value " << j;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(y[j]), std::bit_cast<std::uint64_t>(forward[i][j]));
    }
  }
}

TEST(ImuErrorModel, ProcessesWithZeroSigmaStayExactlyAtTheirStart) {
  simgen::ImuErrorParams p =
      simgen::ImuErrorParams::Mpu9250();  // no accelerometer instability, no random walks
  p.clock_ppm_sigma = 0.0;
  simgen::ImuErrorModel model(p, 0.01, 3);
  const simgen::ImuTruth truth{rfu::Vec3(0.1, 0.2, 0.3), rfu::Vec3(0.0, 0.5, 9.8),
                               rfu::Vec3(20, 10, -40)};
  const rfu::Vec3 acc_bias0 = model.device().acc_bias0;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(model.SampleInstant(k)),
              std::bit_cast<std::uint64_t>(model.Timestamp(k)));
    const simgen::ImuReading r = model.Apply(truth);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(r.acc_bias[i], acc_bias0[i]);
  }
}

// The stream's definition (simgen/core/rng.h): mt19937_64 and Boost.Random's ziggurat on it.
// Skipped draws leave every later value where it was. (The distribution itself is checked against
// the normal CDF in imu_error_model_test.cc.)
TEST(Rng, SkipNormalAdvancesTheStreamExactlyAsNormalDoes) {
  std::mt19937_64 engine(42);
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> reference;
  for (int i = 0; i < 1000; ++i) reference.push_back(normal(engine));
  simgen::Rng rng(42);
  std::mt19937_64 pattern(7);
  for (std::size_t k = 0; k < reference.size(); ++k) {
    if (pattern() % 3 == 0) {
      rng.SkipNormal();
    } else {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(rng.Normal()),
                std::bit_cast<std::uint64_t>(reference[k]))
          << "draw " << k;
    }
  }
}

}  // namespace
