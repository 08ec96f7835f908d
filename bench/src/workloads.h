#pragma once
// The bench's workloads (internal): its two scenarios, the floor's input and loop, the knee pair of
// a walking trial for the filters and RFU methods.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rfu/imu.h"
#include "rfu/rfu_methods.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/kinds/walking.h"
#include "simgen/motion/walking_motion.h"
#include "simgen/scenario/scenario.h"

namespace bench {

// kWalkingRealistic: the walking workload with `realism: {preset: realistic}` (issue #13's goal:
// at most 1.5x the rigid walking's generation time).
enum class Model { kWalking, kWalkingRealistic, kGimbal };
inline constexpr Model kModels[] = {Model::kWalking, Model::kWalkingRealistic, Model::kGimbal};
const char* ModelName(Model model);

// The bench scenario of `model` with a trial `length` times the base (walking: quick_walking's
// protocol with a 20-s walk, one subject, trigno_avanti, plates_treadmill; gimbal: quick_gimbal's
// 30-s trial with mpu9250 and the lab field), written as YAML into `dir` and loaded from there. One
// trial each.
simgen::Scenario MakeScenario(Model model, double length, const std::filesystem::path& dir);

// IMU samples (per IMU) of the scenario's trial, as simgen counts them.
std::size_t TrialSamples(const simgen::Scenario& sc);

// Distinct sampling instants per sample that the scenario's IMUs need: every IMU its own when
// clocks drift or jitter, or when realism's synchronisation skews them against each other
// (realism.imu_skew_ms), else one shared instant.
std::size_t InstantsPerSample(const simgen::Scenario& sc);

// The floor's input: the joint state of the scenario's first trial at every IMU sample time.
struct FloorInput {
  simgen::MjModelPtr model;
  simgen::MjDataPtr data;  // sized for these stages (simgen::KinematicsOnlyModel), as simgen's own
  std::size_t samples = 0;
  std::vector<double> q, qd, qdd;  // samples x nv
};
FloorInput PrepareFloor(const simgen::Scenario& sc);

// One pass of the floor over every sample: MuJoCo's kinematics and sensor stages and nothing else.
// Returns a sum of sensor values so that the work cannot be dropped.
double RunFloor(FloorInput& in);

// The least work one more sampling instant costs a walking trial, whatever else is simulated: the
// motion's state there (simgen::WalkingMotion::Eval), MuJoCo's kinematic stages
// (simgen::KinematicSensors::Evaluate) and one IMU site's readings (KinematicSensors::Site), at
// the instants of the scenario's first trial, one IMU site per instant in turn.
struct InstantInput {
  std::unique_ptr<simgen::WalkingMotion> motion;
  std::unique_ptr<simgen::KinematicSensors> sensors;
  simgen::LimbLayout layout;
  std::size_t samples = 0;
  double period_s = 0.0;
};
InstantInput PrepareInstants(const simgen::Scenario& sc);
// One pass over the trial's samples, one instant each; returns a sum of readings (kept).
double RunInstants(InstantInput& in);

// The knee pair (thigh, shank) of the first trial of a walking dataset, as `rfulab estimate` builds
// it: complementary-filter estimates, the joint axis identified over the walking phase, the hip
// abduction calibrations. `imu` is the thigh's series (the filters' input).
struct PairInput {
  rfu::PairData pair;
  rfu::ImuSeries imu;
  double data_s = 0.0;  // seconds of data (samples x period)
};
PairInput PreparePair(const std::filesystem::path& walking_dataset);

}  // namespace bench
