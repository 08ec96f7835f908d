#pragma once
// Timing, statistics and peak-memory helpers of the bench (internal).

#include <functional>
#include <string>
#include <vector>

namespace bench {

// Wall-clock and the process's CPU time of one call [s] (the work runs on this thread and the
// threads it starts: a generation's CSV writer).
struct Timing {
  double wall_s = 0.0;
  double cpu_s = 0.0;
};
Timing TimeCall(const std::function<void()>& work);

// Median (mean of the middle two for an even count); 0 for none.
double Median(std::vector<double> v);

// Least-squares slope of log(y) against log(x): the exponent b of y ~ x^b. 0 with fewer than two
// points.
double FitExponent(const std::vector<double>& x, const std::vector<double>& y);

// Least-squares straight line y = intercept + slope x.
struct Line {
  double intercept = 0.0, slope = 0.0;
};
Line FitLine(const std::vector<double>& x, const std::vector<double>& y);

// Peak resident memory of `work` run in a child process (fork): the child resets its high-water
// mark
// (/proc/self/clear_refs) so that what the parent had touched before does not count, runs `work`
// and reports VmHWM. `start_mb` is the child's resident size before `work`, so peak_mb - start_mb
// is what `work` added.
struct ChildMemory {
  bool ok = false;  // the child ran `work` to the end
  bool hwm_reset =
      false;  // the high-water mark was reset (else peak_mb includes the parent's peak)
  double start_mb = 0.0;
  double peak_mb = 0.0;
  std::string error;
};
ChildMemory MeasureInChild(const std::function<void()>& work);

// The 1-minute load average (how busy the machine was), or -1.
double LoadAverage1();

}  // namespace bench
