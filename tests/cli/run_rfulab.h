#pragma once
// The rfulab executable run from a test (RFULAB_BINARY, tests/CMakeLists.txt): its exit status and
// its output, stdout and stderr together.

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

namespace rfutest {

struct RfulabRun {
  int status = -1;     // the exit status; -1 if it did not exit normally
  std::string output;  // stdout and stderr together
};

inline RfulabRun Rfulab(const std::string& args) {
  const std::string cmd = std::string(RFULAB_BINARY) + " " + args + " 2>&1";
  RfulabRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::size_t Lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace rfutest
