#pragma once
// Shared by the fuzz targets: each input is written to a file in a private temporary folder (the
// parsers read files), and every error message a parser throws must be one line.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace fuzz {

// A folder of this process's own, removed at exit; in memory (/dev/shm) where there is one: the
// parsers read a file per input, and a disk file system makes that the bottleneck (20x fewer
// executions per second).
inline const std::filesystem::path& Dir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base =
        std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
            ? std::filesystem::path("/dev/shm")
            : std::filesystem::temp_directory_path();
    std::string templ = (base / "rfulab_fuzz_XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) std::abort();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(Dir(), ignored);
    });
    return std::filesystem::path(templ);
  }();
  return dir;
}

inline void WriteInput(const std::filesystem::path& path, const std::uint8_t* data,
                       std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
}

// A parser's error message: one line, not empty; anything else is a finding.
inline void CheckMessage(std::string_view what) {
  if (what.empty() || what.find('\n') != std::string_view::npos ||
      what.find('\r') != std::string_view::npos) {
    std::fprintf(stderr, "error message is not one non-empty line: %.*s\n",
                 static_cast<int>(what.size()), what.data());
    std::abort();
  }
}

inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
  }
}

}  // namespace fuzz
