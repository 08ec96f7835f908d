// Interrupted runs: `rfulab generate` killed by SIGINT or SIGTERM in the middle of writing never leaves a
// dataset that looks complete, and the next run clears what it left and writes exactly the bytes of an
// uninterrupted run. An interrupted --overwrite keeps the old dataset as it was.

#include <chrono>
#include <thread>

#include "dataset/dataset.h"
#include "run_cli.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

// A walking scenario that takes about a second in a Release build (several in a sanitizer build): long enough
// to be caught in the middle, short enough to run three times per test.
const std::string kScenario =
    "kind: walking\nseed: 5\nsubjects: 1\ntrials: 2\nduration_s: 60\n"
    "walking: {static_s: 2, functional_s: 5, hip_abduction_s: 4}\n";

class Interrupt : public ::testing::Test {
 protected:
  void SetUp() override {
    rfutest::WriteFile(scenario_, kScenario);
    const auto r = robust::Rfulab({"generate", scenario_.string(), "--out", reference_.string()}, logs_.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }

  // Starts `generate` into out_, waits until it has written IMU samples into its staging directory, sends
  // `sig`, and checks that the signal ended it.
  void GenerateAndInterrupt(int sig, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"generate", scenario_.string(), "--out", out_.string(), "--jobs", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    robust::Process p(args, logs_.path());
    ASSERT_GT(p.pid(), 0);
    const fs::path first_imu = staging_ / "trials/s01_t1/pelvis.csv";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    std::error_code ec;
    while (p.Running() && std::chrono::steady_clock::now() < deadline &&
           !(fs::exists(first_imu, ec) && fs::file_size(first_imu, ec) > 4096)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_TRUE(p.Running()) << "the run ended before it could be interrupted: make kScenario longer";
    ASSERT_EQ(::kill(p.pid(), sig), 0);
    const robust::Result r = p.Wait();
    // Ended by the signal itself: by its default action, or re-raised after the cleanup (dataset/interrupt.h).
    EXPECT_EQ(r.signal, sig) << "exit status " << r.status << ": " << r.err;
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
    const auto r = robust::Rfulab({"generate", scenario_.string(), "--out", out_.string()}, logs_.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(fs::exists(staging_)) << "the rerun did not clear the staging directory";
    EXPECT_NO_THROW(dataset::ReadManifest(out_));
    EXPECT_TRUE(robust::SameTree(reference_, out_));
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
  EXPECT_TRUE(robust::SameTree(reference_, out_)) << "the old dataset was changed";
  ExpectStagingIsNoDataset();
  // A leftover staging directory does not stop the next run either.
  const auto r = robust::Rfulab({"generate", scenario_.string(), "--out", out_.string(), "--overwrite"},
                                logs_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(staging_));
  EXPECT_TRUE(robust::SameTree(reference_, out_));
}

}  // namespace
