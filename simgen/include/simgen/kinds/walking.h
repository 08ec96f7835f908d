#pragma once
// Walking on the right lower limb model (Yi et al. 2021, Section 3.2): a population of virtual
// subjects, the paper's protocol (calibration before and after, level walking in between), a
// parametric gait cycle fitted to normative data with per-subject variation and stride-to-stride
// variability, or a user's OpenSim .mot file; exact joint angles as ground truth.

#include <array>
#include <filesystem>

#include "simgen/core/mujoco_model.h"
#include "simgen/motion/mot_file.h"
#include "simgen/motion/walking_motion.h"
#include "simgen/motion/walking_population.h"

namespace simgen {

// Where the limb's degrees of freedom sit in a model's qpos (each a hinge or slide: its qpos
// address is its qvel address): kLimbDofs by name, and the knee's slide kKneeApJoint (-1 where the
// model has none, as a hinge knee's model of before). Throws ModelError naming the file where a
// DoF is missing or the model has any other DoF.
struct LimbLayout {
  std::array<int, kLimbDofs.size()> adr{};
  int knee_ap = -1;
  int nq = 0;
  // qpos (model->nq values) from the kLimbDofs values `limb` and the knee's translation [m] (only
  // where the model has the slide; it must be 0 otherwise).
  void Scatter(const double* limb, double knee_ap_m, double* qpos) const;
};
LimbLayout LimbQposLayout(const mjModel* model, const std::filesystem::path& file);

struct Scenario;
struct GenerateOptions;
// Simulates every subject and trial of a walking scenario into `out_dir` (staged, then moved into
// place).
void GenerateWalkingDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                            const GenerateOptions& options);

}  // namespace simgen
