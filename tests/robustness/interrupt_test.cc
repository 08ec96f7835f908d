// Interrupted runs: `rfulab generate` killed by SIGINT or SIGTERM in the middle of writing never
// leaves a dataset that looks complete, and the next run clears what it left and writes exactly the
// bytes of an uninterrupted run. An interrupted --overwrite keeps the old dataset as it was. The
// same for `rfulab estimate`; an interrupted `rfulab sweep` keeps its finished jobs, and the rerun
// runs only the others and merges the same bytes as an uninterrupted sweep.

#include <fmt/format.h>

#include <chrono>
#include <functional>
#include <thread>

#include "dataset/dataset.h"
#include "run_cli.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

// A walking scenario that takes about a second in a Release build (several in a sanitizer build):
// long enough to be caught in the middle, short enough to run three times per test.
const std::string kScenario =
    "kind: walking\nseed: 5\nsubjects: 1\ntrials: 2\nduration_s: 60\n"
    "walking: {static_s: 2, functional_s: 5, hip_abduction_s: 4}\n";

class Interrupt : public ::testing::Test {
 protected:
  void SetUp() override {
    rfutest::WriteFile(scenario_, kScenario);
    const auto r = robust::Rfulab({"generate", scenario_.string(), "--out", reference_.string()},
                                  logs_.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }

  // Starts rfulab with `args`, waits until `ready()` holds (the run is in the middle of its work),
  // sends `sig`, and checks that the signal ended it.
  void RunAndInterrupt(const std::vector<std::string>& args, const std::function<bool()>& ready,
                       int sig) {
    robust::Process p(args, logs_.path());
    ASSERT_GT(p.pid(), 0);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (p.Running() && std::chrono::steady_clock::now() < deadline && !ready()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_TRUE(p.Running())
        << "the run ended before it could be interrupted: make its work longer";
    ASSERT_EQ(::kill(p.pid(), sig), 0);
    const robust::Result r = p.Wait();
    // Ended by the signal itself: by its default action, or re-raised after the cleanup
    // (dataset/interrupt.h).
    EXPECT_EQ(r.signal, sig) << "exit status " << r.status << ": " << r.err;
  }

  // Starts `generate` into out_, waits until it has written IMU samples into its staging directory,
  // sends `sig`.
  void GenerateAndInterrupt(int sig, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"generate",    scenario_.string(), "--out",
                                     out_.string(), "--jobs",           "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    const fs::path first_imu = staging_ / "trials/s01_t1/pelvis.csv";
    RunAndInterrupt(
        args,
        [&] {
          std::error_code ec;
          return fs::exists(first_imu, ec) && fs::file_size(first_imu, ec) > 4096;
        },
        sig);
  }

  // Nothing at out_ or its staging name reads as a complete dataset.
  void ExpectNoCompleteDataset() {
    EXPECT_FALSE(fs::exists(out_ / "manifest.json"));
    EXPECT_THROW(dataset::ReadManifest(out_), dataset::FormatError);
    ExpectStagingIsNoDataset();
  }

  // A staging directory left by the killed process never reads as a dataset.
  void ExpectStagingIsNoDataset() {
    if (fs::exists(staging_)) {
      EXPECT_THROW(dataset::ReadManifest(staging_), dataset::FormatError);
    }
  }

  void RerunAndCompare() {
    const auto r =
        robust::Rfulab({"generate", scenario_.string(), "--out", out_.string()}, logs_.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(fs::exists(staging_)) << "the rerun did not clear the staging directory";
    EXPECT_NO_THROW(dataset::ReadManifest(out_));
    EXPECT_TRUE(rfutest::SameTree(reference_, out_));
  }

  rfutest::TempDir tmp_;
  rfutest::TempDir logs_;
  fs::path scenario_ = tmp_ / "walk.yaml";
  fs::path reference_ = tmp_ / "reference";
  fs::path out_ = tmp_ / "out";
  fs::path staging_ = tmp_ / "out.partial";
};

TEST_F(Interrupt, SigintLeavesNoCompleteDatasetAndTheRerunWritesTheSameBytes) {
  GenerateAndInterrupt(SIGINT);
  ExpectNoCompleteDataset();
  RerunAndCompare();
}

TEST_F(Interrupt, SigtermLeavesNoCompleteDatasetAndTheRerunWritesTheSameBytes) {
  GenerateAndInterrupt(SIGTERM);
  ExpectNoCompleteDataset();
  RerunAndCompare();
}

TEST_F(Interrupt, InterruptedOverwriteKeepsTheOldDataset) {
  fs::copy(reference_, out_, fs::copy_options::recursive);
  GenerateAndInterrupt(SIGTERM, {"--overwrite", "--seed", "6"});
  EXPECT_TRUE(rfutest::SameTree(reference_, out_)) << "the old dataset was changed";
  ExpectStagingIsNoDataset();
  // A leftover staging directory does not stop the next run either.
  const auto r = robust::Rfulab(
      {"generate", scenario_.string(), "--out", out_.string(), "--overwrite"}, logs_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(staging_));
  EXPECT_TRUE(rfutest::SameTree(reference_, out_));
}

TEST_F(Interrupt, InterruptedEstimateLeavesNoCompleteEstimatesAndTheRerunWritesTheSameBytes) {
  const fs::path est_ref = tmp_ / "est_reference", est = tmp_ / "est",
                 est_staging = tmp_ / "est.partial";
  auto r =
      robust::Rfulab({"estimate", reference_.string(), "--out", est_ref.string()}, logs_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  RunAndInterrupt(
      {"estimate", reference_.string(), "--out", est.string(), "--jobs", "1"},
      [&] {
        std::error_code ec;
        return fs::exists(est_staging / "s01_t1", ec);
      },
      SIGTERM);
  EXPECT_FALSE(fs::exists(est / "manifest.json"));
  EXPECT_FALSE(fs::exists(est_staging / "manifest.json"));
  r = robust::Rfulab({"estimate", reference_.string(), "--out", est.string()}, logs_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(est_staging));
  EXPECT_TRUE(rfutest::SameTree(est_ref, est));
}

TEST_F(Interrupt, InterruptedSweepKeepsFinishedJobsAndTheRerunMergesTheSameBytes) {
  rfutest::WriteFile(
      tmp_ / "base.yaml",
      "kind: walking\nseed: 8\nsubjects: 1\ntrials: 1\nduration_s: 10\n"
      "walking: {static_s: 1, functional_s: 3, hip_abduction_s: 2, transition_s: 0.5}\n");
  rfutest::WriteFile(tmp_ / "sweep.yaml",
                     "name: stop\nbase: base.yaml\nseeds: 2\nmethods: [none, gravity]\n"
                     "axes: [{key: imu.preset, values: [ideal, trigno_avanti, mpu9250]}]\n");
  const fs::path ref = tmp_ / "sweep_reference", out = tmp_ / "sweep";
  auto r = robust::Rfulab(
      {"sweep", (tmp_ / "sweep.yaml").string(), "--out", ref.string(), "--no-figures"},
      logs_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto finished_jobs = [&] {
    int n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out / "jobs", ec))
      n += e.path().extension() == ".csv" ? 1 : 0;
    return n;
  };
  RunAndInterrupt(
      {"sweep", (tmp_ / "sweep.yaml").string(), "--out", out.string(), "--no-figures", "--jobs",
       "1"},
      [&] { return finished_jobs() >= 2; }, SIGINT);
  const int kept = finished_jobs();
  EXPECT_GE(kept, 2);
  EXPECT_LT(kept, 6);
  for (const char* f : {"results.csv", "summary.csv", "report.md"})
    EXPECT_FALSE(fs::exists(out / f)) << f;
  r = robust::Rfulab(
      {"sweep", (tmp_ / "sweep.yaml").string(), "--out", out.string(), "--no-figures"},
      logs_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr(fmt::format("6 jobs; ran {}, already done {}, not done 0",
                                                      6 - kept, kept)));
  EXPECT_TRUE(rfutest::SameTree(ref, out));
}

}  // namespace
