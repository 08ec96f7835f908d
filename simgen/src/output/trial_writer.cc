#include "simgen/output/trial_writer.h"

#include <bit>
#include <cmath>
#include <limits>
#include <memory>

#include "dataset/dataset.h"
#include "rfulab/version.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Vec3;

nlohmann::json ManifestHeader(const nlohmann::json& scenario, std::uint64_t seed,
                              const std::string& seed_derivation) {
  return {{"format", dataset::kFormatName},
          {"format_version", dataset::kFormatVersion},
          {"complete", true},
          {"software",
           {{"name", "rfulab"},
            {"version", rfulab::kVersion},
            {"mujoco", mj_versionString()},
            {"generator_version", kGeneratorVersion}}},
          {"conventions", dataset::ConventionsJson()},
          {"units", dataset::UnitsJson()},
          {"scenario", scenario},
          {"seeds", {{"scenario", seed}, {"derivation", seed_derivation}}}};
}

TrialOutput WriteTrial(const TrialSpec& spec, const fs::path& trial_dir, TableOutput& tables) {
  fs::create_directories(trial_dir);
  const mjModel* m = spec.model;
  std::vector<std::string> sites;
  for (const auto& imu : spec.imus) sites.push_back(imu.site);
  KinematicSensors ks(m, spec.model_file, sites);
  const std::size_t n_imu = spec.imus.size();
  const auto n_samples =
      static_cast<std::size_t>(std::floor(spec.duration_s / spec.period_s + 1e-9)) + 1;

  std::vector<std::unique_ptr<ImuErrorModel>> errors;
  std::vector<std::unique_ptr<TableSink>> imu_out, truth_out;
  const std::vector<std::string> imu_cols(dataset::kImuColumns.begin(), dataset::kImuColumns.end());
  const std::vector<std::string> truth_cols = dataset::TruthColumns();
  TrialOutput out;
  out.imu_samples = n_samples;
  out.devices = nlohmann::json::object();
  for (const auto& imu : spec.imus) {
    errors.push_back(std::make_unique<ImuErrorModel>(spec.errors, spec.period_s, imu.device_seed,
                                                     imu.trial_seed));
    errors.back()->SetBodyFixedField(imu.attached_uT);
    imu_out.push_back(tables.Open(trial_dir / (imu.name + ".csv"), imu_cols));
    truth_out.push_back(tables.Open(trial_dir / ("truth_" + imu.name + ".csv"), truth_cols));
    const ImuDevice& dev = errors.back()->device();
    out.devices[imu.name] = {{"gyr_matrix", MatJson(dev.gyr_matrix)},
                             {"acc_matrix", MatJson(dev.acc_matrix)},
                             {"mag_soft_iron", MatJson(dev.mag_matrix)},
                             {"gyr_g_sensitivity_rad_s_per_m_s2", MatJson(dev.g_sensitivity)},
                             {"gyr_bias0_rad_s", Vec3Json(dev.gyr_bias0)},
                             {"acc_bias0_m_s2", Vec3Json(dev.acc_bias0)},
                             {"mag_hard_iron_uT", Vec3Json(dev.mag_bias_uT)},
                             {"mag_attached_uT", Vec3Json(imu.attached_uT)},
                             {"clock_ppm", dev.clock_ppm}};
  }
  std::vector<std::string> angle_cols = {"t_s"};
  angle_cols.insert(angle_cols.end(), spec.angle_columns.begin(), spec.angle_columns.end());
  const std::unique_ptr<TableSink> angles = tables.Open(trial_dir / "angles.csv", angle_cols);

  const auto nq = static_cast<std::size_t>(m->nq), nv = static_cast<std::size_t>(m->nv);
  std::vector<double> q(nq, 0.0), qd(nv, 0.0), qdd(nv, 0.0), q_angles(nq, 0.0);
  std::vector<double> angle_row(angle_cols.size(), 0.0);
  // The state and MuJoCo's stages are pure functions of the instant: IMUs that sample at the same
  // instant (no clock error or jitter) share one evaluation, and so does the angles row at the
  // nominal time. The instant is compared bit for bit, so the values are exactly those of a fresh
  // evaluation.
  bool have_state = false;
  std::uint64_t state_bits = 0;  // the instant q, qd, qdd (and, if evaluated, ks) hold
  bool have_kinematics = false;
  auto state_at = [&](double t) {
    const auto bits = std::bit_cast<std::uint64_t>(t);
    if (have_state && bits == state_bits) return false;
    spec.state(t, q.data(), qd.data(), qdd.data());
    have_state = true;
    have_kinematics = false;
    state_bits = bits;
    return true;
  };
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double mag_per_row =
      spec.mag_period_s > spec.period_s ? spec.period_s / spec.mag_period_s : 1.0;
  // 1e-9: a ratio that is a whole fraction (1/4) starts its periods exactly on its rows despite
  // rounding.
  const auto mag_index = [&](std::size_t n) {
    return std::floor(static_cast<double>(n) * mag_per_row + 1e-9);
  };
  for (std::size_t n = 0; n < n_samples; ++n) {
    const bool mag_row = mag_per_row >= 1.0 || n == 0 || mag_index(n) > mag_index(n - 1);
    for (std::size_t i = 0; i < n_imu; ++i) {
      // Each IMU samples at its own physical instant (clock error, jitter) and stamps it k T.
      double t_true = errors[i]->SampleInstant(n);
      if (spec.imus[i].time_offset_s != 0.0) t_true += spec.imus[i].time_offset_s;
      const double t_stamp = errors[i]->Timestamp(n);
      state_at(t_true);
      if (!have_kinematics) {
        ks.Evaluate(q.data(), qd.data(), qdd.data());
        have_kinematics = true;
      }
      rfu::Vec3 alpha_WS_S;
      SiteState s = ks.Site(i, spec.attachment ? &alpha_WS_S : nullptr);
      if (spec.attachment) {
        s = AttachedSignals(s, alpha_WS_S,
                            spec.attachment(i, t_true, q.data(), qd.data(), qdd.data()));
      }
      if (spec.placed) {  // MuJoCo's world is the model frame M: q_WS = q_WM q_MS
        const rfu::Quat q_MS = s.q_WS;
        const rfu::Vec3 p_MS_M = s.p_WS_W;
        s.q_WS = spec.q_WM * q_MS;
        s.p_WS_W = spec.q_WM * p_MS_M + spec.p_WM_W;
      }
      const ImuTruth truth{s.gyr, s.acc, s.q_WS.conjugate() * spec.field->Eval(s.p_WS_W)};
      const ImuReading r = errors[i]->Apply(truth);
      const rfu::Vec3 mag = mag_row ? r.mag_uT : rfu::Vec3::Constant(kNaN);
      imu_out[i]->Row({t_stamp, r.gyr.x(), r.gyr.y(), r.gyr.z(), r.acc.x(), r.acc.y(), r.acc.z(),
                       mag.x(), mag.y(), mag.z()});
      const auto qw = rfu::QuatToWxyz(rfu::Canonical(s.q_WS));
      truth_out[i]->Row({t_stamp,
                         t_true,
                         qw[0],
                         qw[1],
                         qw[2],
                         qw[3],
                         s.p_WS_W.x(),
                         s.p_WS_W.y(),
                         s.p_WS_W.z(),
                         truth.gyr.x(),
                         truth.gyr.y(),
                         truth.gyr.z(),
                         truth.acc.x(),
                         truth.acc.y(),
                         truth.acc.z(),
                         truth.mag_uT.x(),
                         truth.mag_uT.y(),
                         truth.mag_uT.z(),
                         r.gyr_bias.x(),
                         r.gyr_bias.y(),
                         r.gyr_bias.z(),
                         r.acc_bias.x(),
                         r.acc_bias.y(),
                         r.acc_bias.z(),
                         r.mag_bias_uT.x(),
                         r.mag_bias_uT.y(),
                         r.mag_bias_uT.z()});
    }
    const double t = static_cast<double>(n) * spec.period_s;
    angle_row[0] = t;
    if (spec.position && !(have_state && std::bit_cast<std::uint64_t>(t) == state_bits)) {
      spec.position(t, q_angles.data());  // the IMUs sampled elsewhere: qpos alone
      spec.angles(q_angles.data(), angle_row.data() + 1);
    } else {
      state_at(t);
      spec.angles(q.data(), angle_row.data() + 1);
    }
    angles->Row(angle_row);
  }
  for (auto& w : imu_out) w->Close();
  for (auto& w : truth_out) w->Close();
  angles->Close();
  return out;
}

}  // namespace simgen
