#include "measure.h"

#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <fstream>
#include <sstream>

namespace bench {
namespace {

// The process's CPU time: the bench runs its work on one thread, and a generation's tables are
// written on a thread of their own (GenerateOptions::write_thread), whose time is part of the
// cost (the calling thread's clock alone would leave the writing out).
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A "Vm...:" line of /proc/self/status [MB], or -1.
double StatusMb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream fields(line.substr(key.size()));
    double kb = 0.0;
    if (fields >> kb) return kb / 1024.0;
  }
  return -1.0;
}

bool ResetPeakRss() {
  std::ofstream clear("/proc/self/clear_refs");
  if (!clear) return false;
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

// Reads exactly n bytes unless the pipe closes first.
bool ReadAll(int fd, char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t got = read(fd, data, n);
    if (got <= 0) return false;
    data += got;
    n -= static_cast<std::size_t>(got);
  }
  return true;
}

}  // namespace

Timing TimeCall(const std::function<void()>& work) {
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = ProcessCpuSeconds();
  work();
  const double c1 = ProcessCpuSeconds();
  const auto w1 = std::chrono::steady_clock::now();
  return {std::chrono::duration<double>(w1 - w0).count(), c1 - c0};
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double FitExponent(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return 0.0;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += std::log(x[i]);
    my += std::log(y[i]);
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxx > 0.0 ? sxy / sxx : 0.0;
}

Line FitLine(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  Line line;
  if (n == 0) return line;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  line.slope = sxx > 0.0 ? sxy / sxx : 0.0;
  line.intercept = my - line.slope * mx;
  return line;
}

ChildMemory MeasureInChild(const std::function<void()>& work) {
  ChildMemory result;
  int fds[2];
  if (pipe(fds) != 0) {
    result.error = "pipe() failed";
    return result;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    result.error = "fork() failed";
    return result;
  }
  if (pid == 0) {
    close(fds[0]);
    double out[4] = {0.0, 0.0, 0.0, 0.0};  // ok, hwm reset, start, peak
    try {
      // The parent's freed heap is resident and inherited: allocations that reuse it would not
      // raise the child's resident size, so a stage could grow by tens of MB unseen. Hand it back
      // to the system first.
      malloc_trim(0);
      out[1] = ResetPeakRss() ? 1.0 : 0.0;
      out[2] = StatusMb("VmRSS:");
      work();
      out[3] = StatusMb("VmHWM:");
      out[0] = 1.0;
    } catch (...) {
      out[0] = 0.0;
    }
    const char* p = reinterpret_cast<const char*>(out);
    std::size_t left = sizeof out;
    while (left > 0) {
      const ssize_t put = write(fds[1], p, left);
      if (put <= 0) break;
      p += put;
      left -= static_cast<std::size_t>(put);
    }
    _exit(0);  // no destructors, no flushing of the parent's buffers
  }
  close(fds[1]);
  double in[4] = {0.0, 0.0, 0.0, 0.0};
  const bool got = ReadAll(fds[0], reinterpret_cast<char*>(in), sizeof in);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!got || in[0] != 1.0) {
    result.error = "the child process failed";
    return result;
  }
  result.ok = true;
  result.hwm_reset = in[1] == 1.0;
  result.start_mb = in[2];
  result.peak_mb = in[3];
  return result;
}

double LoadAverage1() {
  double load[1] = {-1.0};
  return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

}  // namespace bench
