#pragma once
// Walking on the right lower limb model (Yi et al. 2021, Section 3.2): a population of virtual
// subjects, the paper's protocol (calibration before and after, level walking in between), a
// parametric gait cycle fitted to normative data with per-subject variation and stride-to-stride
// variability, or a user's OpenSim .mot file; exact joint angles as ground truth.

#include <filesystem>

#include "simgen/mot_file.h"
#include "simgen/walking_motion.h"
#include "simgen/walking_population.h"

namespace simgen {

struct Scenario;
struct GenerateOptions;
// Simulates every subject and trial of a walking scenario into `out_dir` (staged, then moved into
// place).
void GenerateWalkingDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                            const GenerateOptions& options);

}  // namespace simgen
