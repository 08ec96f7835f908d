// rfulab_bench: the bench without the CLI (docs/performance.md).
//   rfulab_bench [--out DIR] [--repeats N] [--quick] [--no-memory] [--work DIR]
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "bench/bench.h"

int main(int argc, char** argv) {
  try {
    bool quick = false, memory = true;
    std::string out, work;
    int repeats = -1;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + ": needs a value");
        return argv[++i];
      };
      if (a == "--quick")
        quick = true;
      else if (a == "--no-memory")
        memory = false;
      else if (a == "--out")
        out = value();
      else if (a == "--work")
        work = value();
      else if (a == "--repeats")
        repeats = std::stoi(value());
      else
        throw std::invalid_argument("unknown option '" + a + "'");
    }
    bench::BenchOptions o = quick ? bench::QuickBenchOptions() : bench::BenchOptions{};
    if (repeats > 0) o.repeats = repeats;
    o.out_dir = out;
    o.work_dir = work;
    o.memory = memory;
    const bench::BenchReport report = bench::RunBench(o, std::cerr);
    std::cout << bench::FormatBenchTable(report);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rfulab_bench: error: " << e.what() << "\n";
    return 1;
  }
}
