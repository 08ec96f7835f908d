#include "simgen/kinds/trial_setup.h"

#include "rfu/units.h"
#include "simgen/core/rng.h"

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

void ApplyTrialVariation(const RealismParams& realism, std::uint64_t trial_seed, TrialSpec& spec,
                         nlohmann::json& record) {
  if (realism.sync_offset_sd_ms > 0 || realism.imu_skew_ms > 0) {
    Rng rng(DeriveSeed(trial_seed, "realism/sync"));
    const double offset_s = 1e-3 * realism.sync_offset_sd_ms * rng.BoxMullerNormal();
    for (auto& imu : spec.imus) {
      imu.time_offset_s = offset_s + 1e-3 * rng.Uniform(-realism.imu_skew_ms, realism.imu_skew_ms);
      record["imu_time_offset_s"][imu.name] = imu.time_offset_s;
    }
  }
  if (realism.start_position_m > 0 || realism.start_heading_deg > 0 || realism.shoe_sole_mm > 0) {
    double x = 0, y = 0, heading = 0;
    if (realism.start_position_m > 0 || realism.start_heading_deg > 0) {
      Rng rng(DeriveSeed(trial_seed, "realism/placement"));
      x = rng.Uniform(-realism.start_position_m, realism.start_position_m);
      y = rng.Uniform(-realism.start_position_m, realism.start_position_m);
      heading = rfu::DegToRad(rng.Uniform(-realism.start_heading_deg, realism.start_heading_deg));
    }
    spec.placed = true;
    spec.q_WM = rfu::Quat(Eigen::AngleAxisd(heading, rfu::Vec3::UnitZ()));
    // Shoes raise the whole subject above the walking surface by the sole.
    spec.p_WM_W = rfu::Vec3(x, y, 1e-3 * realism.shoe_sole_mm);
    record["placement"] = {{"heading_deg", rfu::RadToDeg(heading)},
                           {"offset_m", Vec3Json(spec.p_WM_W)}};
  }
}

}  // namespace simgen
