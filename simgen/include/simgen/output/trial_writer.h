#pragma once
// Simulates and writes one trial's IMU and truth files for any model with prescribed joint motion:
// each IMU samples at its own physical instants (clock error, jitter), MuJoCo's kinematics and
// sensor stages give the exact signals there, the magnetic field is evaluated at the sensor's
// position, the IMU's error model turns them into readings. Files (docs/dataset_format.md):
// <imu>.csv, truth_<imu>.csv, angles.csv, each row streamed to its table as it is computed (nothing
// of the trial is buffered).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dataset/json_values.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/output/table_sink.h"
#include "simgen/sensors/imu_error_model.h"
#include "simgen/sensors/magnetic_field.h"
#include "simgen/sensors/soft_tissue.h"

namespace simgen {

struct TrialImu {
  std::string name;                           // file name stem
  std::string site;                           // MuJoCo site
  std::uint64_t device_seed;                  // the same in every trial
  std::uint64_t trial_seed;                   // this trial
  rfu::Vec3 attached_uT = rfu::Vec3::Zero();  // body-fixed field (attached magnet), in S
  // Synchronisation error: the IMU samples this much later than its stamps and the reference
  // angles say (a per-trial offset plus its own skew, simgen/core/realism.h) [s].
  double time_offset_s = 0.0;
};

struct TrialSpec {
  const mjModel* model = nullptr;
  std::filesystem::path model_file;
  std::vector<TrialImu> imus;
  ImuErrorParams errors;
  const MagneticField* field = nullptr;
  double duration_s = 0.0;
  double period_s = 0.0;
  // The magnetometer's period (<= period_s: every row). Row n holds a new field reading, measured
  // at that row's instant, when a magnetometer period has begun since row n - 1 (floor(n T / T_mag)
  // grew; row 0 always); the other rows' magnetometer columns are NaN, as a logger writes a slower
  // magnetometer.
  double mag_period_s = 0.0;
  // Joint state at time t: qpos (model->nq), qvel and qacc (model->nv).
  std::function<void(double t, double* q, double* qd, double* qdd)> state;
  // Optional: qpos alone at time t, exactly the q that `state` gives (cheaper where the velocity
  // and acceleration are not needed). The angles row of an instant no IMU sampled uses it.
  std::function<void(double t, double* q)> position;
  // Ground-truth angle columns of angles.csv (besides t_s) and how to get them from qpos
  // (model->nq) [deg].
  std::vector<std::string> angle_columns;
  std::function<void(const double* q, double* angles_deg)> angles;
  // Optional: IMU i is not rigid on its site; its attachment's motion relative to the site at time
  // t and state q, qd, qdd (simgen/sensors/soft_tissue.h). The truth file then holds the
  // attachment's pose.
  std::function<AttachmentMotion(std::size_t imu, double t, const double* q, const double* qd,
                                 const double* qdd)>
      attachment;
  // Where the trial takes place in the lab: the model's world frame M in the lab frame W, a
  // rotation about the vertical and a shift (trial-to-trial variation). The field is evaluated
  // and the truth poses are written in W; a rotation about the vertical leaves the gyroscope and
  // accelerometer signals unchanged. `placed` false: M is W (nothing is transformed).
  bool placed = false;
  rfu::Quat q_WM = rfu::Quat::Identity();
  rfu::Vec3 p_WM_W = rfu::Vec3::Zero();
};

struct TrialOutput {
  std::size_t imu_samples = 0;
  nlohmann::json devices;  // per IMU: the drawn device parameters
};

// Simulates the trial and writes its tables to `tables` (CSV files by default) under `trial_dir`.
TrialOutput WriteTrial(const TrialSpec& spec, const std::filesystem::path& trial_dir,
                       TableOutput& tables = CsvFiles());

// The version of the simulation's numerical recipe, in the manifest's `software.generator_version`:
// the same scenario and seed give the same bytes within a version and statistically the same data
// across versions (docs/dataset_format.md, "Generator version"). 1: Box-Muller normals, every gait
// harmonic and modulation from sin and cos (datasets before 2026-12-25, whose manifests lack the
// field); 2: Boost.Random's ziggurat, harmonics and modulations by angle addition.
inline constexpr int kGeneratorVersion = 2;

// The fields every dataset manifest starts with: format, version, completeness, software,
// conventions, units, the resolved scenario and the scenario seed with `seed_derivation` (how trial
// and device seeds follow).
nlohmann::json ManifestHeader(const nlohmann::json& scenario, std::uint64_t seed,
                              const std::string& seed_derivation);

// The JSON arrays of vectors, matrices and quaternions (dataset/json_values.h).
using dataset::MatJson;
using dataset::QuatJson;
using dataset::Vec3Json;

}  // namespace simgen
