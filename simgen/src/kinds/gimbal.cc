#include "simgen/kinds/gimbal.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "dataset/dataset.h"
#include "rfu/units.h"
#include "rfulab/version.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/output/async_tables.h"
#include "simgen/output/hdf5_tables.h"
#include "simgen/output/trial_writer.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

namespace {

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
  return {
      {"proximal_imu", "imu2"},
      {"distal_imu", "imu3"},
      {"joint", "j2"},
      {"q_S3S2_null", QuatJson(q_S3S2)},
      {"j2_S3", Vec3Json(j2_S3)},
      {"note", "q_S2S3(theta) = q_S3S2_null* (x) exp(theta/2 j2_S3); theta = j2 encoder angle"}};
}

struct TrialResult {
  nlohmann::json json;
};

TrialResult SimulateTrial(const Scenario& sc, const mjModel* m, const fs::path& trial_dir,
                          int index, std::uint64_t trial_seed, TableOutput& tables) {
  const GimbalSpec& gimbal = sc.As<GimbalSpec>();
  std::array<int, 3> qadr{};
  for (int j = 0; j < 3; ++j) {
    const int jid = RequireId(m, sc.model, mjOBJ_JOINT, kGimbalJoints[j]);
    qadr[static_cast<std::size_t>(j)] = m->jnt_qposadr[jid];
  }
  const std::array<ManualMotion, 3> motion = {
      ManualMotion(gimbal.motion.j1, sc.duration_s, DeriveSeed(trial_seed, "motion/j1")),
      ManualMotion(gimbal.motion.j2, sc.duration_s, DeriveSeed(trial_seed, "motion/j2")),
      ManualMotion(gimbal.motion.j3, sc.duration_s, DeriveSeed(trial_seed, "motion/j3"))};

  const MagneticField field(sc.field);
  TrialSpec spec = ScenarioTrialSpec(sc, m, field);
  for (const char* name : kGimbalImus) {
    spec.imus.push_back(ScenarioTrialImu(sc, name, name,
                                         DeriveSeed(sc.seed, std::string("device/") + name),
                                         DeriveSeed(trial_seed, std::string("imu/") + name)));
  }
  spec.state = [&](double t, double* q, double* qd, double* qdd) {
    for (std::size_t j = 0; j < 3; ++j) {
      const Kin1 k = motion[j].Eval(t);
      const auto a = static_cast<std::size_t>(qadr[j]);
      q[a] = k.q;
      qd[a] = k.qd;
      qdd[a] = k.qdd;
    }
  };
  spec.position = [&](double t, double* q) {
    for (std::size_t j = 0; j < 3; ++j)
      q[static_cast<std::size_t>(qadr[j])] = motion[j].Position(t);
  };
  spec.angle_columns = {"j1_deg", "j2_deg", "j3_deg"};
  spec.angles = [&](const double* q, double* out) {
    for (std::size_t j = 0; j < 3; ++j)
      out[j] = rfu::RadToDeg(q[static_cast<std::size_t>(qadr[j])]);
  };
  const TrialOutput written = WriteTrial(spec, trial_dir, tables);
  const std::size_t n_samples = written.imu_samples;
  const double period_s = spec.period_s;
  const nlohmann::json& devices = written.devices;

  // Virtual Hall encoders: the hinge angles sampled at their own rate, with noise and quantisation.
  {
    const std::unique_ptr<TableSink> enc =
        tables.Open(trial_dir / "encoders.csv", {"t_s", "j1_deg", "j2_deg", "j3_deg"});
    Rng noise(DeriveSeed(trial_seed, "encoder_noise"));
    const double lsb_deg = 360.0 / std::ldexp(1.0, gimbal.encoders.resolution_bits);
    const double enc_period = 1.0 / gimbal.encoders.rate_hz;
    const auto n_enc = static_cast<std::size_t>(std::floor(sc.duration_s / enc_period + 1e-9)) + 1;
    for (std::size_t n = 0; n < n_enc; ++n) {
      const double t = static_cast<double>(n) * enc_period;
      std::array<double, 3> reading{};
      for (std::size_t j = 0; j < 3; ++j) {
        const double deg = rfu::RadToDeg(motion[j].Position(t));
        double noisy_deg = deg;
        // Without noise the term is a zero (0 N), which leaves a nonzero angle exactly as it is:
        // its draw is skipped (the stream still advances). A zero angle takes the sign of the sum
        // of two zeros, which depends on the draw's sign: it is drawn.
        if (gimbal.encoders.noise_deg == 0.0 && deg != 0.0)
          noise.SkipNormal();
        else
          noisy_deg = deg + gimbal.encoders.noise_deg * noise.Normal();
        reading[j] = std::round(noisy_deg / lsb_deg) * lsb_deg;
      }
      enc->Row({t, reading[0], reading[1], reading[2]});
    }
    enc->Close();
  }

  // Protocol phases: the initial rest, then the manual motion.
  const double rest = std::min({gimbal.motion.j1.rest_start_s, gimbal.motion.j2.rest_start_s,
                                gimbal.motion.j3.rest_start_s, sc.duration_s});
  std::vector<dataset::Phase> phases;
  if (rest > 0.0) phases.push_back({dataset::kPhaseRest, 0.0, rest});
  if (rest < sc.duration_s) phases.push_back({dataset::kPhaseManualMotion, rest, sc.duration_s});
  tables.WritePhases(trial_dir / "phases.csv", phases);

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

void GenerateGimbalDataset(const Scenario& sc, const fs::path& out_dir,
                           const GenerateOptions& options) {
  for (const auto& a : sc.imu.attached) {
    if (std::find(std::begin(kGimbalImus), std::end(kGimbalImus), a.imu) == std::end(kGimbalImus)) {
      throw ScenarioError(
          fmt::format("{}: field 'imu.attached.{}': no such IMU (the gimbal has imu1..imu4)",
                      sc.file.string(), a.imu));
    }
  }
  const MjModelPtr model = LoadModel(sc.model);
  const mjModel* m = model.get();
  dataset::StagedDir staged(out_dir, options.overwrite);
  const std::unique_ptr<Hdf5Tables> hdf5 = Hdf5Output(staged.path(), options);
  TableOutput& tables = options.tables ? *options.tables : hdf5 ? *hdf5 : CsvFiles();

  KinematicSensors geometry_probe(m, sc.model, {std::begin(kGimbalImus), std::end(kGimbalImus)});
  nlohmann::json imus = nlohmann::json::array();
  for (const char* name : kGimbalImus) {
    const int sid = RequireId(m, sc.model, mjOBJ_SITE, name);
    imus.push_back(
        {{"name", name}, {"site", name}, {"body", mj_id2name(m, mjOBJ_BODY, m->site_bodyid[sid])}});
  }

  nlohmann::json trials = nlohmann::json::array();
  std::vector<nlohmann::json> per_trial(static_cast<std::size_t>(sc.trials));
  std::mutex progress_mutex;
  int done = 0;
  ParallelFor(sc.trials, options.jobs, [&](int k) {
    const std::string id = fmt::format("trial{:02d}", k + 1);
    const std::uint64_t trial_seed = DeriveSeed(sc.seed, id);
    std::optional<AsyncTables> async;  // the tables written beside the simulation
    if (UsesWriterThreads(options)) async.emplace(tables);
    per_trial[static_cast<std::size_t>(k)] =
        SimulateTrial(sc, m, staged.path() / "trials" / id, k, trial_seed,
                      async ? static_cast<TableOutput&>(*async) : tables)
            .json;
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (options.progress) options.progress(done, sc.trials);
  });
  for (auto& t : per_trial) trials.push_back(std::move(t));

  nlohmann::json manifest =
      ManifestHeader(sc.ToJson(), sc.seed,
                     "trial seed = DeriveSeed(scenario seed, trial id); device seed = "
                     "DeriveSeed(scenario seed, device/<imu>); streams = DeriveSeed(trial "
                     "seed, stream name)");
  manifest["model"] = {{"name", "gimbal"}, {"file", sc.model.filename().string()}};
  manifest["imus"] = imus;
  manifest["gimbal"] = GimbalGeometry(m, sc.model, geometry_probe);
  manifest["trials"] = trials;
  if (hdf5) hdf5->Finish(&manifest);
  dataset::WriteJsonFile(staged.path() / "manifest.json", manifest);
  staged.Commit();
}

}  // namespace simgen
