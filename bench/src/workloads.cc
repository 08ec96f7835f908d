#include "workloads.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <optional>

#include "dataset/dataset.h"
#include "rfu/filter.h"
#include "rfu/joint_axis.h"
#include "simgen/core/rng.h"
#include "simgen/kinds/gimbal.h"
#include "simgen/kinds/walking.h"

namespace bench {
namespace fs = std::filesystem;

const char* ModelName(Model model) {
  switch (model) {
    case Model::kWalking:
      return "walking";
    case Model::kWalkingRealistic:
      return "walking_realistic";
    case Model::kGimbal:
      break;
  }
  return "gimbal";
}

simgen::Scenario MakeScenario(Model model, double length, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path file = dir / fmt::format("bench_{}.yaml", ModelName(model));
  std::ofstream out(file);
  if (model == Model::kWalking || model == Model::kWalkingRealistic) {
    out << "name: bench_walking\nkind: walking\nmodel: lower_limb\nseed: 11\nsubjects: 1\ntrials: "
           "1\n"
        << fmt::format("duration_s: {}\n", 20.0 * length)
        << "imu: {preset: trigno_avanti}\nfield: {preset: plates_treadmill}\n"
           "walking: {mode: treadmill, static_s: 3, functional_s: 8, hip_abduction_s: 6, "
           "transition_s: 1}\n";
    if (model == Model::kWalkingRealistic) out << "realism: {preset: realistic}\n";
  } else {
    const double duration = 30.0 * length;
    out << "name: bench_gimbal\nkind: gimbal\nmodel: gimbal\nseed: 7\ntrials: 1\n"
        << fmt::format("duration_s: {}\n", duration)
        << "imu: {preset: mpu9250, sample_period_ms: 13.5}\nfield: {preset: lab}\n"
        << fmt::format("analysis: {{subset_s: {}}}\n", duration / 3.0) << "motion:\n";
    for (const char* j : {"j1", "j2", "j3"}) {
      out << "  " << j
          << ": {rest_start_s: 2, active_min_s: 4, active_max_s: 8, pause_min_s: 1, pause_max_s: "
             "3}\n";
    }
  }
  out.close();
  return simgen::LoadScenario(file);
}

namespace {

double TrialDuration(const simgen::Scenario& sc) {
  if (!sc.Is<simgen::WalkingSpec>()) return sc.duration_s;
  double end = 0.0;
  for (const auto& p : simgen::WalkingProtocol(sc.As<simgen::WalkingSpec>().walking, sc.duration_s))
    end = std::max(end, p.t_end_s);
  return end;
}

}  // namespace

std::size_t TrialSamples(const simgen::Scenario& sc) {
  const double period = sc.imu.sample_period_ms * 1e-3;
  return static_cast<std::size_t>(std::floor(TrialDuration(sc) / period + 1e-9)) + 1;
}

std::size_t InstantsPerSample(const simgen::Scenario& sc) {
  const bool own = sc.imu.errors.clock_ppm_sigma > 0.0 || sc.imu.errors.jitter_sigma_s > 0.0 ||
                   sc.realism.imu_skew_ms > 0.0;
  return own ? 4 : 1;  // both models have four IMUs
}

FloorInput PrepareFloor(const simgen::Scenario& sc) {
  FloorInput in;
  in.model = simgen::KinematicsOnlyModel(simgen::LoadModel(sc.model).get());
  const mjModel* m = in.model.get();
  in.data.reset(mj_makeData(m));
  const auto nv = static_cast<std::size_t>(m->nv);
  in.samples = TrialSamples(sc);
  in.q.assign(in.samples * nv, 0.0);
  in.qd.assign(in.samples * nv, 0.0);
  in.qdd.assign(in.samples * nv, 0.0);
  const double period = sc.imu.sample_period_ms * 1e-3;
  if (const auto* w = std::get_if<simgen::WalkingSpec>(&sc.spec)) {
    const auto subjects =
        simgen::MakePopulation(w->subjects, w->walking, simgen::DeriveSeed(sc.seed, "population"));
    const std::uint64_t trial_seed = simgen::DeriveSeed(sc.seed, "s01_t1");
    const simgen::WalkingMotion motion(subjects.front(), w->walking, sc.duration_s,
                                       simgen::DeriveSeed(trial_seed, "motion"));
    std::array<std::size_t, simgen::kLimbDofs.size()> adr{};
    for (std::size_t k = 0; k < adr.size(); ++k) {
      adr[k] = static_cast<std::size_t>(
          m->jnt_qposadr[simgen::RequireId(m, sc.model, mjOBJ_JOINT, simgen::kLimbDofs[k])]);
    }
    std::array<double, simgen::kLimbDofs.size()> q{}, qd{}, qdd{};
    for (std::size_t n = 0; n < in.samples; ++n) {
      motion.Eval(static_cast<double>(n) * period, q.data(), qd.data(), qdd.data());
      for (std::size_t k = 0; k < adr.size(); ++k) {
        in.q[n * nv + adr[k]] = q[k];
        in.qd[n * nv + adr[k]] = qd[k];
        in.qdd[n * nv + adr[k]] = qdd[k];
      }
    }
  } else {
    const std::uint64_t trial_seed = simgen::DeriveSeed(sc.seed, "trial01");
    const auto& gm = sc.As<simgen::GimbalSpec>().motion;
    const simgen::ManualMotionParams* params[] = {&gm.j1, &gm.j2, &gm.j3};
    for (std::size_t j = 0; j < 3; ++j) {
      const simgen::ManualMotion motion(
          *params[j], sc.duration_s,
          simgen::DeriveSeed(trial_seed, fmt::format("motion/{}", simgen::kGimbalJoints[j])));
      const auto a = static_cast<std::size_t>(
          m->jnt_qposadr[simgen::RequireId(m, sc.model, mjOBJ_JOINT, simgen::kGimbalJoints[j])]);
      for (std::size_t n = 0; n < in.samples; ++n) {
        const simgen::Kin1 k = motion.Eval(static_cast<double>(n) * period);
        in.q[n * nv + a] = k.q;
        in.qd[n * nv + a] = k.qd;
        in.qdd[n * nv + a] = k.qdd;
      }
    }
  }
  return in;
}

double RunFloor(FloorInput& in) {
  const mjModel* m = in.model.get();
  mjData* d = in.data.get();
  const auto nv = static_cast<std::size_t>(m->nv);
  double sum = 0.0;
  for (std::size_t n = 0; n < in.samples; ++n) {
    for (std::size_t i = 0; i < nv; ++i) {
      d->qpos[i] = in.q[n * nv + i];
      d->qvel[i] = in.qd[n * nv + i];
      d->qacc[i] = in.qdd[n * nv + i];
    }
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    mj_sensorVel(m, d);
    mj_sensorAcc(m, d);
    sum += d->sensordata[0] + d->site_xpos[0];
  }
  return sum;
}

InstantInput PrepareInstants(const simgen::Scenario& sc) {
  const auto* w = std::get_if<simgen::WalkingSpec>(&sc.spec);
  if (!w) throw std::invalid_argument("bench: the instants stage needs a walking scenario");
  InstantInput in;
  const simgen::MjModelPtr model = simgen::LoadModel(sc.model);
  in.layout = simgen::LimbQposLayout(model.get(), sc.model);
  in.sensors = std::make_unique<simgen::KinematicSensors>(
      model.get(), sc.model,
      std::vector<std::string>{"pelvis_imu", "thigh_imu", "shank_imu", "foot_imu"});
  const auto subjects =
      simgen::MakePopulation(w->subjects, w->walking, simgen::DeriveSeed(sc.seed, "population"));
  const std::uint64_t trial_seed = simgen::DeriveSeed(sc.seed, "s01_t1");
  in.motion = std::make_unique<simgen::WalkingMotion>(subjects.front(), w->walking, sc.duration_s,
                                                      simgen::DeriveSeed(trial_seed, "motion"));
  in.samples = TrialSamples(sc);
  in.period_s = sc.imu.sample_period_ms * 1e-3;
  return in;
}

double RunInstants(InstantInput& in) {
  constexpr std::size_t kN = simgen::kLimbDofs.size();
  std::array<double, kN> q{}, qd{}, qdd{};
  const auto nq = static_cast<std::size_t>(in.layout.nq);
  std::vector<double> mq(nq, 0.0), mqd(nq, 0.0), mqdd(nq, 0.0);
  double sum = 0.0;
  for (std::size_t n = 0; n < in.samples; ++n) {
    in.motion->Eval(static_cast<double>(n) * in.period_s, q.data(), qd.data(), qdd.data());
    in.layout.Scatter(q.data(), 0.0, mq.data());
    in.layout.Scatter(qd.data(), 0.0, mqd.data());
    in.layout.Scatter(qdd.data(), 0.0, mqdd.data());
    in.sensors->Evaluate(mq.data(), mqd.data(), mqdd.data());
    const simgen::SiteState s = in.sensors->Site(n % 4);
    sum += s.gyr.x() + s.acc.x() + s.p_WS_W.x();
  }
  return sum;
}

PairInput PreparePair(const fs::path& walking_dataset) {
  const dataset::Manifest manifest = dataset::ReadManifest(walking_dataset);
  const dataset::TrialData trial = dataset::ReadTrial(manifest, manifest.trials.front());
  const rfu::ImuSeries& s1 = trial.imu.at("thigh").imu;
  const rfu::ImuSeries& s2 = trial.imu.at("shank").imu;
  auto hint = [&](const std::string& imu) -> std::optional<rfu::Vec3> {
    for (const auto& info : manifest.imus) {
      if (info.name == imu) return info.lateral_hint_S;
    }
    return std::nullopt;
  };
  PairInput in;
  in.imu = s1;
  rfu::PairData& d = in.pair;
  const auto filter = rfu::MakeFilter("complementary");
  d.t_s = s1.t_s;
  d.q_E1S1 = rfu::EstimateBatch(*filter, s1);
  d.q_E2S2 = rfu::EstimateBatch(*filter, s2);
  d.gyr1 = s1.gyr, d.gyr2 = s2.gyr, d.acc1 = s1.acc, d.acc2 = s2.acc, d.mag1_uT = s1.mag_uT,
  d.mag2_uT = s2.mag_uT;
  // The joint axis as `rfulab estimate` finds it: the centre from the whole series, then the rates
  // and joint-centre accelerations of the walking phase (rfu::JointAxisResidual::kGyrAcc).
  const rfu::PairData at_centre = rfu::AtJointCentre(d);
  std::vector<rfu::Vec3> g1, g2, a1, a2;
  for (const auto& ph : trial.phases) {
    if (dataset::IsTogetherPhase(ph.label)) d.together.push_back({ph.t_start_s, ph.t_end_s});
    if (ph.label != dataset::kPhaseWalking) continue;
    for (std::size_t i = 0; i < s1.size(); ++i) {
      if (s1.t_s[i] >= ph.t_start_s && s1.t_s[i] <= ph.t_end_s) {
        g1.push_back(s1.gyr[i]);
        g2.push_back(s2.gyr[i]);
        a1.push_back(at_centre.acc1[i]);
        a2.push_back(at_centre.acc2[i]);
      }
    }
  }
  const rfu::JointAxisResult axis =
      rfu::IdentifyJointAxis(g1, g2, a1, a2, {}, hint("thigh"), hint("shank"));
  d.j1_S1 = axis.j1_S1;
  d.j2_S2 = axis.j2_S2;
  d.Validate();
  const double period =
      s1.size() > 1 ? (s1.t_s.back() - s1.t_s.front()) / static_cast<double>(s1.size() - 1) : 0.0;
  in.data_s = period * static_cast<double>(s1.size());
  return in;
}

}  // namespace bench
