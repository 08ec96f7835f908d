#pragma once
// Generating a dataset from a scenario, whatever it simulates: the top of simgen (it dispatches to
// the kinds, simgen/kinds/).

#include <filesystem>

#include "simgen/output/generate_options.h"

namespace simgen {

struct Scenario;

// Dispatches on the scenario's kind (Scenario::spec).
void GenerateDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                     const GenerateOptions& options = {});

}  // namespace simgen
