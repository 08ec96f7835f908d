#include "simgen/output/table_sink.h"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "dataset/error.h"

namespace simgen {
namespace {

// Recently written numbers by their bits, per thread (direct-mapped): a trial writes each time
// stamp to nine files and has constant columns (biases, a fixed segment's pose) and repeated
// quantised readings, which then cost a copy instead of a conversion. The text depends on the bits
// alone, so a hit gives the same bytes.
struct NumberCache {
  static constexpr std::size_t kSlots = 256;
  struct Slot {
    std::uint64_t bits =
        0;  // +0.0, which never reaches the cache (zeros are written directly): empty
    std::size_t size = 0;
    std::array<char, 32> text{};
  };
  std::array<Slot, kSlots> slots;
};
thread_local NumberCache number_cache;

// Room one number may take in the buffer: the longest shortest-round-trip double has 24 characters
// ("-2.2250738585072014e-308"); a cache hit copies a whole slot.
constexpr std::size_t kNumberRoom = 32;

// The bytes of dataset::FormatNumber (shortest round trip through fmt's "{}"; "nan", "inf", "-inf";
// both zeros as "0") at `out`, which has kNumberRoom bytes of room; returns the end.
// tests/simgen/table_sink_test.cc checks that the two agree.
char* WriteNumber(char* out, double v) {
  if (std::isnan(v)) return std::copy_n("nan", 3, out);
  if (std::isinf(v)) return v > 0 ? std::copy_n("inf", 3, out) : std::copy_n("-inf", 4, out);
  if (v == 0.0) {
    *out = '0';
    return out + 1;
  }
  const auto bits = std::bit_cast<std::uint64_t>(v);
  NumberCache::Slot& slot = number_cache.slots[(bits * 0x9E3779B97F4A7C15ull) >> 56];
  if (slot.bits == bits) {
    std::memcpy(out, slot.text.data(), kNumberRoom);
    return out + slot.size;
  }
  char* end = fmt::format_to(out, FMT_COMPILE("{}"), v);
  slot.size = static_cast<std::size_t>(end - out);
  std::memcpy(slot.text.data(), out, slot.size);
  slot.bits = bits;
  return end;
}

// A CSV file written through one large buffer (dataset::CsvWriter writes each row through
// std::ofstream and formats each number into its own std::string).
class CsvFileSink final : public TableSink {
 public:
  CsvFileSink(const std::filesystem::path& path, const std::vector<std::string>& columns)
      : path_(path), ncols_(columns.size()), file_(std::fopen(path.c_str(), "wb")) {
    if (!file_) throw dataset::IoError(fmt::format("{}: cannot create file", path.string()));
    std::string header;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (i) header += ',';
      header += columns[i];
    }
    header += '\n';
    row_room_ = ncols_ * (kNumberRoom + 1) + 1;
    buffer_.resize(std::max(kFlushBytes, header.size()) + row_room_);
    end_ = std::copy(header.begin(), header.end(), buffer_.data());
  }
  CsvFileSink(const CsvFileSink&) = delete;
  CsvFileSink& operator=(const CsvFileSink&) = delete;
  ~CsvFileSink() override {
    if (file_) std::fclose(file_);
  }

  void Close() override {
    if (!file_) return;
    Flush();
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (failed_ || !closed) throw dataset::IoError(fmt::format("{}: write failed", path_.string()));
  }

 private:
  static constexpr std::size_t kFlushBytes = 1 << 16;

  void Write(std::span<const double> values) override {
    if (values.size() != ncols_) {
      throw std::logic_error(fmt::format("{}: row with {} values for {} columns", path_.string(),
                                         values.size(), ncols_));
    }
    if (static_cast<std::size_t>(buffer_.data() + buffer_.size() - end_) < row_room_) Flush();
    char* p = end_;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i) *p++ = ',';
      p = WriteNumber(p, values[i]);
    }
    *p++ = '\n';
    end_ = p;
    if (static_cast<std::size_t>(end_ - buffer_.data()) >= kFlushBytes) Flush();
  }

  void Flush() {
    const auto size = static_cast<std::size_t>(end_ - buffer_.data());
    if (size > 0 && std::fwrite(buffer_.data(), 1, size, file_) != size) failed_ = true;
    end_ = buffer_.data();
  }

  std::filesystem::path path_;
  std::size_t ncols_;
  std::FILE* file_;
  std::vector<char> buffer_;
  char* end_ = nullptr;       // end of the buffered bytes
  std::size_t row_room_ = 0;  // the most one row can take
  bool failed_ = false;
};

class CsvFileOutput final : public TableOutput {
 public:
  std::unique_ptr<TableSink> Open(const std::filesystem::path& path,
                                  const std::vector<std::string>& columns) override {
    return std::make_unique<CsvFileSink>(path, columns);
  }
};

}  // namespace

void TableOutput::WritePhases(const std::filesystem::path& path,
                              const std::vector<dataset::Phase>& phases) {
  dataset::WritePhases(path, phases);
}

TableOutput& CsvFiles() {
  static CsvFileOutput output;
  return output;
}

class DiscardTables::Sink final : public TableSink {
 public:
  explicit Sink(DiscardTables* owner) : owner_(owner) {}
  ~Sink() override { Close(); }
  void Close() override {
    if (!owner_) return;
    owner_->rows_ += rows_;
    owner_->values_ += values_;
    double old = owner_->checksum_.load();
    while (!owner_->checksum_.compare_exchange_weak(old, old + sum_)) {
    }
    owner_ = nullptr;
  }

 private:
  void Write(std::span<const double> values) override {
    for (const double v : values) sum_ += v;
    ++rows_;
    values_ += values.size();
  }
  DiscardTables* owner_;
  std::size_t rows_ = 0, values_ = 0;
  double sum_ = 0.0;
};

std::unique_ptr<TableSink> DiscardTables::Open(const std::filesystem::path&,
                                               const std::vector<std::string>&) {
  return std::make_unique<Sink>(this);
}

}  // namespace simgen
