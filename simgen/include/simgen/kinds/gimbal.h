#pragma once
// The paper's 3-DoF gimbal experiment (Yi et al. 2021, Section 3.2-3.3), simulated: prescribed
// "manual" motion of the three hinges, exact IMU signals from MuJoCo, virtual IMU errors, virtual
// Hall encoders, written as a dataset in format v1.

#include <filesystem>
#include <functional>

#include "simgen/kinds/trial_setup.h"
#include "simgen/scenario/scenario.h"

namespace simgen {

// IMU sites of models/gimbal.xml, one per segment, and its hinges.
inline constexpr const char* kGimbalImus[] = {"imu1", "imu2", "imu3", "imu4"};
inline constexpr const char* kGimbalJoints[] = {"j1", "j2", "j3"};

// Simulates every trial of a gimbal scenario into `out_dir` (staged, then moved into place).
void GenerateGimbalDataset(const Scenario& scenario, const std::filesystem::path& out_dir,
                           const GenerateOptions& options = {});

}  // namespace simgen
