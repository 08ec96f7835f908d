#include "bench/bench.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <random>
#include <stdexcept>
#include <thread>

#include "dataset/dataset.h"
#include "measure.h"
#include "rfu/filter.h"
#include "rfu/rfu_methods.h"
#include "simgen/generate.h"
#include "simgen/output/table_sink.h"
#include "workloads.h"

#ifndef RFULAB_BENCH_BUILD_TYPE
#define RFULAB_BENCH_BUILD_TYPE "unknown"
#endif

namespace bench {
namespace fs = std::filesystem;

namespace {

constexpr double kMinMeasureS =
    0.05;  // short stages repeat their work inside one timed run to last this long

// Goals of issue #7 (docs/performance.md).
constexpr double kGoalSimgenVsFloor =
    2.0;  // simgen end to end, writing included, at most 2x the floor
constexpr double kGoalRealtimeFactor = 1e4;  // every RFU method, per pair, one core
constexpr double kGoalFilterNs = 1000.0;     // every filter, per sample
constexpr double kGoalMemoryGrowthMb =
    2.0;  // peak memory of generation, longest trial minus base trial
// Issue #13: walking generation with `realism: {preset: realistic}` at most 1.5x the rigid one.
constexpr double kGoalRealismVsRigid = 1.5;

// nowrite: the tables discarded; write: CSV files; write_hdf5: one HDF5 file (float64, no
// compression, the default of --format hdf5).
constexpr const char* kVariants[] = {"nowrite", "write", "write_hdf5"};

std::string Key(const std::string& a, const std::string& b) { return a + "/" + b; }

std::string LengthTag(int length) { return fmt::format("@{}x", length); }

double DirMegabytes(const fs::path& dir) {
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) bytes += e.file_size();
  }
  return static_cast<double>(bytes) / (1024.0 * 1024.0);
}

// A scratch folder, removed at the end unless the caller named it.
class WorkDir {
 public:
  explicit WorkDir(const fs::path& given) {
    if (!given.empty()) {
      path_ = given;
    } else {
      std::random_device rd;
      path_ = fs::temp_directory_path() / fmt::format("rfulab-bench-{:08x}", rd());
      owned_ = true;
    }
    fs::create_directories(path_);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  ~WorkDir() {
    std::error_code ec;
    if (owned_) fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool owned_ = false;
};

// One generation run into `out` (removed first, outside the timing).
void Generate(const simgen::Scenario& sc, const fs::path& out, simgen::TableOutput* tables,
              dataset::StorageFormat format = dataset::StorageFormat::kCsv) {
  simgen::GenerateOptions o;
  o.jobs = 1;
  o.tables = tables;
  o.storage.format = format;
  simgen::GenerateDataset(sc, out, o);
}

void Remove(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

// Times `work` (called `inner` times per run) `repeats` times; per-call medians.
struct Sampled {
  std::vector<double> wall, cpu;
  double wall_median() const { return Median(wall); }
  double cpu_median() const { return Median(cpu); }
};

// How many calls of `work` make one timed run last kMinMeasureS.
int InnerCount(const std::function<void()>& work) {
  const Timing once = TimeCall(work);
  if (once.wall_s <= 0.0) return 1000;
  return std::clamp(static_cast<int>(std::ceil(kMinMeasureS / once.wall_s)), 1, 100000);
}

void AddTimed(Sampled& s, const std::function<void()>& work, int inner) {
  const Timing t = TimeCall([&] {
    for (int i = 0; i < inner; ++i) work();
  });
  s.wall.push_back(t.wall_s / inner);
  s.cpu.push_back(t.cpu_s / inner);
}

}  // namespace

void BenchOptions::Validate() const {
  if (repeats < 1)
    throw std::invalid_argument(fmt::format("bench: repeats = {}: must be >= 1", repeats));
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw std::invalid_argument(fmt::format("bench: scale = {}: must be > 0", scale));
  if (lengths.empty()) throw std::invalid_argument("bench: lengths: must not be empty");
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    if (lengths[i] < 1 || (i > 0 && lengths[i] <= lengths[i - 1])) {
      throw std::invalid_argument(
          fmt::format("bench: lengths[{}] = {}: must be increasing and >= 1", i, lengths[i]));
    }
  }
}

BenchOptions QuickBenchOptions() {
  BenchOptions o;
  o.repeats = 3;
  o.scale = 0.5;
  o.lengths = {1, 4};
  return o;
}

const BenchRow* BenchReport::Find(const std::string& stage, const std::string& variant,
                                  const std::string& metric) const {
  for (const auto& r : rows) {
    if (r.stage == stage && r.variant == variant && r.metric == metric) return &r;
  }
  return nullptr;
}

BenchReport RunBench(const BenchOptions& options, std::ostream& progress) {
  options.Validate();
  BenchReport report;
  report.options = options;
  report.build_type = RFULAB_BENCH_BUILD_TYPE;
  const int R = options.repeats;
  auto add = [&](std::string stage, std::string variant, std::string metric, double value,
                 std::string unit, int reps) {
    report.rows.push_back(
        {std::move(stage), std::move(variant), std::move(metric), value, std::move(unit), reps});
  };
  WorkDir work(options.work_dir);
  progress << fmt::format(
      "bench: build {}, {} repeats, trial length x{} (lengths {}x), scratch {}\n",
      report.build_type, R, options.scale, fmt::join(options.lengths, "x, "), work.path().string());
  add("meta", "host", "cores", static_cast<double>(std::thread::hardware_concurrency()), "count",
      0);
  add("meta", "host", "load_avg_1min_start", LoadAverage1(), "", 0);
#ifdef NDEBUG
  add("meta", "build", "ndebug", 1.0, "bool", 0);
#else
  add("meta", "build", "ndebug", 0.0, "bool", 0);
#endif

  // ---- Workloads at every length.
  struct Workload {
    Model model;
    int length;
    simgen::Scenario sc;
    FloorInput floor;
    int floor_inner = 1;
  };
  std::vector<Workload> loads;
  for (const int L : options.lengths) {
    for (const Model m : kModels) {
      Workload w{
          m,
          L,
          MakeScenario(m, options.scale * L, work.path() / "scenarios" / fmt::format("{}x", L)),
          {},
          1};
      w.floor = PrepareFloor(w.sc);
      loads.push_back(std::move(w));
    }
  }
  for (auto& w : loads) w.floor_inner = InnerCount([&] { RunFloor(w.floor); });
  // One more sampling instant's least work (walking, the first length), timed in the same repeats.
  InstantInput instant_in = PrepareInstants(loads.front().sc);
  const int instants_inner = InnerCount([&] { RunInstants(instant_in); });
  Sampled instant_timed;

  // ---- Floor and simgen, interleaved: every repeat runs every variant of every length once.
  std::map<std::string, Sampled> timed;  // "<model><tag>/<floor|nowrite|write>"
  std::map<std::string, double> megabytes;
  simgen::DiscardTables discard;
  for (int r = 0; r < R; ++r) {
    progress << fmt::format("bench: floor and simgen, repeat {}/{}\n", r + 1, R) << std::flush;
    AddTimed(
        instant_timed, [&] { RunInstants(instant_in); }, instants_inner);
    for (auto& w : loads) {
      const std::string base = std::string(ModelName(w.model)) + LengthTag(w.length);
      AddTimed(
          timed[Key(base, "floor")], [&] { RunFloor(w.floor); }, w.floor_inner);
      for (const char* v : kVariants) {
        const fs::path out = work.path() / "gen" / fmt::format("{}_{}", base, v);
        Remove(out);
        const std::string_view variant = v;
        simgen::TableOutput* tables = variant == "nowrite" ? &discard : nullptr;
        const auto format =
            variant == "write_hdf5" ? dataset::StorageFormat::kHdf5 : dataset::StorageFormat::kCsv;
        AddTimed(
            timed[Key(base, v)], [&] { Generate(w.sc, out, tables, format); }, 1);
        if (variant != "nowrite") megabytes[Key(base, v)] = DirMegabytes(out);
        Remove(out);
      }
    }
  }
  for (auto& w : loads) {
    if (w.length != options.lengths.front()) continue;
    const std::string model = ModelName(w.model);
    const std::string base = model + LengthTag(w.length);
    const double n = static_cast<double>(w.floor.samples);
    const double floor_s = timed[Key(base, "floor")].wall_median();
    const double floor_cpu_s = timed[Key(base, "floor")].cpu_median();
    add("floor", model, "samples", n, "count", 0);
    add("floor", model, "time_s", floor_s, "s", R);
    add("floor", model, "cpu_s", floor_cpu_s, "s", R);
    add("floor", model, "ns_per_sample", 1e9 * floor_s / n, "ns", R);
    add("floor", model, "evaluations_per_sample", 1.0, "count", 0);
    const double instants = static_cast<double>(InstantsPerSample(w.sc));
    for (const char* v : kVariants) {
      const Sampled& s = timed[Key(base, v)];
      const std::string variant = model + "_" + v;
      add("simgen", variant, "samples", n, "count", 0);
      add("simgen", variant, "time_s", s.wall_median(), "s", R);
      add("simgen", variant, "cpu_s", s.cpu_median(), "s", R);
      add("simgen", variant, "ns_per_sample", 1e9 * s.wall_median() / n, "ns", R);
      add("simgen", variant, "ratio_to_floor", s.wall_median() / floor_s, "x", R);
      add("simgen", variant, "cpu_ratio_to_floor", s.cpu_median() / floor_cpu_s, "x", R);
      add("simgen", variant, "instants_per_sample", instants, "count", 0);
      add("simgen", variant, "ratio_to_floor_per_instant", s.wall_median() / (instants * floor_s),
          "x", R);
      add("simgen", variant, "cpu_ratio_to_floor_per_instant",
          s.cpu_median() / (instants * floor_cpu_s), "x", R);
      if (std::string_view(v) != "nowrite")
        add("simgen", variant, "written_mb", megabytes[Key(base, v)], "MB", 0);
    }
  }

  // ---- Realism's least cost: the realistic IMUs sample at instants of their own (realism's
  // synchronisation skew), and each extra instant costs at least one instant's work, whatever the
  // effects and the optical reference add: realistic / rigid >= (rigid + extra instants x samples
  // x instant) / rigid.
  {
    const double n = static_cast<double>(instant_in.samples);
    const double instant_s = instant_timed.wall_median() / n;
    const double instant_cpu_s = instant_timed.cpu_median() / n;
    add("instant", "walking", "samples", n, "count", 0);
    add("instant", "walking", "ns_per_instant", 1e9 * instant_s, "ns", R);
    add("instant", "walking", "cpu_ns_per_instant", 1e9 * instant_cpu_s, "ns", R);
    const BenchRow* rigid_inst = report.Find("simgen", "walking_nowrite", "instants_per_sample");
    const BenchRow* real_inst =
        report.Find("simgen", "walking_realistic_nowrite", "instants_per_sample");
    if (rigid_inst && real_inst) {
      const double extra = real_inst->value - rigid_inst->value;
      // From CPU times: the work, whatever else the machine runs (the wall figures of a loaded
      // machine inflate the rigid run more than the short instant loop).
      for (const char* v : kVariants) {
        const BenchRow* rigid = report.Find("simgen", std::string("walking_") + v, "cpu_s");
        if (!rigid) continue;
        add("simgen", std::string("walking_realistic_") + v, "least_ratio_to_rigid",
            (rigid->value + extra * n * instant_cpu_s) / rigid->value, "x", 0);
      }
    }
  }

  // ---- Growth with the trial length: time, its exponent, and the straight line time = fixed +
  // marginal x samples (the fixed part: loading the model, the manifest; the marginal part: the
  // cost of one more sample).
  for (const Model m : kModels) {
    const std::string model = ModelName(m);
    double floor_marginal = 0.0;
    for (const char* v : {"floor", "nowrite", "write"}) {
      const std::string variant = model + "_" + v;
      std::vector<double> x, y, c;
      for (const auto& w : loads) {
        if (w.model != m) continue;
        const Sampled& s = timed[Key(model + LengthTag(w.length), v)];
        x.push_back(static_cast<double>(w.floor.samples));
        y.push_back(s.wall_median());
        c.push_back(s.cpu_median());
        add("growth", variant, "time_s" + LengthTag(w.length), s.wall_median(), "s", R);
        add("growth", variant, "cpu_s" + LengthTag(w.length), s.cpu_median(), "s", R);
        add("growth", variant, "samples" + LengthTag(w.length), x.back(), "count", 0);
      }
      add("growth", variant, "time_exponent", FitExponent(x, y), "", R);
      add("growth", variant, "cpu_exponent", FitExponent(x, c), "", R);
      if (x.size() >= 2) {
        const Line line = FitLine(x, c);
        add("growth", variant, "cpu_fixed_s", line.intercept, "s", R);
        add("growth", variant, "cpu_marginal_ns_per_sample", 1e9 * line.slope, "ns", R);
        if (std::string_view(v) == "floor")
          floor_marginal = line.slope;
        else if (floor_marginal > 0.0)
          add("growth", variant, "cpu_marginal_ratio_to_floor", line.slope / floor_marginal, "x",
              R);
      }
    }
  }

  // ---- Growth with the trial length: peak memory, one child process per stage and length.
  if (options.memory) {
    progress << "bench: peak memory (child processes)\n" << std::flush;
    for (const Model m : kModels) {
      const std::string model = ModelName(m);
      for (const char* v : {"floor", "nowrite", "write"}) {
        std::vector<double> x, peak;
        for (auto& w : loads) {
          if (w.model != m) continue;
          const fs::path out =
              work.path() / "gen" / fmt::format("{}{}_mem_{}", model, LengthTag(w.length), v);
          Remove(out);
          const ChildMemory mem = MeasureInChild([&] {
            if (std::string_view(v) == "floor") {
              RunFloor(w.floor);
            } else {
              simgen::DiscardTables local;
              Generate(w.sc, out, std::string_view(v) == "write" ? nullptr : &local);
            }
          });
          Remove(out);
          if (!mem.ok) {
            progress << fmt::format("bench: memory of {} {} {}: {}\n", model, v,
                                    LengthTag(w.length), mem.error);
            continue;
          }
          const std::string variant = model + "_" + v;
          add("memory", variant, "peak_rss_mb" + LengthTag(w.length), mem.peak_mb, "MB", 1);
          add("memory", variant, "added_rss_mb" + LengthTag(w.length), mem.peak_mb - mem.start_mb,
              "MB", 1);
          if (!mem.hwm_reset)
            add("memory", variant, "hwm_not_reset" + LengthTag(w.length), 1.0, "bool", 0);
          x.push_back(static_cast<double>(w.length));
          peak.push_back(mem.peak_mb);
        }
        if (peak.size() >= 2) {
          add("memory", model + "_" + v, "peak_growth_mb", peak.back() - peak.front(), "MB", 1);
          add("memory", model + "_" + v, "peak_exponent", FitExponent(x, peak), "", 1);
        }
      }
    }
  }

  // ---- Filters and RFU methods on a simulated walking trial's knee pair.
  progress << "bench: filters and RFU methods\n" << std::flush;
  const fs::path pair_dir = work.path() / "gen" / "pair_dataset";
  Remove(pair_dir);
  Generate(loads.front().sc, pair_dir, nullptr);  // walking at the first length
  const PairInput pair = PreparePair(pair_dir);
  Remove(pair_dir);
  const double pair_n = static_cast<double>(pair.imu.size());

  const std::vector<std::string> filters = rfu::FilterNames();
  std::map<std::string, Sampled> filter_t;
  std::map<std::string, int> filter_inner;
  std::vector<std::unique_ptr<rfu::OrientationFilter>> filter_obj;
  for (const auto& f : filters) filter_obj.push_back(rfu::MakeFilter(f));
  for (std::size_t k = 0; k < filters.size(); ++k) {
    filter_inner[filters[k]] = InnerCount([&] { rfu::EstimateBatch(*filter_obj[k], pair.imu); });
  }
  const std::vector<std::string> methods = rfu::RfuMethodNames();
  std::map<std::string, Sampled> rfu_t;
  std::map<std::string, int> rfu_inner;
  for (const auto& m : methods) {
    rfu_inner[m] = InnerCount([&] { rfu::EstimateCorrection(m, pair.pair); });
  }
  for (int r = 0; r < R; ++r) {
    for (std::size_t k = 0; k < filters.size(); ++k) {
      AddTimed(
          filter_t[filters[k]], [&] { rfu::EstimateBatch(*filter_obj[k], pair.imu); },
          filter_inner[filters[k]]);
    }
    for (const auto& m : methods) {
      AddTimed(
          rfu_t[m], [&] { rfu::EstimateCorrection(m, pair.pair); }, rfu_inner[m]);
    }
  }
  // Wall and CPU time: the goals are about compute, so they are judged on CPU time (the process's,
  // a CSV generation's writer thread included); on a
  // shared machine the wall time also holds the time other processes had the core.
  for (const auto& f : filters) {
    add("filter", f, "samples", pair_n, "count", 0);
    add("filter", f, "ns_per_sample", 1e9 * filter_t[f].wall_median() / pair_n, "ns", R);
    add("filter", f, "cpu_ns_per_sample", 1e9 * filter_t[f].cpu_median() / pair_n, "ns", R);
  }
  for (const auto& m : methods) {
    const double t = rfu_t[m].wall_median(), c = rfu_t[m].cpu_median();
    add("rfu", m, "samples", pair_n, "count", 0);
    add("rfu", m, "data_s", pair.data_s, "s", 0);
    add("rfu", m, "time_s", t, "s", R);
    add("rfu", m, "cpu_s", c, "s", R);
    add("rfu", m, "ns_per_sample", 1e9 * t / pair_n, "ns", R);
    add("rfu", m, "realtime_factor", pair.data_s / t, "x", R);
    add("rfu", m, "cpu_realtime_factor", pair.data_s / c, "x", R);
  }
  if (options.memory) {
    for (std::size_t k = 0; k < filters.size(); ++k) {
      const ChildMemory mem = MeasureInChild([&] { rfu::EstimateBatch(*filter_obj[k], pair.imu); });
      if (mem.ok)
        add("memory", "filter_" + filters[k], "added_rss_mb", mem.peak_mb - mem.start_mb, "MB", 1);
    }
    for (const auto& m : methods) {
      const ChildMemory mem = MeasureInChild([&] { rfu::EstimateCorrection(m, pair.pair); });
      if (mem.ok) add("memory", "rfu_" + m, "added_rss_mb", mem.peak_mb - mem.start_mb, "MB", 1);
    }
  }
  add("meta", "host", "load_avg_1min_end", LoadAverage1(), "", 0);

  // ---- Goals.
  auto goal = [&](std::string what, double value, double target, std::string unit, bool at_most) {
    const bool met = at_most ? value <= target : value >= target;
    report.goals.push_back({std::move(what), value, target, std::move(unit), at_most, met});
  };
  for (const Model m : kModels) {
    const std::string model = ModelName(m);
    if (const BenchRow* r = report.Find("simgen", model + "_write", "ratio_to_floor")) {
      goal(fmt::format("simgen {} end to end (writing) / floor, wall", model), r->value,
           kGoalSimgenVsFloor, "x", true);
    }
    if (const BenchRow* r = report.Find("simgen", model + "_write", "cpu_ratio_to_floor")) {
      goal(fmt::format("simgen {} end to end (writing) / floor, cpu", model), r->value,
           kGoalSimgenVsFloor, "x", true);
    }
    if (const BenchRow* r = report.Find("simgen", model + "_write_hdf5", "ratio_to_floor")) {
      goal(fmt::format("simgen {} end to end (writing HDF5) / floor, wall", model), r->value,
           kGoalSimgenVsFloor, "x", true);
    }
    if (const BenchRow* r = report.Find("simgen", model + "_write_hdf5", "cpu_ratio_to_floor")) {
      goal(fmt::format("simgen {} end to end (writing HDF5) / floor, cpu", model), r->value,
           kGoalSimgenVsFloor, "x", true);
    }
    if (const BenchRow* r =
            report.Find("growth", model + "_write", "cpu_marginal_ratio_to_floor")) {
      goal(fmt::format("simgen {} (writing) / floor, cpu per extra sample", model), r->value,
           kGoalSimgenVsFloor, "x", true);
    }
  }
  // Realism's cost: the realistic walking's generation against the rigid one's, measured side by
  // side in the same repeats.
  for (const char* v : {"nowrite", "write"}) {
    const BenchRow* rigid = report.Find("simgen", std::string("walking_") + v, "time_s");
    const BenchRow* real = report.Find("simgen", std::string("walking_realistic_") + v, "time_s");
    if (rigid && real) {
      goal(fmt::format("simgen walking realistic / rigid ({}), wall", v),
           real->value / rigid->value, kGoalRealismVsRigid, "x", true);
    }
  }
  for (const auto& f : filters) {
    goal(fmt::format("filter {} per sample, cpu", f),
         report.Find("filter", f, "cpu_ns_per_sample")->value, kGoalFilterNs, "ns", true);
  }
  for (const auto& m : methods) {
    goal(fmt::format("rfu {} real-time factor per pair, cpu", m),
         report.Find("rfu", m, "cpu_realtime_factor")->value, kGoalRealtimeFactor, "x", false);
  }
  for (const Model m : kModels) {
    const std::string model = ModelName(m);
    if (const BenchRow* r = report.Find("memory", model + "_write", "peak_growth_mb")) {
      goal(fmt::format("simgen {} peak memory growth {}x -> {}x", model, options.lengths.front(),
                       options.lengths.back()),
           r->value, kGoalMemoryGrowthMb, "MB", true);
    }
  }

  if (!options.out_dir.empty()) {
    fs::create_directories(options.out_dir);
    WriteBenchCsv(report, options.out_dir / "bench.csv");
    progress << fmt::format("bench: wrote {}\n", (options.out_dir / "bench.csv").string());
  }
  return report;
}

void WriteBenchCsv(const BenchReport& report, const fs::path& file) {
  std::string text = "stage,variant,metric,value,unit,repeats\n";
  for (const auto& r : report.rows) {
    text += fmt::format("{},{},{},{},{},{}\n", r.stage, r.variant, r.metric,
                        dataset::FormatNumber(r.value), r.unit, r.repeats);
  }
  for (const auto& g : report.goals) {
    std::string variant = g.what;
    std::replace(variant.begin(), variant.end(), ',', ';');
    text += fmt::format("goal,{},value,{},{},0\n", variant, dataset::FormatNumber(g.value), g.unit);
    text +=
        fmt::format("goal,{},target,{},{},0\n", variant, dataset::FormatNumber(g.target), g.unit);
    text += fmt::format("goal,{},met,{},bool,0\n", variant, g.met ? 1 : 0);
  }
  dataset::WriteTextFile(file, text);
}

namespace {

std::string Si(double seconds) {
  const double a = std::abs(seconds);
  if (a >= 1.0) return fmt::format("{:.3g} s", seconds);
  if (a >= 1e-3) return fmt::format("{:.3g} ms", seconds * 1e3);
  if (a >= 1e-6) return fmt::format("{:.3g} us", seconds * 1e6);
  return fmt::format("{:.3g} ns", seconds * 1e9);
}

std::string Num(double v) { return fmt::format("{:.3g}", v); }

}  // namespace

std::string FormatBenchTable(const BenchReport& report) {
  const BenchOptions& o = report.options;
  auto val = [&](const std::string& s, const std::string& v, const std::string& m) {
    const BenchRow* r = report.Find(s, v, m);
    return r ? r->value : std::nan("");
  };
  std::string out = fmt::format(
      "rfulab bench: {} build, medians of {} repeats, trial length x{}, one thread (CSV: and its "
      "writer; cpu = the process's)\n\n",
      report.build_type, o.repeats, o.scale);
  out += fmt::format("{:<9} {:<18} {:>8} {:>10} {:>10} {:>10} {:>9} {:>9} {:>10}\n", "stage",
                     "variant", "samples", "wall", "wall/smp", "cpu/smp", "wall/flr", "cpu/flr",
                     "cpu/f.inst");
  for (const Model m : kModels) {
    const std::string model = ModelName(m);
    const double n = val("floor", model, "samples");
    const double tf = val("floor", model, "time_s");
    out +=
        fmt::format("{:<9} {:<18} {:>8} {:>10} {:>10} {:>10} {:>9} {:>9} {:>10}\n", "floor", model,
                    n, Si(tf), Si(tf / n), Si(val("floor", model, "cpu_s") / n), "1x", "1x", "");
    for (const char* v : kVariants) {
      const std::string variant = model + "_" + v;
      const double t = val("simgen", variant, "time_s");
      const double cpu_ratio = val("simgen", variant, "cpu_ratio_to_floor");
      out += fmt::format("{:<9} {:<18} {:>8} {:>10} {:>10} {:>10} {:>9} {:>9} {:>10}\n", "simgen",
                         variant, n, Si(t), Si(t / n), Si(val("simgen", variant, "cpu_s") / n),
                         Num(val("simgen", variant, "ratio_to_floor")) + "x", Num(cpu_ratio) + "x",
                         Num(cpu_ratio / val("simgen", variant, "instants_per_sample")) + "x");
    }
  }
  out += "\n";
  out += fmt::format("{:<9} {:<18} {:>8} {:>10} {:>10} {:>10} {:>12} {:>12}\n", "stage", "variant",
                     "samples", "wall", "wall/smp", "cpu/smp", "real-time", "cpu r-time");
  for (const auto& r : report.rows) {
    if (r.stage == "filter" && r.metric == "ns_per_sample") {
      const double n = val("filter", r.variant, "samples");
      out += fmt::format("{:<9} {:<18} {:>8} {:>10} {:>10} {:>10} {:>12} {:>12}\n", "filter",
                         r.variant, n, Si(r.value * 1e-9 * n), Si(r.value * 1e-9),
                         Si(val("filter", r.variant, "cpu_ns_per_sample") * 1e-9), "", "");
    }
  }
  for (const auto& r : report.rows) {
    if (r.stage == "rfu" && r.metric == "realtime_factor") {
      const double n = val("rfu", r.variant, "samples");
      const double t = val("rfu", r.variant, "time_s");
      out +=
          fmt::format("{:<9} {:<18} {:>8} {:>10} {:>10} {:>10} {:>12} {:>12}\n", "rfu", r.variant,
                      n, Si(t), Si(t / n), Si(val("rfu", r.variant, "cpu_s") / n),
                      Num(r.value) + "x", Num(val("rfu", r.variant, "cpu_realtime_factor")) + "x");
    }
  }
  out +=
      "\ngrowth with trial length (time: median wall; exp: fitted exponent of time vs samples, "
      "wall and cpu;\n"
      "cpu/smp+: marginal cpu cost of one more sample, from the straight-line fit; MB: peak RSS of "
      "a child process)\n";
  std::string header = fmt::format("{:<18}", "variant");
  for (const int L : o.lengths)
    header += fmt::format(" {:>10}", fmt::format("time{}", LengthTag(L)));
  header += fmt::format(" {:>7} {:>7} {:>10} {:>8}", "exp", "cpu exp", "cpu/smp+", "vs floor");
  for (const int L : o.lengths) header += fmt::format(" {:>8}", fmt::format("MB{}", LengthTag(L)));
  out += header + "\n";
  for (const Model m : kModels) {
    for (const char* v : {"floor", "nowrite", "write"}) {
      const std::string variant = std::string(ModelName(m)) + "_" + v;
      std::string line = fmt::format("{:<18}", variant);
      for (const int L : o.lengths)
        line += fmt::format(" {:>10}", Si(val("growth", variant, "time_s" + LengthTag(L))));
      const double marginal_ratio = val("growth", variant, "cpu_marginal_ratio_to_floor");
      line += fmt::format(
          " {:>7.3f} {:>7.3f} {:>10} {:>8}", val("growth", variant, "time_exponent"),
          val("growth", variant, "cpu_exponent"),
          Si(1e-9 * val("growth", variant, "cpu_marginal_ns_per_sample")),
          std::isnan(marginal_ratio) ? std::string(std::string_view(v) == "floor" ? "1x" : "-")
                                     : Num(marginal_ratio) + "x");
      for (const int L : o.lengths) {
        const double mb = val("memory", variant, "peak_rss_mb" + LengthTag(L));
        line +=
            fmt::format(" {:>8}", std::isnan(mb) ? std::string("-") : fmt::format("{:.1f}", mb));
      }
      out += line + "\n";
    }
  }
  const double instant_ns = val("instant", "walking", "ns_per_instant");
  if (!std::isnan(instant_ns)) {
    out += fmt::format(
        "\none more sampling instant (walking: motion, MuJoCo's stages, one site): {} wall, "
        "{} cpu; realistic samples at {} instants per sample, rigid at {}:\n"
        "realistic / rigid is at least {}x without writing, {}x writing CSV (cpu), before any "
        "effect or the optical reference\n",
        Si(1e-9 * instant_ns), Si(1e-9 * val("instant", "walking", "cpu_ns_per_instant")),
        val("simgen", "walking_realistic_nowrite", "instants_per_sample"),
        val("simgen", "walking_nowrite", "instants_per_sample"),
        Num(val("simgen", "walking_realistic_nowrite", "least_ratio_to_rigid")),
        Num(val("simgen", "walking_realistic_write", "least_ratio_to_rigid")));
  }
  out += "\ngoals\n";
  for (const auto& g : report.goals) {
    out += fmt::format("  [{}] {:<52} {:>10} {} {} {}\n", g.met ? "met " : "MISS", g.what,
                       Num(g.value), g.at_most ? "<=" : ">=", Num(g.target), g.unit);
  }
  return out;
}

}  // namespace bench
