#include "dataset/interrupt.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>

#include "dataset/error.h"
#include "dataset/output_lock.h"
#include "staging.h"

namespace dataset {
namespace detail {

std::mutex& StagingMutex() {
  static std::mutex m;
  return m;
}

std::set<std::filesystem::path>& StagingDirs() {
  static std::set<std::filesystem::path> dirs;
  return dirs;
}

}  // namespace detail

namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
int g_pipe[2] = {-1, -1};

// Async-signal-safe: one byte, the signal number, to the cleanup thread.
extern "C" void OnSignal(int sig) {
  const int saved = errno;
  const unsigned char byte = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(g_pipe[1], &byte, 1);
  errno = saved;
}

[[noreturn]] void CleanUpAndDie(int sig) {
  // Keeps the lock until the process is gone: no Commit() can start after the removal began.
  std::lock_guard<std::mutex> lock(detail::StagingMutex());
  for (const auto& dir : detail::StagingDirs()) {
    // Workers may still be writing into it; a few passes remove what they add meanwhile.
    for (int pass = 0; pass < 5; ++pass) {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
      if (!std::filesystem::exists(dir, ec)) break;
    }
    // `<out>.partial` -> `<out>.lock`: this process holds it; removing it first keeps a newcomer's
    // lock valid.
    std::filesystem::path out = dir;
    out.replace_extension();
    std::error_code ec;
    std::filesystem::remove(OutputLock::LockFileOf(out), ec);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
  ::_exit(128 + sig);  // only if the default action did not end the process
}

void Watch() {
  unsigned char byte = 0;
  while (true) {
    const ssize_t n = ::read(g_pipe[0], &byte, 1);
    if (n == 1) CleanUpAndDie(byte);
    if (n < 0 && errno == EINTR) continue;
    return;  // the pipe is gone: nothing more to watch
  }
}

void Install() {
  if (::pipe(g_pipe) != 0) {
    throw IoError(fmt::format("interrupt cleanup: cannot create a pipe: {}", std::strerror(errno)));
  }
  try {
    std::thread(Watch).detach();
  } catch (const std::system_error& e) {
    throw IoError(fmt::format("interrupt cleanup: cannot start its thread: {}", e.what()));
  }
  for (const int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = OnSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace

void InstallInterruptCleanup() {
  static std::once_flag once;
  std::call_once(once, Install);
}

}  // namespace dataset
