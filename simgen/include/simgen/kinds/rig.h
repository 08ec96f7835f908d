#pragma once
// kind: rig — any MJCF model driven by a motion table (simgen/motion/rig_motion.h), IMUs at its
// sites, joint angles of any body pairs (docs/scenarios.md, "Rig"), written as a dataset in format
// v1 (docs/dataset_format.md).

#include <mujoco/mujoco.h>

#include <filesystem>
#include <string>
#include <vector>

#include "simgen/core/mujoco_model.h"
#include "simgen/kinds/trial_setup.h"
#include "simgen/motion/rig_motion.h"
#include "simgen/scenario/scenario.h"

namespace simgen {

// What lies between two bodies: the joints of the bodies from `distal` up to (not including)
// `proximal`.
struct JointPath {
  bool connected = false;   // `proximal` is an ancestor of `distal` (or the same body)
  std::vector<int> joints;  // joint ids, distal first
  int dofs = 0;             // their degrees of freedom
  bool hinge = false;       // exactly one hinge and nothing else: hinge-constraint methods apply
};
JointPath JointsBetween(const mjModel* m, int proximal_body, int distal_body);

// The rig's model: the MJCF built from its BVH, or its model file. Throws ModelError.
MjModelPtr LoadRigModel(const Scenario& scenario);
// The rig's motion bound to that model: the BVH's frames or the motion table.
RigMotion MakeRigMotion(const Scenario& scenario, const mjModel* m);

// Simulates every trial of a rig scenario into `out_dir` (staged, then moved into place).
void GenerateRigDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                        const GenerateOptions& options);

}  // namespace simgen
