#include "simgen/kinds/walking.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "motion/subject_model.h"
#include "motion/walking_internal.h"
#include "rfu/quat.h"
#include "rfu/units.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/kinds/trial_setup.h"
#include "simgen/output/async_tables.h"
#include "simgen/output/hdf5_tables.h"
#include "simgen/output/omc.h"
#include "simgen/output/trial_writer.h"
#include "simgen/scenario/scenario.h"
#include "simgen/sensors/magnetic_field.h"
#include "simgen/sensors/soft_tissue.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;
using walking_internal::kHipFlexion;
using walking_internal::kImuSites;
using walking_internal::kKneeFlexion;
using walking_internal::kNumDofs;
using walking_internal::SubjectModel;

namespace {

constexpr const char* kImuBodies[] = {"pelvis", "thigh", "shank", "foot"};

// The joint DoFs each IMU's soft tissue follows and their ranges in normative gait
// (docs/realism.md) [deg].
struct StaDof {
  const char* dof;
  double range_deg;
};
const std::vector<StaDof> kStaDofs[] = {{{"hip_flexion", 40}, {"hip_adduction", 12}},  // pelvis
                                        {{"hip_flexion", 40},
                                         {"hip_adduction", 12},
                                         {"hip_rotation", 12},
                                         {"knee_flexion", 60}},                            // thigh
                                        {{"knee_flexion", 60}, {"ankle_flexion", 30}},     // shank
                                        {{"ankle_flexion", 30}, {"ankle_adduction", 8}}};  // foot

SoftTissueArtefact::Amplitudes StaAmplitudes(const RealismParams& r, std::size_t imu) {
  const double sta_deg[] = {r.sta_pelvis_deg, r.sta_thigh_deg, r.sta_shank_deg, r.sta_foot_deg};
  const double sta_mm[] = {r.sta_pelvis_mm, r.sta_thigh_mm, r.sta_shank_mm, r.sta_foot_mm};
  const double wob_deg[] = {0.0, r.wobble_thigh_deg, r.wobble_shank_deg, r.wobble_foot_deg};
  const double wob_mm[] = {0.0, r.wobble_thigh_mm, r.wobble_shank_mm, r.wobble_foot_mm};
  const double impact[] = {r.impact_pelvis_m_s2, r.impact_thigh_m_s2, r.impact_shank_m_s2,
                           r.impact_foot_m_s2};
  return {rfu::DegToRad(sta_deg[imu]), 1e-3 * sta_mm[imu], rfu::DegToRad(wob_deg[imu]),
          1e-3 * wob_mm[imu], impact[imu]};
}

bool AnyAttachment(const RealismParams& r) {
  for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
    const auto a = StaAmplitudes(r, i);
    if (a.sta_rad > 0 || a.sta_m > 0 || a.wobble_rad > 0 || a.wobble_m > 0 || a.impact_m_s2 > 0)
      return true;
  }
  return false;
}

// A rotation of uniform axis and of angle uniform in [lo, hi] [rad].
Quat RandomRotation(Rng& rng, double lo, double hi) {
  const Vec3 axis = UniformDirection(rng);
  return Quat(Eigen::AngleAxisd(rng.Uniform(lo, hi), axis));
}

}  // namespace

void LimbLayout::Scatter(const double* limb, double knee_ap_m, double* qpos) const {
  for (std::size_t d = 0; d < kNumDofs; ++d) qpos[static_cast<std::size_t>(adr[d])] = limb[d];
  if (knee_ap >= 0) qpos[static_cast<std::size_t>(knee_ap)] = knee_ap_m;
}

LimbLayout LimbQposLayout(const mjModel* model, const fs::path& file) {
  LimbLayout l;
  for (std::size_t d = 0; d < kNumDofs; ++d)
    l.adr[d] = model->jnt_qposadr[RequireId(model, file, mjOBJ_JOINT, kLimbDofs[d])];
  const int ap = mj_name2id(model, mjOBJ_JOINT, kKneeApJoint);
  if (ap >= 0) {
    if (model->jnt_type[ap] != mjJNT_SLIDE)
      throw ModelError(fmt::format("{}: joint '{}' is not a slide", file.string(), kKneeApJoint));
    l.knee_ap = model->jnt_qposadr[ap];
  }
  // One qpos per DoF (hinges and slides: a qpos address is its qvel address), nothing else.
  const int n = static_cast<int>(kNumDofs) + (ap >= 0 ? 1 : 0);
  if (model->nv != n || model->nq != n) {
    throw ModelError(fmt::format("{}: expected {} degrees of freedom (the limb's {}{}), found {}",
                                 file.string(), n, kNumDofs,
                                 ap >= 0 ? fmt::format(" and '{}'", kKneeApJoint) : "", model->nv));
  }
  l.nq = model->nq;
  return l;
}

namespace {

struct Recording {
  std::size_t subject;
  WalkingRecording kind;
  int trial;  // the trial it is, or whose seating of the IMUs it shares (the calibrations)
  std::string id;
  double block_start_s = 0.0;  // per block: where it starts on the block's clock [s]
};

// Step 1: what the scenario asks of the limb, checked before any output: the IMUs the magnets are
// attached to (before the model is loaded), then the model's layout, the knee's slide where the
// realism moves it, a motion file that reads.
void CheckAttachedImus(const Scenario& sc) {
  for (const auto& a : sc.imu.attached) {
    if (std::find(kLimbImus.begin(), kLimbImus.end(), a.imu) == kLimbImus.end()) {
      throw ScenarioError(fmt::format(
          "{}: field 'imu.attached.{}': no such IMU (the limb has pelvis, thigh, shank, foot)",
          sc.file.string(), a.imu));
    }
  }
}

LimbLayout CheckLimbModel(const Scenario& sc, const mjModel* base) {
  const LimbLayout layout = LimbQposLayout(base, sc.model);
  if (sc.realism.knee_ap_translation_mm != 0.0 && layout.knee_ap < 0) {
    throw ModelError(fmt::format(
        "{}: realism.knee_ap_translation_mm {} needs the knee's slide '{}' (models/lower_limb.xml)",
        sc.model.string(), sc.realism.knee_ap_translation_mm, kKneeApJoint));
  }
  return layout;
}

// The scenario's motion file, read once and checked before any output (a scenario built in code
// never went through the reader); none for the parametric gait.
std::optional<MotFile> ReadMotionFile(const WalkingParams& wp) {
  if (wp.motion_file.empty()) return std::nullopt;
  MotFile mot(wp.motion_file, WalkingMotConventions(wp), "walking.motion_in_degrees");
  CheckWalkingMotPlausible(mot, wp);
  return mot;
}

nlohmann::json OrNull(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// What is recorded: per trial the whole protocol, or per block (walking.calibration per_block) a
// calibration recording before a subject's trials and one after them, each trial its own.
std::vector<Recording> PlanRecordings(const Scenario& sc, const std::vector<Subject>& subjects) {
  const WalkingParams& wp = sc.As<WalkingSpec>().walking;
  const bool per_block = wp.calibration == "per_block";
  std::vector<Recording> recordings;
  {
    auto length = [&](WalkingRecording kind) {
      return WalkingProtocol(wp, sc.duration_s, kind).back().t_end_s;
    };
    const double pre_s = length(WalkingRecording::kCalibrationPre);
    const double trial_s = length(WalkingRecording::kTrial);
    for (std::size_t si = 0; si < subjects.size(); ++si) {
      const std::string& sid = subjects[si].id;
      if (per_block)
        recordings.push_back({si, WalkingRecording::kCalibrationPre, 0, sid + "_cal_pre"});
      for (int ti = 0; ti < sc.trials; ++ti) {
        recordings.push_back({si,
                              per_block ? WalkingRecording::kTrial : WalkingRecording::kProtocol,
                              ti, fmt::format("{}_t{}", sid, ti + 1),
                              pre_s + wp.block_rest_s + ti * (trial_s + wp.block_rest_s)});
      }
      if (per_block) {
        recordings.push_back({si, WalkingRecording::kCalibrationPost, sc.trials - 1,
                              sid + "_cal_post",
                              pre_s + wp.block_rest_s + sc.trials * (trial_s + wp.block_rest_s)});
      }
    }
  }
  return recordings;
}

// What every recording of the limb shares: per IMU the axis that is vertical when the subject
// stands and the degrees of freedom its soft tissue follows.
struct LimbConstants {
  std::array<Vec3, kLimbImus.size()> up_S;
  std::array<std::vector<AdjacentDof>, kLimbImus.size()> sta_dofs;
};
LimbConstants MakeLimbConstants(const Scenario& sc, const mjModel* base) {
  LimbConstants lc;
  auto& up_S = lc.up_S;
  auto& sta_dofs = lc.sta_dofs;
  // Each IMU's axis that is vertical when the subject stands (the nominal mounting, null pose):
  // the direction an impact reaches it along.
  {
    std::vector<std::string> sites(std::begin(kImuSites), std::end(kImuSites));
    KinematicSensors ks(base, sc.model, sites);
    const std::vector<double> zero(static_cast<std::size_t>(base->nq), 0.0);
    ks.Evaluate(zero.data(), zero.data(), zero.data());
    for (std::size_t i = 0; i < kLimbImus.size(); ++i)
      up_S[i] = ks.Site(i).q_WS.conjugate() * Vec3::UnitZ();
  }
  for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
    for (const auto& d : kStaDofs[i]) {
      // A qpos index is its qvel index (LimbQposLayout: one qpos per DoF).
      const int jid = RequireId(base, sc.model, mjOBJ_JOINT, d.dof);
      sta_dofs[i].push_back(
          {static_cast<std::size_t>(base->jnt_qposadr[jid]), rfu::DegToRad(d.range_deg)});
    }
  }
  return lc;
}

// Everything a recording reads (SimulateRecording), set up once per dataset.
struct WalkingRun {
  const Scenario& sc;
  const std::vector<Subject>& subjects;
  const MagneticField& field;
  const MjModelPtr& base;
  const LimbLayout& layout;
  const LimbConstants& limb;
  const std::vector<std::string>& angle_cols;
  const fs::path& root;  // the staged dataset
  TableOutput& tables;
  bool per_block = false;
  bool write_thread = false;  // GenerateOptions::write_thread, for the dataset's own tables
};

// What one recording gives back: its manifest record and, for a subject's first trial, the IMUs'
// mountings (the subject's true mountings).
struct RecordingResult {
  nlohmann::json record;
  std::optional<std::array<Quat, kLimbImus.size()>> mounting;
};

// Step 3: one recording (a trial, or per block a calibration recording) simulated and written.
RecordingResult SimulateRecording(const WalkingRun& w, const Recording& rec) {
  const Scenario& sc = w.sc;
  const WalkingSpec& walking = sc.As<WalkingSpec>();
  const RealismParams& realism = sc.realism;
  const std::vector<Subject>& subjects = w.subjects;
  const MagneticField& field = w.field;
  const MjModelPtr& base = w.base;
  const LimbLayout& layout = w.layout;
  const auto& qadr = layout.adr;
  const auto& up_S = w.limb.up_S;
  const auto& sta_dofs = w.limb.sta_dofs;
  const bool soft_tissue = AnyAttachment(realism);
  const std::vector<std::string>& angle_cols = w.angle_cols;
  const fs::path& root = w.root;
  std::optional<AsyncTables> async;  // the tables written beside the simulation
  if (w.write_thread) async.emplace(w.tables);
  TableOutput& tables = async ? static_cast<TableOutput&>(*async) : w.tables;
  const bool per_block = w.per_block;
  RecordingResult result;
  const std::size_t si = rec.subject;
  const int ti = rec.trial;
  const bool is_trial =
      rec.kind == WalkingRecording::kProtocol || rec.kind == WalkingRecording::kTrial;
  const Subject& subj = subjects[si];
  const std::string& id = rec.id;
  const std::uint64_t trial_seed = DeriveSeed(sc.seed, id);
  // The seating of the IMUs is the trial's (a calibration recording: the trial it is next to).
  const std::uint64_t seating_seed = DeriveSeed(sc.seed, fmt::format("{}_t{}", subj.id, ti + 1));
  std::array<Quat, kLimbImus.size()> q_BS;
  nlohmann::json realism_json = nlohmann::json::object();
  // Sensor slip between trials: the IMUs of every trial after the first are re-seated.
  Subject seated = subj;
  std::array<Vec3, kLimbImus.size()> shift_B;
  shift_B.fill(Vec3::Zero());
  if (ti > 0 && (realism.slip_max_deg > 0 || realism.slip_mm > 0)) {
    for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
      Rng rng(DeriveSeed(seating_seed, std::string("realism/slip/") + kLimbImus[i]));
      const Quat slip = RandomRotation(rng, rfu::DegToRad(realism.slip_min_deg),
                                       rfu::DegToRad(realism.slip_max_deg));
      seated.misalignment[i] = (subj.misalignment[i] * slip).normalized();
      shift_B[i] = 1e-3 * realism.slip_mm * rng.Uniform() * UniformDirection(rng);
      realism_json["slip"][kLimbImus[i]] = {
          {"rotation_deg", rfu::RadToDeg(rfu::RotationAngle(slip))},
          {"shift_m", Vec3Json(shift_B[i])}};
    }
  }
  const MjModelPtr model = SubjectModel(base.get(), sc.model, seated, &q_BS);
  for (std::size_t i = 0; i < kLimbImus.size() && !realism_json.empty(); ++i) {
    const int sid = RequireId(model.get(), sc.model, mjOBJ_SITE, kImuSites[i]);
    for (int c = 0; c < 3; ++c) model->site_pos[3 * sid + c] += shift_B[i][c];
  }
  if (ti == 0 && is_trial) result.mounting = q_BS;
  const WalkingMotion motion(subj, walking.walking, sc.duration_s, DeriveSeed(trial_seed, "motion"),
                             realism, DeriveSeed(trial_seed, "realism/motion"), rec.kind);

  TrialSpec spec = ScenarioTrialSpec(sc, model.get(), field);
  spec.duration_s = motion.duration_s();  // the protocol around the walking phase
  for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
    const std::string name = kLimbImus[i];
    spec.imus.push_back(ScenarioTrialImu(
        sc, name, kImuSites[i], DeriveSeed(sc.seed, fmt::format("device/{}/{}", subj.id, name)),
        DeriveSeed(trial_seed, "imu/" + name)));
  }
  // Realism: synchronisation and placement in the lab (any kind), soft tissue (the limb's).
  ApplyTrialVariation(realism, trial_seed, spec, realism_json);
  std::vector<SoftTissueArtefact> sta;
  if (soft_tissue) {
    const DampedOscillation wobble(realism.wobble_hz, realism.wobble_damping,
                                   DampedOscillation::Peak::kDisplacement);
    const DampedOscillation impact(realism.impact_hz, realism.impact_damping,
                                   DampedOscillation::Peak::kAcceleration);
    for (std::size_t i = 0; i < kLimbImus.size(); ++i) {
      Rng rng(DeriveSeed(sc.seed, fmt::format("realism/sta/{}/{}", subj.id, kLimbImus[i])));
      sta.emplace_back(sta_dofs[i], StaAmplitudes(realism, i), wobble, impact, up_S[i], rng);
      sta.back().SetHeelStrikes(motion.heel_strikes_s(), motion.heel_strike_weights());
    }
    spec.attachment = [&sta](std::size_t i, double t, const double* q, const double* qd,
                             const double* qdd) { return sta[i].Eval(t, q, qd, qdd); };
    realism_json["heel_strikes"] = motion.heel_strikes_s().size();
  }
  // The knee's slide follows its flexion (0 in a rigid trial: the hinge knee, bit for bit).
  spec.state = [&](double t, double* q, double* qd, double* qdd) {
    std::array<double, kNumDofs> a{}, b{}, c{};
    motion.Eval(t, a.data(), b.data(), c.data());
    const KneeTranslation x = KneeApTranslation(realism, a.data(), b.data(), c.data());
    layout.Scatter(a.data(), x.x_m, q);
    layout.Scatter(b.data(), x.v_m_s, qd);
    layout.Scatter(c.data(), x.a_m_s2, qdd);
  };
  // qpos alone (the angles where no IMU samples, the optical reference): the same bits as
  // `state`'s.
  auto position = [&](double t, double* q) {
    std::array<double, kNumDofs> a{};
    motion.Position(t, a.data());
    layout.Scatter(a.data(), KneeApTranslation(realism, a.data(), a.data(), a.data()).x_m, q);
  };
  spec.position = position;
  spec.angle_columns = angle_cols;
  spec.angles = [&](const double* q, double* out) {
    for (std::size_t j = 0; j < 9; ++j) {
      const double v = rfu::RadToDeg(q[static_cast<std::size_t>(qadr[kHipFlexion + j])]);
      out[j] = kHipFlexion + j == kKneeFlexion ? -v : v;  // clinical knee flexion
    }
  };
  const fs::path dir = root / (is_trial ? "trials" : "calibrations") / id;
  const TrialOutput written = WriteTrial(spec, dir, tables);
  std::vector<dataset::Phase> phases;
  for (const auto& p : motion.phases()) phases.push_back({p.label, p.t_start_s, p.t_end_s});
  tables.WritePhases(dir / "phases.csv", phases);
  // The virtual optical reference: what the lab's cameras would have called the angles.
  nlohmann::json omc_record;
  if (realism.omc.enabled && is_trial) {
    OmcTrialSpec os;
    os.model = model.get();
    os.model_file = sc.model;
    os.position = position;  // the same bones as the IMUs'
    os.duration_s = motion.duration_s();
    os.subject_seed = DeriveSeed(sc.seed, "omc/" + subj.id);
    os.trial_seed = DeriveSeed(trial_seed, "omc");
    omc_record = WriteOmcTrial(realism.omc, os, dir, tables).record;
  }
  nlohmann::json& rj = result.record;
  rj = {{"id", id}, {"subject", subj.id}};
  if (is_trial) {
    rj["index"] = ti;
  } else {
    rj["kind"] = rec.kind == WalkingRecording::kCalibrationPre ? "pre" : "post";
  }
  rj["seed"] = trial_seed;
  rj["duration_s"] = motion.duration_s();
  rj["imu_samples"] = written.imu_samples;
  rj["imu_sample_period_s"] = spec.period_s;
  rj["devices"] = written.devices;
  if (per_block) {
    if (is_trial) {
      rj["calibration"] = {{"pre", subj.id + "_cal_pre"}, {"post", subj.id + "_cal_post"}};
    }
    rj["block_start_s"] = rec.block_start_s;
  }
  if (!realism_json.empty()) rj["realism"] = realism_json;
  if (!omc_record.is_null()) rj["omc"] = omc_record;
  return result;
}

// Step 4: the manifest's subjects (with their true mountings) and IMUs.
nlohmann::json SubjectsJson(const std::vector<Subject>& subjects,
                            const std::vector<std::array<Quat, kLimbImus.size()>>& mountings,
                            const std::optional<MotActivity>& activity) {
  auto speed = [&](const Subject& subj) {
    return activity ? OrNull(activity->speed_m_s) : nlohmann::json(subj.speed_m_s);
  };
  auto stride = [&](const Subject& subj) {
    return activity ? OrNull(activity->stride_hz) : nlohmann::json(subj.stride_hz);
  };
  nlohmann::json subj_json = nlohmann::json::array();
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    const Subject& s = subjects[i];
    nlohmann::json mount = nlohmann::json::object();
    for (std::size_t k = 0; k < kLimbImus.size(); ++k) {
      mount[kLimbImus[k]] = {
          {"segment", kImuBodies[k]},
          {"q_SB", QuatJson(mountings[i][k].conjugate())},
          {"misalignment_deg", rfu::RadToDeg(rfu::RotationAngle(s.misalignment[k]))}};
    }
    subj_json.push_back({{"id", s.id},
                         {"sex", s.sex},
                         {"age_years", s.age_years},
                         {"height_m", s.height_m},
                         {"mass_kg", s.mass_kg},
                         // With a motion file the file's (null: it does not say), not the
                         // population's parametric draws, which nothing then uses.
                         {"speed_m_s", speed(s)},
                         {"stride_hz", stride(s)},
                         {"thigh_m", s.thigh_m},
                         {"shank_m", s.shank_m},
                         {"foot_m", s.foot_m},
                         {"mountings", mount}});
  }
  return subj_json;
}

nlohmann::json ImusJson(const Scenario& sc, const mjModel* base) {
  nlohmann::json imus = nlohmann::json::array();
  for (std::size_t k = 0; k < kLimbImus.size(); ++k) {
    // What an experimenter knows of the placement: the segment's lateral (ISB Z) axis in the sensor
    // frame for the nominal mounting (without the subject's misalignment). Estimation uses it to
    // fix axis signs.
    const int sid = RequireId(base, sc.model, mjOBJ_SITE, kImuSites[k]);
    const Quat nominal_BS = SiteQuat(base, sid);
    imus.push_back({{"name", kLimbImus[k]},
                    {"site", kImuSites[k]},
                    {"body", kImuBodies[k]},
                    {"lateral_hint_S", Vec3Json(nominal_BS.conjugate() * Vec3::UnitZ())}});
  }
  return imus;
}

// The motion file as it was read (docs/walking.md, "Your own motion file"): its units and who said
// so, the signs applied, the columns the walking kind used and those it left out.
nlohmann::json MotionFileJson(const WalkingParams& wp, const MotFile& mf,
                              const MotActivity& activity) {
  nlohmann::json used = nlohmann::json::array(), unused = nlohmann::json::array();
  for (std::size_t c = 1; c < mf.columns().size(); ++c) {
    const std::string& name = mf.columns()[c];
    const auto& cols = WalkingMotColumns();
    const bool reads = std::any_of(cols.begin(), cols.end(),
                                   [&](const WalkingMotColumn& m) { return name == m.column; });
    (reads ? used : unused).push_back(name);
  }
  return {{"file", wp.motion_file.filename().string()},
          {"rows", mf.Values(mf.columns().front()).size()},
          // The activity's own figures (the subjects' speed_m_s and stride_hz say the same).
          {"speed_m_s", OrNull(activity.speed_m_s)},
          {"stride_hz", OrNull(activity.stride_hz)},
          {"duration_s", mf.duration_s()},
          {"in_degrees", mf.units().in_degrees},
          {"in_degrees_from", mf.units().from},
          {"signs", wp.motion_signs},
          {"columns_used", used},
          {"columns_not_used", unused},
          {"transition_s", wp.motion_transition_s}};
}

}  // namespace

void GenerateWalkingDataset(const Scenario& sc, const fs::path& out_dir,
                            const GenerateOptions& options) {
  const WalkingSpec& walking = sc.As<WalkingSpec>();
  CheckAttachedImus(sc);
  const MjModelPtr base = LoadModel(sc.model);
  const LimbLayout layout = CheckLimbModel(sc, base.get());
  const std::optional<MotFile> mot = ReadMotionFile(walking.walking);
  std::optional<MotActivity> activity;
  if (mot) activity = MotionActivity(*mot);
  dataset::StagedDir staged(out_dir, options.overwrite);
  const std::unique_ptr<Hdf5Tables> hdf5 = Hdf5Output(staged.path(), options);
  TableOutput& tables = options.tables ? *options.tables : hdf5 ? *hdf5 : CsvFiles();
  const std::vector<Subject> subjects =
      MakePopulation(walking.subjects, walking.walking, DeriveSeed(sc.seed, "population"));
  const MagneticField field(sc.field);
  const bool per_block = walking.walking.calibration == "per_block";
  // Step 2: what is recorded.
  const std::vector<Recording> recordings = PlanRecordings(sc, subjects);
  const int n_recordings = static_cast<int>(recordings.size());
  std::vector<nlohmann::json> recording_json(recordings.size());
  std::vector<std::array<Quat, kLimbImus.size()>> mountings(subjects.size());
  const LimbConstants limb = MakeLimbConstants(sc, base.get());
  const std::vector<std::string> angle_cols = JointAngleColumns();
  const WalkingRun run{sc,
                       subjects,
                       field,
                       base,
                       layout,
                       limb,
                       angle_cols,
                       staged.path(),
                       tables,
                       per_block,
                       UsesWriterThreads(options)};
  std::mutex progress_mutex;
  int done = 0;
  ParallelFor(n_recordings, options.jobs, [&](int k) {
    const Recording& rec = recordings[static_cast<std::size_t>(k)];
    RecordingResult r = SimulateRecording(run, rec);
    recording_json[static_cast<std::size_t>(k)] = std::move(r.record);
    if (r.mounting) mountings[rec.subject] = *r.mounting;
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (options.progress) options.progress(done, n_recordings);
  });

  const nlohmann::json subj_json = SubjectsJson(subjects, mountings, activity);
  const nlohmann::json imus = ImusJson(sc, base.get());
  nlohmann::json manifest =
      ManifestHeader(sc.ToJson(), sc.seed,
                     "trial seed = DeriveSeed(scenario seed, trial id); device seed = "
                     "DeriveSeed(scenario seed, device/<subject>/<imu>); population = "
                     "DeriveSeed(scenario seed, population)");
  manifest["model"] = {
      {"name", "lower_limb"},
      {"file", sc.model.filename().string()},
      {"scaling", "body_pos and site_pos of the compiled model scaled per subject (de Leva 1996)"}};
  manifest["imus"] = imus;
  // Each joint's role (the ISB angles of that joint, dataset::JointPair::role) beside its name.
  manifest["pairs"] = {
      {{"joint", "hip"}, {"role", "hip"}, {"proximal", "pelvis"}, {"distal", "thigh"}},
      {{"joint", "knee"}, {"role", "knee"}, {"proximal", "thigh"}, {"distal", "shank"}},
      {{"joint", "ankle"}, {"role", "ankle"}, {"proximal", "shank"}, {"distal", "foot"}}};
  manifest["subjects"] = subj_json;
  if (mot) manifest["motion_file"] = MotionFileJson(walking.walking, *mot, *activity);
  nlohmann::json trial_json = nlohmann::json::array(), calibration_json = nlohmann::json::array();
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    const bool trial = recordings[k].kind == WalkingRecording::kProtocol ||
                       recordings[k].kind == WalkingRecording::kTrial;
    (trial ? trial_json : calibration_json).push_back(std::move(recording_json[k]));
  }
  manifest["trials"] = trial_json;
  if (per_block) manifest["calibrations"] = calibration_json;
  if (hdf5) hdf5->Finish(&manifest);
  dataset::WriteJsonFile(staged.path() / "manifest.json", manifest);
  staged.Commit();
}

}  // namespace simgen
