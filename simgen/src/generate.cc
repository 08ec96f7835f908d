#include "simgen/generate.h"

#include "simgen/gimbal.h"
#include "simgen/scenario.h"
#include "simgen/walking.h"

namespace simgen {

void GenerateDataset(const Scenario& scenario, const std::filesystem::path& out_dir, const GenerateOptions& options) {
  if (scenario.kind == "walking") {
    GenerateWalkingDataset(scenario, out_dir, options);
  } else {
    GenerateGimbalDataset(scenario, out_dir, options);
  }
}

}  // namespace simgen
