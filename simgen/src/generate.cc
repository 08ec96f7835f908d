#include "simgen/generate.h"

#include "rfu/units.h"
#include "simgen/core/rng.h"
#include "simgen/kinds/gimbal.h"
#include "simgen/kinds/rig.h"
#include "simgen/kinds/walking.h"
#include "simgen/scenario/scenario.h"

namespace simgen {

void GenerateDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                     const GenerateOptions& options) {
  struct Generate {
    const Scenario& sc;
    const std::filesystem::path& out;
    const GenerateOptions& o;
    void operator()(const GimbalSpec&) const { GenerateGimbalDataset(sc, out, o); }
    void operator()(const WalkingSpec&) const { GenerateWalkingDataset(sc, out, o); }
    void operator()(const RigSpec&) const { GenerateRigDataset(sc, out, o); }
  };
  std::visit(Generate{scenario, out_dir, options}, scenario.spec);
}

}  // namespace simgen
