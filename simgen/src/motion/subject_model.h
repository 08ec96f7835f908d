#pragma once
// Private to the walking sources: the lower limb model scaled to one subject.

#include <array>
#include <filesystem>

#include "rfu/quat.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/motion/walking_population.h"

namespace simgen::walking_internal {

// A copy of the nominal model scaled to the subject and with the subject's IMU mountings.
MjModelPtr SubjectModel(const mjModel* base, const std::filesystem::path& file, const Subject& s,
                        std::array<rfu::Quat, kLimbImus.size()>* q_BS_out);

}  // namespace simgen::walking_internal
