#pragma once
// Runs the real rfulab binary (RFULAB_BINARY) with stdout and stderr captured apart, and helpers to
// corrupt the files of a dataset line by line.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

extern char** environ;

namespace robust {

namespace fs = std::filesystem;

struct Result {
  int status = -1;  // exit status; -1 if the process did not exit normally
  int signal = 0;   // the signal that ended it, if one did
  std::string out, err;
};

// A started rfulab process; Wait() collects it.
class Process {
 public:
  // `logs` is a folder for its stdout and stderr.
  Process(const std::vector<std::string>& args, const fs::path& logs) : logs_(logs) {
    std::vector<std::string> argv_s = {RFULAB_BINARY};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, (logs_ / "stdout").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, (logs_ / "stderr").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
  }

  pid_t pid() const { return pid_; }
  // True while it runs (without collecting it).
  bool Running() const {
    if (pid_ <= 0 || waited_) return false;
    siginfo_t info{};
    return ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
           info.si_pid == 0;
  }
  Result Wait() {
    Result r;
    if (pid_ <= 0) return r;
    int st = 0;
    while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    waited_ = true;
    if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
    if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
    r.out = rfutest::ReadFile(logs_ / "stdout");
    r.err = rfutest::ReadFile(logs_ / "stderr");
    return r;
  }

 private:
  fs::path logs_;
  pid_t pid_ = -1;
  bool waited_ = false;
};

// Runs rfulab to the end.
inline Result Rfulab(const std::vector<std::string>& args, const fs::path& logs) {
  Process p(args, logs);
  return p.Wait();
}

// The lines of a text file (without their '\n').
inline std::vector<std::string> ReadLines(const fs::path& file) {
  std::vector<std::string> lines;
  std::ifstream in(file, std::ios::binary);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline void WriteLines(const fs::path& file, const std::vector<std::string>& lines) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  for (const auto& l : lines) out << l << '\n';
}

inline std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
  return cells;
}

inline std::string Join(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
  return out;
}

// Replaces the cell of `column` (0-based) on `line` (1-based, the header is line 1) of a CSV.
inline void SetCell(const fs::path& file, std::size_t line, std::size_t column,
                    const std::string& value) {
  auto lines = ReadLines(file);
  auto cells = Cells(lines.at(line - 1));
  cells.at(column) = value;
  lines[line - 1] = Join(cells);
  WriteLines(file, lines);
}

}  // namespace robust
