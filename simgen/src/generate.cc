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
