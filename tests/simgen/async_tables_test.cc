// The writer thread (simgen/output/async_tables.h): every row reaches its table in order, on the
// writer thread, with the queue bounded; errors come back to the generating thread; a generation
// writes the same bytes with and without it.
#include "simgen/output/async_tables.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dataset/dataset.h"
#include "simgen/generate.h"
#include "simgen/scenario/scenario.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

// Keeps every table's rows, and which thread wrote and closed it.
class Recorder final : public simgen::TableOutput {
 public:
  struct Table {
    std::vector<std::vector<double>> rows;
    std::thread::id writer;
    int closes = 0;
  };
  int fail_at_row = -1;                // a sink throws dataset::IoError at this row
  std::chrono::microseconds delay{0};  // per row

  std::unique_ptr<simgen::TableSink> Open(const fs::path& path,
                                          const std::vector<std::string>&) override {
    return std::make_unique<Sink>(*this, path.string());
  }
  Table table(const std::string& path) {
    std::lock_guard<std::mutex> lock(mutex);
    return tables[path];
  }

 private:
  class Sink final : public simgen::TableSink {
   public:
    Sink(Recorder& r, std::string path) : r_(r), path_(std::move(path)) {}
    void Close() override {
      std::lock_guard<std::mutex> lock(r_.mutex);
      ++r_.tables[path_].closes;
    }

   private:
    void Write(std::span<const double> values) override {
      if (r_.delay.count() > 0) std::this_thread::sleep_for(r_.delay);
      std::lock_guard<std::mutex> lock(r_.mutex);
      Table& t = r_.tables[path_];
      if (static_cast<int>(t.rows.size()) == r_.fail_at_row)
        throw dataset::IoError(path_ + ": write failed");
      t.rows.emplace_back(values.begin(), values.end());
      t.writer = std::this_thread::get_id();
    }
    Recorder& r_;
    std::string path_;
  };
  std::mutex mutex;
  std::map<std::string, Table> tables;
};

double Value(int stream, int row, int col) { return 1000.0 * stream + 10.0 * row + col + 0.25; }

TEST(AsyncTables, EveryRowReachesItsTableInOrderOnTheWriterThread) {
  Recorder rec;
  constexpr int kStreams = 3, kRows = 1001;
  const int ncols[kStreams] = {5, 1, 27};
  {
    simgen::AsyncTables out(rec, {7, 2});  // blocks of 7 rows: 1001 leaves a partial last block
    std::vector<std::unique_ptr<simgen::TableSink>> sinks;
    for (int s = 0; s < kStreams; ++s)
      sinks.push_back(out.Open("t" + std::to_string(s), std::vector<std::string>(ncols[s], "c")));
    for (int r = 0; r < kRows; ++r) {
      for (int s = 0; s < kStreams; ++s) {
        std::vector<double> row;
        for (int c = 0; c < ncols[s]; ++c) row.push_back(Value(s, r, c));
        sinks[s]->Row(row);
      }
    }
    for (auto& s : sinks) s->Close();
    EXPECT_LE(out.max_queued_blocks(), 2u);
  }
  for (int s = 0; s < kStreams; ++s) {
    const Recorder::Table t = rec.table("t" + std::to_string(s));
    ASSERT_EQ(t.rows.size(), static_cast<std::size_t>(kRows)) << s;
    for (int r = 0; r < kRows; ++r) {
      ASSERT_EQ(t.rows[r].size(), static_cast<std::size_t>(ncols[s]));
      for (int c = 0; c < ncols[s]; ++c) ASSERT_EQ(t.rows[r][c], Value(s, r, c));
    }
    EXPECT_EQ(t.closes, 1);
    EXPECT_NE(t.writer, std::this_thread::get_id());  // written beside the caller
  }
}

TEST(AsyncTables, ASlowWriterHoldsTheQueueAtItsBound) {
  Recorder rec;
  rec.delay = std::chrono::microseconds(200);
  simgen::AsyncTables out(rec, {4, 3});
  auto sink = out.Open("slow", {"a", "b"});
  for (int r = 0; r < 200; ++r) sink->Row({double(r), -double(r)});
  sink->Close();
  // The generator, far faster than the writer, got ahead by the bound and never further (2 allows
  // for a scheduler that held it back throughout).
  EXPECT_LE(out.max_queued_blocks(), 3u);
  EXPECT_GE(out.max_queued_blocks(), 2u);
  EXPECT_EQ(rec.table("slow").rows.size(), 200u);
}

TEST(AsyncTables, AWriteErrorComesBackFromCloseAndFromLaterRows) {
  Recorder rec;
  rec.fail_at_row = 50;
  simgen::AsyncTables out(rec, {8, 2});
  auto sink = out.Open("bad", {"a"});
  bool thrown_by_row = false;
  try {
    for (int r = 0; r < 100000; ++r) sink->Row({double(r)});
  } catch (const dataset::IoError& e) {
    thrown_by_row = true;
    EXPECT_STREQ(e.what(), "bad: write failed");
  }
  EXPECT_TRUE(thrown_by_row);  // the generator stops soon after the writer failed
  try {
    sink->Close();
    ADD_FAILURE() << "Close did not report the write error";
  } catch (const dataset::IoError& e) {
    EXPECT_STREQ(e.what(), "bad: write failed");
  }
  EXPECT_EQ(rec.table("bad").rows.size(), 50u);
  EXPECT_EQ(rec.table("bad").closes, 0);  // the failed table is not closed as if complete
}

TEST(AsyncTables, AWrongRowIsRefusedAtOnceAndAnAbandonedTableIsNotClosed) {
  Recorder rec;
  simgen::AsyncTables out(rec);
  {
    auto sink = out.Open("short", {"a", "b", "c"});
    sink->Row({1.0, 2.0, 3.0});
    EXPECT_THROW(sink->Row({1.0, 2.0}), std::logic_error);
  }  // abandoned: the writer is done with it before it goes
  EXPECT_EQ(rec.table("short").closes, 0);
  {
    auto sink = out.Open("closed", {"a"});
    sink->Row({1.0});
    sink->Close();
    EXPECT_THROW(sink->Row({2.0}), std::logic_error);  // not lost in a block nobody writes
    EXPECT_EQ(rec.table("closed").rows.size(), 1u);
  }
  EXPECT_THROW(simgen::AsyncTablesParams({0, 1}).Validate(), std::invalid_argument);
  EXPECT_THROW(simgen::AsyncTablesParams({1, 0}).Validate(), std::invalid_argument);
}

std::map<std::string, std::string> ReadTree(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    out[fs::relative(e.path(), root).generic_string()] = ss.str();
  }
  return out;
}

// A walking trial with the realistic preset (its optical reference is a table of its own) and a
// gimbal with every IMU at its own instants, with and without the writer thread, one and two jobs.
TEST(AsyncTables, GenerationWritesTheSameBytesWithAndWithoutTheWriterThread) {
  rfutest::TempDir dir;
  const char* yamls[] = {
      "name: a\nkind: walking\nseed: 3\nsubjects: 1\ntrials: 2\nduration_s: 3\n"
      "walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}\n"
      "realism: {preset: realistic}\n",
      "name: b\nkind: gimbal\nseed: 4\ntrials: 2\nduration_s: 3\nimu: {preset: mpu9250}\n"
      "analysis: {subset_s: 2}\n"};
  int k = 0;
  for (const char* yaml : yamls) {
    const fs::path file = dir.path() / ("s" + std::to_string(k++) + ".yaml");
    std::ofstream(file) << yaml;
    const simgen::Scenario sc = simgen::LoadScenario(file);
    std::map<std::string, std::string> first;
    for (const bool thread : {false, true}) {
      for (const int jobs : {1, 2}) {
        simgen::GenerateOptions o;
        o.write_thread = thread;
        o.jobs = jobs;
        const fs::path out = dir.path() / fmt::format("{}_{}_{}", k, thread, jobs);
        simgen::GenerateDataset(sc, out, o);
        const auto tree = ReadTree(out);
        if (first.empty()) {
          first = tree;
          ASSERT_GT(first.size(), 5u);
        } else {
          EXPECT_EQ(tree, first) << "thread " << thread << " jobs " << jobs;
        }
      }
    }
  }
}

}  // namespace
