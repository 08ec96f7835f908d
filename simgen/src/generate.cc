#include "simgen/generate.h"

#include "simgen/gimbal.h"
#include "simgen/rig.h"
#include "simgen/scenario.h"
#include "simgen/walking.h"

namespace simgen {

TrialSpec ScenarioTrialSpec(const Scenario& sc, const mjModel* model, const MagneticField& field) {
  TrialSpec spec;
  spec.model = model;
  spec.model_file = sc.model;
  spec.errors = sc.imu.errors;
  spec.field = &field;
  spec.duration_s = sc.duration_s;
  spec.period_s = sc.imu.sample_period_ms * 1e-3;
  spec.mag_period_s = sc.imu.mag_sample_period_ms * 1e-3;
  return spec;
}

TrialImu ScenarioTrialImu(const Scenario& sc, const std::string& name, const std::string& site,
                          std::uint64_t device_seed, std::uint64_t trial_seed) {
  TrialImu imu{name, site, device_seed, trial_seed, rfu::Vec3::Zero()};
  for (const auto& a : sc.imu.attached) {
    if (a.imu == name) imu.attached_uT += a.FieldAtSensor_uT();
  }
  return imu;
}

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
