#pragma once
// Generating a dataset from a scenario, whatever it simulates.

#include <filesystem>
#include <functional>

#include "rfu/parallel.h"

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

using rfu::ParallelFor;

}  // namespace simgen
