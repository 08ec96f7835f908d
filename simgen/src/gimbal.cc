#include "simgen/gimbal.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "dataset/dataset.h"
#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/mujoco_model.h"
#include "simgen/rng.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

namespace {

nlohmann::json QuatJson(const Quat& q) {
  const auto w = rfu::QuatToWxyz(q);
  return {w[0], w[1], w[2], w[3]};
}

nlohmann::json Vec3Json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json MatJson(const rfu::Mat3& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return rows;
}

// The geometry the deviation analysis needs, read off the model at the null position.
nlohmann::json GimbalGeometry(const mjModel* m, const fs::path& file, KinematicSensors& ks) {
  const std::vector<double> zero(static_cast<std::size_t>(m->nv), 0.0);
  ks.Evaluate(zero.data(), zero.data(), zero.data());
  const SiteState s2 = ks.Site(1);
  const SiteState s3 = ks.Site(2);
  const int j2 = RequireId(m, file, mjOBJ_JOINT, "j2");
  const mjData* d = ks.data();
  const Vec3 axis_W(d->xaxis[3 * j2], d->xaxis[3 * j2 + 1], d->xaxis[3 * j2 + 2]);
  const Quat q_S3S2 = s3.q_WS.conjugate() * s2.q_WS;
  const Vec3 j2_S3 = s3.q_WS.conjugate() * axis_W;
  return {{"proximal_imu", "imu2"},
          {"distal_imu", "imu3"},
          {"joint", "j2"},
          {"q_S3S2_null", QuatJson(q_S3S2)},
          {"j2_S3", Vec3Json(j2_S3)},
          {"note", "q_S2S3(theta) = q_S3S2_null* (x) exp(theta/2 j2_S3); theta = j2 encoder angle"}};
}

struct TrialResult {
  nlohmann::json json;
};

TrialResult SimulateTrial(const Scenario& sc, const mjModel* m, const fs::path& trial_dir, int index,
                          std::uint64_t trial_seed) {
  fs::create_directories(trial_dir);
  KinematicSensors ks(m, sc.model, {std::begin(kGimbalImus), std::end(kGimbalImus)});
  std::array<int, 3> qadr{};
  for (int j = 0; j < 3; ++j) {
    const int jid = RequireId(m, sc.model, mjOBJ_JOINT, kGimbalJoints[j]);
    qadr[static_cast<std::size_t>(j)] = m->jnt_qposadr[jid];
  }
  const std::array<ManualMotion, 3> motion = {
      ManualMotion(sc.motion.j1, sc.duration_s, DeriveSeed(trial_seed, "motion/j1")),
      ManualMotion(sc.motion.j2, sc.duration_s, DeriveSeed(trial_seed, "motion/j2")),
      ManualMotion(sc.motion.j3, sc.duration_s, DeriveSeed(trial_seed, "motion/j3"))};
  auto state_at = [&](double t, std::vector<double>& q, std::vector<double>& qd, std::vector<double>& qdd) {
    for (std::size_t j = 0; j < 3; ++j) {
      const Kin1 k = motion[j].Eval(t);
      const auto a = static_cast<std::size_t>(qadr[j]);
      q[a] = k.q;
      qd[a] = k.qd;
      qdd[a] = k.qdd;
    }
  };

  const MagneticField field(sc.field);
  const double period_s = sc.imu.sample_period_ms * 1e-3;
  const auto n_samples = static_cast<std::size_t>(std::floor(sc.duration_s / period_s + 1e-9)) + 1;
  const std::size_t n_imu = std::size(kGimbalImus);

  std::vector<std::unique_ptr<ImuErrorModel>> errors;
  std::vector<Vec3> attached_uT(n_imu, Vec3::Zero());
  std::vector<std::unique_ptr<dataset::CsvWriter>> imu_out, truth_out;
  const std::vector<std::string> imu_cols(dataset::kImuColumns.begin(), dataset::kImuColumns.end());
  const std::vector<std::string> truth_cols = dataset::TruthColumns();
  nlohmann::json devices = nlohmann::json::object();
  for (std::size_t i = 0; i < n_imu; ++i) {
    const std::string name = kGimbalImus[i];
    errors.push_back(std::make_unique<ImuErrorModel>(sc.imu.errors, period_s, DeriveSeed(sc.seed, "device/" + name),
                                                     DeriveSeed(trial_seed, "imu/" + name)));
    for (const auto& a : sc.imu.attached) {
      if (a.imu == name) attached_uT[i] += a.FieldAtSensor_uT();
    }
    errors.back()->SetBodyFixedField(attached_uT[i]);
    imu_out.push_back(std::make_unique<dataset::CsvWriter>(trial_dir / (name + ".csv"), imu_cols));
    truth_out.push_back(std::make_unique<dataset::CsvWriter>(trial_dir / ("truth_" + name + ".csv"), truth_cols));
    const ImuDevice& dev = errors.back()->device();
    devices[name] = {{"gyr_matrix", MatJson(dev.gyr_matrix)},
                     {"acc_matrix", MatJson(dev.acc_matrix)},
                     {"mag_soft_iron", MatJson(dev.mag_matrix)},
                     {"gyr_g_sensitivity_rad_s_per_m_s2", MatJson(dev.g_sensitivity)},
                     {"gyr_bias0_rad_s", Vec3Json(dev.gyr_bias0)},
                     {"acc_bias0_m_s2", Vec3Json(dev.acc_bias0)},
                     {"mag_hard_iron_uT", Vec3Json(dev.mag_bias_uT)},
                     {"mag_attached_uT", Vec3Json(attached_uT[i])},
                     {"clock_ppm", dev.clock_ppm}};
  }
  dataset::CsvWriter angles(trial_dir / "angles.csv", {"t_s", "j1_deg", "j2_deg", "j3_deg"});

  const auto nv = static_cast<std::size_t>(m->nv);
  std::vector<double> q(nv, 0.0), qd(nv, 0.0), qdd(nv, 0.0);
  for (std::size_t n = 0; n < n_samples; ++n) {
    for (std::size_t i = 0; i < n_imu; ++i) {
      // Each IMU samples at its own physical instant (clock error, jitter) and stamps it k T.
      const double t_true = errors[i]->SampleInstant(n);
      const double t_stamp = errors[i]->Timestamp(n);
      state_at(t_true, q, qd, qdd);
      ks.Evaluate(q.data(), qd.data(), qdd.data());
      const SiteState s = ks.Site(i);
      const ImuTruth truth{s.gyr, s.acc, s.q_WS.conjugate() * field.Eval(s.p_WS_W)};
      const ImuReading r = errors[i]->Apply(truth);
      imu_out[i]->Row({t_stamp, r.gyr.x(), r.gyr.y(), r.gyr.z(), r.acc.x(), r.acc.y(), r.acc.z(), r.mag_uT.x(),
                       r.mag_uT.y(), r.mag_uT.z()});
      const auto qw = rfu::QuatToWxyz(rfu::Canonical(s.q_WS));
      truth_out[i]->Row({t_stamp, t_true, qw[0], qw[1], qw[2], qw[3], s.p_WS_W.x(), s.p_WS_W.y(), s.p_WS_W.z(),
                         truth.gyr.x(), truth.gyr.y(), truth.gyr.z(), truth.acc.x(), truth.acc.y(), truth.acc.z(),
                         truth.mag_uT.x(), truth.mag_uT.y(), truth.mag_uT.z(), r.gyr_bias.x(), r.gyr_bias.y(),
                         r.gyr_bias.z(), r.acc_bias.x(), r.acc_bias.y(), r.acc_bias.z(), r.mag_bias_uT.x(),
                         r.mag_bias_uT.y(), r.mag_bias_uT.z()});
    }
    const double t = static_cast<double>(n) * period_s;
    state_at(t, q, qd, qdd);
    angles.Row({t, rfu::RadToDeg(q[static_cast<std::size_t>(qadr[0])]),
                rfu::RadToDeg(q[static_cast<std::size_t>(qadr[1])]),
                rfu::RadToDeg(q[static_cast<std::size_t>(qadr[2])])});
  }
  for (auto& w : imu_out) w->Close();
  for (auto& w : truth_out) w->Close();
  angles.Close();

  // Virtual Hall encoders: the hinge angles sampled at their own rate, with noise and quantisation.
  {
    dataset::CsvWriter enc(trial_dir / "encoders.csv", {"t_s", "j1_deg", "j2_deg", "j3_deg"});
    Rng noise(DeriveSeed(trial_seed, "encoder_noise"));
    const double lsb_deg = 360.0 / std::ldexp(1.0, sc.encoders.resolution_bits);
    const double enc_period = 1.0 / sc.encoders.rate_hz;
    const auto n_enc = static_cast<std::size_t>(std::floor(sc.duration_s / enc_period + 1e-9)) + 1;
    for (std::size_t n = 0; n < n_enc; ++n) {
      const double t = static_cast<double>(n) * enc_period;
      std::array<double, 3> reading{};
      for (std::size_t j = 0; j < 3; ++j) {
        const double noisy_deg = rfu::RadToDeg(motion[j].Eval(t).q) + sc.encoders.noise_deg * noise.Normal();
        reading[j] = std::round(noisy_deg / lsb_deg) * lsb_deg;
      }
      enc.Row({t, reading[0], reading[1], reading[2]});
    }
    enc.Close();
  }

  // Protocol phases: the initial rest, then the manual motion.
  const double rest = std::min({sc.motion.j1.rest_start_s, sc.motion.j2.rest_start_s, sc.motion.j3.rest_start_s,
                                sc.duration_s});
  std::vector<dataset::Phase> phases;
  if (rest > 0.0) phases.push_back({"rest", 0.0, rest});
  if (rest < sc.duration_s) phases.push_back({"manual_motion", rest, sc.duration_s});
  dataset::WritePhases(trial_dir / "phases.csv", phases);

  TrialResult r;
  r.json = {{"id", trial_dir.filename().string()},
            {"index", index},
            {"seed", trial_seed},
            {"duration_s", sc.duration_s},
            {"imu_samples", n_samples},
            {"imu_sample_period_s", period_s},
            {"devices", devices}};
  return r;
}

}  // namespace

void GenerateGimbalDataset(const Scenario& sc, const fs::path& out_dir, const GenerateOptions& options) {
  for (const auto& a : sc.imu.attached) {
    if (std::find(std::begin(kGimbalImus), std::end(kGimbalImus), a.imu) == std::end(kGimbalImus)) {
      throw ScenarioError(fmt::format("{}: field 'imu.attached.{}': no such IMU (the gimbal has imu1..imu4)",
                                      sc.file.string(), a.imu));
    }
  }
  const MjModelPtr model = LoadModel(sc.model);
  const mjModel* m = model.get();
  dataset::StagedDir staged(out_dir, options.overwrite);

  KinematicSensors geometry_probe(m, sc.model, {std::begin(kGimbalImus), std::end(kGimbalImus)});
  nlohmann::json imus = nlohmann::json::array();
  for (const char* name : kGimbalImus) {
    const int sid = RequireId(m, sc.model, mjOBJ_SITE, name);
    imus.push_back({{"name", name}, {"site", name}, {"body", mj_id2name(m, mjOBJ_BODY, m->site_bodyid[sid])}});
  }

  nlohmann::json trials = nlohmann::json::array();
  for (int k = 0; k < sc.trials; ++k) {
    const std::string id = fmt::format("trial{:02d}", k + 1);
    const std::uint64_t trial_seed = DeriveSeed(sc.seed, id);
    trials.push_back(SimulateTrial(sc, m, staged.path() / "trials" / id, k, trial_seed).json);
    if (options.progress) options.progress(k + 1, sc.trials);
  }

  nlohmann::json manifest = {
      {"format", dataset::kFormatName},
      {"format_version", dataset::kFormatVersion},
      {"complete", true},
      {"software", {{"name", "rfulab"}, {"version", rfulab::kVersion}, {"mujoco", mj_versionString()}}},
      {"conventions", dataset::ConventionsJson()},
      {"units", dataset::UnitsJson()},
      {"scenario", sc.ToJson()},
      {"seeds", {{"scenario", sc.seed}, {"derivation", "trial seed = DeriveSeed(scenario seed, trial id); "
                                                       "streams = DeriveSeed(trial seed, stream name)"}}},
      {"model", {{"name", "gimbal"}, {"file", sc.model.filename().string()}}},
      {"imus", imus},
      {"gimbal", GimbalGeometry(m, sc.model, geometry_probe)},
      {"trials", trials},
  };
  dataset::WriteJsonFile(staged.path() / "manifest.json", manifest);
  staged.Commit();
}

}  // namespace simgen
