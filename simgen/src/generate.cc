#include "simgen/generate.h"

#include "simgen/gimbal.h"
#include "simgen/rig.h"
#include "simgen/scenario.h"
#include "simgen/walking.h"

namespace simgen {

void GenerateDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                     const GenerateOptions& options) {
  if (scenario.kind == "walking") {
    GenerateWalkingDataset(scenario, out_dir, options);
  } else if (scenario.kind == "rig") {
    GenerateRigDataset(scenario, out_dir, options);
  } else if (scenario.kind == "gimbal") {
    GenerateGimbalDataset(scenario, out_dir, options);
  } else {
    throw ScenarioError(scenario.file.string() + ": field 'kind': value '" + scenario.kind +
                        "': unknown kind");
  }
}

}  // namespace simgen
