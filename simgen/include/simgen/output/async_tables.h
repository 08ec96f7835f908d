#pragma once
// Writing off the generating thread (issue #31, point 2): an output whose sinks hand their rows, a
// block at a time, to one writer thread, which passes them to another output's sinks (the CSV
// files or the HDF5 file) in the order they came. A trial's wall time is then about the larger of
// simulating and writing instead of their sum. Memory stays flat: each stream has a bounded queue
// (a generating thread that is ahead waits for the writer), and the blocks are reused.
//
// The bytes are those the other output writes by itself: each of its sinks receives the same rows
// in the same order, from one thread. A write error on the writer thread is thrown by the sink's
// next Row() or by its Close(), as the other output's sink would have thrown it.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "simgen/output/table_sink.h"

namespace simgen {

struct AsyncTablesParams {
  std::size_t block_rows = 256;  // rows handed over at once
  std::size_t queue_blocks = 4;  // full blocks a stream may have waiting for the writer
  void Validate() const;         // both >= 1 (std::invalid_argument naming the field)
};

class AsyncTables final : public TableOutput {
 public:
  // `inner` must outlive this object; its Open() is called on the calling thread, and each of its
  // sinks is then used by the writer thread alone.
  explicit AsyncTables(TableOutput& inner, const AsyncTablesParams& params = {});
  // Every sink must be gone first (closed or abandoned); joins the writer thread.
  ~AsyncTables() override;
  AsyncTables(const AsyncTables&) = delete;
  AsyncTables& operator=(const AsyncTables&) = delete;

  std::unique_ptr<TableSink> Open(const std::filesystem::path& path,
                                  const std::vector<std::string>& columns) override;
  // Straight to the inner output, on the calling thread (a file of its own, or the HDF5 file,
  // whose library serialises threads).
  void WritePhases(const std::filesystem::path& path,
                   const std::vector<dataset::Phase>& phases) override;

  // For tests: the most full blocks any stream had waiting at once.
  std::size_t max_queued_blocks() const;

 private:
  class Sink;
  struct Stream;  // one sink's queue and state, shared by the sink and the writer
  struct Job {
    Stream* stream;
    std::vector<double> block;  // rows, row-major; empty with `close`
    bool close = false;
  };
  void Push(Stream& s, Job job);             // waits while the stream's queue is full
  std::vector<double> TakeSpare(Stream& s);  // an empty block, reused where one is written
  void WaitIdle(Stream& s);                  // until the writer has done the stream's jobs
  void Run();

  TableOutput& inner_;
  AsyncTablesParams params_;
  mutable std::mutex mutex_;
  std::condition_variable work_, progress_;
  std::deque<Job> jobs_;
  std::size_t max_queued_ = 0;
  bool stop_ = false;
  std::thread writer_;
};

}  // namespace simgen
