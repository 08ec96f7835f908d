#include "simgen/output/async_tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <span>
#include <stdexcept>
#include <utility>

namespace simgen {

void AsyncTablesParams::Validate() const {
  if (block_rows < 1) throw std::invalid_argument("async tables: block_rows = 0: must be >= 1");
  if (queue_blocks < 1) throw std::invalid_argument("async tables: queue_blocks = 0: must be >= 1");
}

struct AsyncTables::Stream {
  std::unique_ptr<TableSink> inner;  // used by the writer thread alone while jobs are queued
  std::string path;
  std::size_t ncols = 0;
  std::size_t queued = 0;                  // jobs queued or being written (under mutex_)
  std::vector<std::vector<double>> spare;  // written blocks for reuse (under mutex_)
  std::exception_ptr error;                // set by the writer before `failed`
  std::atomic<bool> failed{false};
};

class AsyncTables::Sink final : public TableSink {
 public:
  Sink(AsyncTables& out, std::unique_ptr<Stream> s) : out_(out), s_(std::move(s)) {
    block_.reserve(out_.params_.block_rows * s_->ncols);
  }
  Sink(const Sink&) = delete;
  Sink& operator=(const Sink&) = delete;
  // Abandoned (an exception unwinding the generation): the writer finishes with the inner sink
  // before it is destroyed here, unclosed, as it would have been without this output.
  ~Sink() override {
    if (!closed_) out_.WaitIdle(*s_);
  }

  void Close() override {
    if (closed_) return;
    if (!block_.empty()) out_.Push(*s_, Job{s_.get(), std::move(block_)});
    out_.Push(*s_, Job{s_.get(), {}, true});
    out_.WaitIdle(*s_);
    closed_ = true;
    if (s_->failed.load(std::memory_order_acquire)) std::rethrow_exception(s_->error);
  }

 private:
  void Write(std::span<const double> values) override {
    if (closed_)
      throw std::logic_error(fmt::format("{}: row after the table was closed", s_->path));
    if (values.size() != s_->ncols) {
      throw std::logic_error(
          fmt::format("{}: row with {} values for {} columns", s_->path, values.size(), s_->ncols));
    }
    if (s_->failed.load(std::memory_order_acquire)) std::rethrow_exception(s_->error);
    block_.insert(block_.end(), values.begin(), values.end());
    if (block_.size() >= out_.params_.block_rows * s_->ncols) {
      out_.Push(*s_, Job{s_.get(), std::move(block_)});
      block_ = out_.TakeSpare(*s_);
    }
  }

  AsyncTables& out_;
  std::unique_ptr<Stream> s_;
  std::vector<double> block_;
  bool closed_ = false;
};

AsyncTables::AsyncTables(TableOutput& inner, const AsyncTablesParams& params)
    : inner_(inner), params_(params) {
  params_.Validate();
  writer_ = std::thread([this] { Run(); });
}

AsyncTables::~AsyncTables() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  work_.notify_all();
  writer_.join();
}

std::unique_ptr<TableSink> AsyncTables::Open(const std::filesystem::path& path,
                                             const std::vector<std::string>& columns) {
  if (columns.empty()) return inner_.Open(path, columns);  // no values to hand over
  auto s = std::make_unique<Stream>();
  s->inner = inner_.Open(path, columns);
  s->path = path.string();
  s->ncols = columns.size();
  // Room for every block that can be out at once (queued, being written, the one filling), so that
  // the writer returning a block never allocates.
  s->spare.reserve(params_.queue_blocks + 2);
  return std::make_unique<Sink>(*this, std::move(s));
}

void AsyncTables::WritePhases(const std::filesystem::path& path,
                              const std::vector<dataset::Phase>& phases) {
  inner_.WritePhases(path, phases);
}

std::size_t AsyncTables::max_queued_blocks() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return max_queued_;
}

void AsyncTables::Push(Stream& s, Job job) {
  std::unique_lock<std::mutex> lock(mutex_);
  progress_.wait(lock, [&] { return s.queued < params_.queue_blocks; });
  ++s.queued;
  max_queued_ = std::max(max_queued_, s.queued);
  jobs_.push_back(std::move(job));
  lock.unlock();
  work_.notify_one();
}

std::vector<double> AsyncTables::TakeSpare(Stream& s) {
  std::vector<double> block;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!s.spare.empty()) {
      block = std::move(s.spare.back());
      s.spare.pop_back();
    }
  }
  if (block.capacity() == 0) block.reserve(params_.block_rows * s.ncols);
  return block;
}

void AsyncTables::WaitIdle(Stream& s) {
  std::unique_lock<std::mutex> lock(mutex_);
  progress_.wait(lock, [&] { return s.queued == 0; });
}

void AsyncTables::Run() {
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex_);
    work_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stop_, and nothing left
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    Stream& s = *job.stream;
    if (!s.failed.load(std::memory_order_relaxed)) {
      try {
        if (job.close) {
          s.inner->Close();
        } else {
          const std::span<const double> all(job.block);
          for (std::size_t i = 0; i + s.ncols <= all.size(); i += s.ncols)
            s.inner->Row(all.subspan(i, s.ncols));
        }
      } catch (...) {
        s.error = std::current_exception();
        s.failed.store(true, std::memory_order_release);
      }
    }
    lock.lock();
    if (!job.close) {
      job.block.clear();
      s.spare.push_back(std::move(job.block));
    }
    --s.queued;
    lock.unlock();
    progress_.notify_all();
  }
}

}  // namespace simgen
