// Tests of dataset/interrupt.h: SIGINT and SIGTERM remove the staging directories of live
// StagedDirs and end the process by the same signal; a committed directory stays. Each case runs in
// a child process (death test).

#include "dataset/interrupt.h"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include "dataset/dataset.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using ::testing::KilledBySignal;

// In the child: a staging directory with a file in it, then `sig` to itself; waits to be ended.
[[noreturn]] void StageAndSignal(const fs::path& out, int sig, bool commit_first) {
  dataset::InstallInterruptCleanup();
  dataset::InstallInterruptCleanup();  // a second call does nothing
  dataset::StagedDir staged(out, false);
  rfutest::WriteFile(staged.path() / "half_written.csv", "t_s\n0\n");
  if (commit_first) staged.Commit();
  std::raise(sig);
  std::this_thread::sleep_for(std::chrono::seconds(20));
  std::_Exit(0);  // not reached when the cleanup works
}

TEST(InterruptCleanupDeathTest, SigintRemovesTheStagingDirectory) {
  rfutest::TempDir tmp;
  EXPECT_EXIT(StageAndSignal(tmp / "out", SIGINT, false), KilledBySignal(SIGINT), "");
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(InterruptCleanupDeathTest, SigtermRemovesTheStagingDirectory) {
  rfutest::TempDir tmp;
  EXPECT_EXIT(StageAndSignal(tmp / "nested" / "out", SIGTERM, false), KilledBySignal(SIGTERM), "");
  EXPECT_FALSE(fs::exists(tmp / "nested" / "out.partial"));
  EXPECT_FALSE(fs::exists(tmp / "nested" / "out"));
}

TEST(InterruptCleanupDeathTest, ACommittedDirectoryStays) {
  rfutest::TempDir tmp;
  EXPECT_EXIT(StageAndSignal(tmp / "out", SIGINT, true), KilledBySignal(SIGINT), "");
  EXPECT_TRUE(fs::exists(tmp / "out" / "half_written.csv"));
  EXPECT_FALSE(fs::exists(tmp / "out.partial"));
}

TEST(InterruptCleanupDeathTest, AnIgnoredSignalStaysIgnored) {
  rfutest::TempDir tmp;
  EXPECT_EXIT(
      {
        std::signal(SIGTERM, SIG_IGN);
        dataset::InstallInterruptCleanup();
        dataset::StagedDir staged(tmp / "out", false);
        std::raise(SIGTERM);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        std::_Exit(fs::exists(staged.path()) ? 3 : 4);
      },
      ::testing::ExitedWithCode(3), "");
}

}  // namespace
