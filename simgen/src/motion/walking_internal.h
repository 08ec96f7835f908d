#pragma once
// Private to the walking sources (population, gait synthesis, model scaling, generation): the limb
// model's nominal stature, its IMU sites and the degrees of freedom addressed by name.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "simgen/motion/walking_population.h"

namespace simgen::walking_internal {

inline constexpr std::size_t kNumDofs = kLimbDofs.size();
inline constexpr double kNominalHeight = 1.75;  // models/lower_limb.xml is built for this stature
inline constexpr const char* kImuSites[] = {"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"};

constexpr std::size_t Dof(std::string_view name) {
  for (std::size_t i = 0; i < kNumDofs; ++i) {
    if (name == kLimbDofs[i]) return i;
  }
  throw std::logic_error("no DoF " + std::string(name));
}

// The DoFs the motion addresses by name, resolved at compile time.
inline constexpr std::size_t kPelvisTx = Dof("pelvis_tx"), kPelvisTy = Dof("pelvis_ty"),
                             kPelvisTz = Dof("pelvis_tz");
inline constexpr std::size_t kHipFlexion = Dof("hip_flexion"), kHipAdduction = Dof("hip_adduction"),
                             kHipRotation = Dof("hip_rotation");
inline constexpr std::size_t kKneeFlexion = Dof("knee_flexion"),
                             kKneeAdduction = Dof("knee_adduction"),
                             kKneeRotation = Dof("knee_rotation"),
                             kAnkleFlexion = Dof("ankle_flexion");

}  // namespace simgen::walking_internal
