#pragma once
// rfulab's performance bench (docs/performance.md). One run measures, side by side on the same
// models and sample counts:
//   floor   a bare loop of MuJoCo's kinematics and sensor stages (mj_kinematics, mj_comPos,
//   mj_comVel,
//           mj_sensorVel, mj_sensorAcc: what simgen calls per sampling instant) over precomputed
//           joint states, for the walking and the gimbal model;
//   simgen  generation with the full error model and magnetic field, end to end, with the tables
//   discarded
//           ("nowrite") and written to CSV files in a scratch folder ("write");
//   filter  every orientation filter (rfu::FilterNames()) over a simulated IMU series, ns per
//   sample; rfu     every RFU method (rfu::RfuMethodNames()) on a simulated walking trial's knee
//   pair, as a real-time
//           factor (seconds of data per second of compute, one core);
//   growth  how time and peak memory grow with the trial length (options.lengths), with the fitted
//   exponent; memory  peak resident memory of each stage, each measured in its own child process.
// Every time is the median of `repeats` runs, the variants interleaved (the machine may be shared).
// Everything runs on one thread.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace bench {

struct BenchOptions {
  // bench.csv is written here (created if missing); empty: nothing is written.
  std::filesystem::path out_dir;
  // Scratch folder for generated datasets; empty: a new one under the system temporary folder,
  // removed at the end.
  std::filesystem::path work_dir;
  int repeats = 5;     // timed runs per measurement (medians are reported), >= 1
  double scale = 1.0;  // trial length relative to the base workloads (docs/performance.md), > 0
  // Trial lengths (multiples of the scaled base) of the growth fits; increasing, the first is the
  // one the other stages use.
  std::vector<int> lengths = {1, 4, 16};
  bool memory = true;     // measure peak memory (one child process per stage and length)
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

// `rfulab bench --quick`: 3 repeats, half-length trials, lengths 1 and 4 only.
BenchOptions QuickBenchOptions();

// One tidy row of bench.csv: stage, variant, metric, value, unit, repeats (0 for derived values).
struct BenchRow {
  std::string stage, variant, metric;
  double value = 0.0;
  std::string unit;
  int repeats = 0;
};

// A goal of issue #7 and whether this run met it.
struct BenchGoal {
  std::string what;    // e.g. "simgen walking (writing) vs floor"
  double value = 0.0;  // measured
  double target = 0.0;
  std::string unit;
  bool at_most = true;  // the goal is value <= target (else value >= target)
  bool met = false;
};

struct BenchReport {
  BenchOptions options;
  std::string build_type;  // CMAKE_BUILD_TYPE of the bench library
  std::vector<BenchRow> rows;
  std::vector<BenchGoal> goals;
  // The row, or nullptr.
  const BenchRow* Find(const std::string& stage, const std::string& variant,
                       const std::string& metric) const;
};

// Runs every stage; progress lines go to `progress`. Writes <out_dir>/bench.csv when out_dir is
// set.
BenchReport RunBench(const BenchOptions& options, std::ostream& progress);

// The report as a plain-text table (the main figures, then the goals).
std::string FormatBenchTable(const BenchReport& report);

// bench.csv: stage,variant,metric,value,unit,repeats (written atomically).
void WriteBenchCsv(const BenchReport& report, const std::filesystem::path& file);

}  // namespace bench
