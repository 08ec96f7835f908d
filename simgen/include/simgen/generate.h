#pragma once
// Generating a dataset from a scenario, whatever it simulates.

#include <filesystem>
#include <functional>

namespace simgen {

struct Scenario;

struct GenerateOptions {
  bool overwrite = false;
  int jobs = 0;  // worker threads; 0 = all cores. The output is byte-identical for any value.
  // Called after each trial with (trials done, trials total); may be empty. Called from one thread at a time.
  std::function<void(int, int)> progress;
};

// Dispatches on scenario.kind ("gimbal", "walking").
void GenerateDataset(const Scenario& scenario, const std::filesystem::path& out_dir, const GenerateOptions& options = {});

// Runs task(i) for i in [0, n) on `jobs` threads (0 = hardware concurrency); rethrows the first exception.
void ParallelFor(int n, int jobs, const std::function<void(int)>& task);

}  // namespace simgen
