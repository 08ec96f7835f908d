#include "simgen/kinds/rig.h"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <map>
#include <mutex>
#include <optional>

#include "dataset/dataset.h"
#include "rfu/euler.h"
#include "rfu/units.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/core/rng.h"
#include "simgen/motion/rig_motion.h"
#include "simgen/motion/rig_protocol.h"
#include "simgen/output/async_tables.h"
#include "simgen/output/hdf5_tables.h"
#include "simgen/output/trial_writer.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

JointPath JointsBetween(const mjModel* m, int proximal_body, int distal_body) {
  JointPath p;
  for (int b = distal_body; b >= 0; b = b == 0 ? -1 : m->body_parentid[b]) {
    if (b == proximal_body) {
      p.connected = true;
      break;
    }
    for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      p.joints.push_back(j);
      const int t = m->jnt_type[j];
      p.dofs += t == mjJNT_FREE ? 6 : t == mjJNT_BALL ? 3 : 1;
    }
  }
  p.hinge = p.connected && p.joints.size() == 1 && m->jnt_type[p.joints.front()] == mjJNT_HINGE;
  return p;
}

MjModelPtr LoadRigModel(const Scenario& sc) {
  const RigSpec& rig = sc.As<RigSpec>();
  if (!rig.model_xml.empty()) return LoadModelFromXml(rig.model_xml, rig.bvh_file.string());
  return LoadModel(sc.model);
}

RigMotion MakeRigMotion(const Scenario& sc, const mjModel* m) {
  const RigSpec& rig = sc.As<RigSpec>();
  if (rig.motion_table) {
    return RigMotion(
        *rig.motion_table, m,
        rig.model_xml.empty() ? sc.model.filename().string() : rig.bvh_file.filename().string());
  }
  return RigMotion(rig.motion_file, m, sc.model);
}

namespace {

const char* JointTypeName(int t) {
  return t == mjJNT_FREE ? "free" : t == mjJNT_BALL ? "ball" : t == mjJNT_SLIDE ? "slide" : "hinge";
}

Quat BodyQuat(const mjData* d, int body) {
  return Quat(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2],
              d->xquat[4 * body + 3]);
}

std::string RigImuSite(const Scenario& sc, const std::string& imu) {
  const RigSpec& rig = sc.As<RigSpec>();
  for (const RigImu& i : rig.imus) {
    if (i.name == imu) return i.site;
  }
  return imu;
}

struct PairBodies {
  int proximal, distal;
};

// What an experimenter knows of a static calibration pose (the rig's "static_pre" phase): each
// IMU's segment orientation in W at the phase's middle (the pose the subject is asked to hold; the
// motion holds it), and for the base IMU (the first pair's proximal one) the sensor axis nearest to
// its segment's most horizontal axis, the prior that OpenSense-style alignment needs to fix the
// heading (estimate/estimate.h, Alignment::kStaticPose).
// `phases` are the trial's; `state` its nominal motion (a protocol's without realism).
std::optional<nlohmann::json> StaticPose(
    const Scenario& sc, const mjModel* m, const std::vector<dataset::Phase>& phases,
    const std::function<void(double, double*, double*, double*)>& state) {
  const RigSpec& rig = sc.As<RigSpec>();
  // The static posture before the motion, else the one after it (calibration.where: after).
  auto phase = std::find_if(phases.begin(), phases.end(), [](const dataset::Phase& p) {
    return p.label == dataset::kPhaseStaticPre;
  });
  if (phase == phases.end()) {
    phase = std::find_if(phases.begin(), phases.end(), [](const dataset::Phase& p) {
      return p.label == dataset::kPhaseStaticPost;
    });
  }
  if (phase == phases.end() || rig.pairs.empty()) return std::nullopt;
  const MjModelPtr kin = KinematicsOnlyModel(m);
  const MjDataPtr data(mj_makeData(kin.get()));
  std::vector<double> q(static_cast<std::size_t>(m->nq)), qd(static_cast<std::size_t>(m->nv)),
      qdd(qd.size());
  state(0.5 * (phase->t_start_s + phase->t_end_s), q.data(), qd.data(), qdd.data());
  for (int i = 0; i < m->nq; ++i) data->qpos[i] = q[static_cast<std::size_t>(i)];
  mj_kinematics(kin.get(), data.get());
  nlohmann::json q_WB = nlohmann::json::object();
  for (const RigImu& imu : rig.imus) {
    const int sid = mj_name2id(m, mjOBJ_SITE, imu.site.c_str());
    q_WB[imu.name] = QuatJson(BodyQuat(data.get(), m->site_bodyid[sid]));
  }
  const std::string base = rig.pairs.front().proximal;
  const int sid = mj_name2id(m, mjOBJ_SITE, RigImuSite(sc, base).c_str());
  const Quat q_WBb = BodyQuat(data.get(), m->site_bodyid[sid]);
  const Quat q_SB(SiteQuat(m, sid).conjugate());
  // The base segment's most horizontal axis (X before Y before Z on ties), and the sensor axis
  // nearest to it.
  Vec3 axis_B = Vec3::UnitX();
  for (int k = 1; k < 3; ++k) {
    if (std::abs((q_WBb * Vec3::Unit(k)).z()) < std::abs((q_WBb * axis_B).z()) - 1e-9)
      axis_B = Vec3::Unit(k);
  }
  const Vec3 in_S = q_SB * axis_B;
  Eigen::Index k = 0;
  in_S.cwiseAbs().maxCoeff(&k);
  const Vec3 axis_S = (in_S[k] > 0 ? 1.0 : -1.0) * Vec3::Unit(k);
  return nlohmann::json{
      {"phase", phase->label},
      {"t_s", 0.5 * (phase->t_start_s + phase->t_end_s)},
      {"q_WB", q_WB},
      {"base_imu", base},
      {"heading_axis_B", Vec3Json(axis_B)},
      {"heading_axis_S", Vec3Json(axis_S)},
      {"note",
       "q_WB: each IMU's segment in W during the phase; heading_axis_S: the base IMU's "
       "sensor axis nearest to its segment's heading_axis_B (placement knowledge)"}};
}

}  // namespace

void GenerateRigDataset(const Scenario& sc, const fs::path& out_dir,
                        const GenerateOptions& options) {
  const RigSpec& rig = sc.As<RigSpec>();
  const MjModelPtr model = LoadRigModel(sc);
  const mjModel* m = model.get();
  const RigMotion motion = MakeRigMotion(sc, m);
  std::map<std::string, int> body_of;
  nlohmann::json imus = nlohmann::json::array(), mountings = nlohmann::json::object();
  for (const RigImu& imu : rig.imus) {
    const int sid = RequireId(m, sc.model, mjOBJ_SITE, imu.site);
    const int body = m->site_bodyid[sid];
    body_of[imu.name] = body;
    const char* body_name = mj_id2name(m, mjOBJ_BODY, body);
    const std::string segment = body_name ? body_name : fmt::format("body{}", body);
    imus.push_back({{"name", imu.name}, {"site", imu.site}, {"body", segment}});
    // The site's pose in its body is the true mounting: q_BS = site_quat (w, x, y, z).
    const Quat q_BS = SiteQuat(m, sid);
    mountings[imu.name] = {
        {"segment", segment},
        {"q_SB", QuatJson(q_BS.conjugate())},
        {"p_BS_B_m",
         Vec3Json(Vec3(m->site_pos[3 * sid], m->site_pos[3 * sid + 1], m->site_pos[3 * sid + 2]))}};
  }
  std::vector<PairBodies> bodies;
  std::vector<std::vector<int>> chains;  // the joints between each pair's bodies
  std::vector<std::string> angle_cols;
  nlohmann::json pairs = nlohmann::json::array();
  for (const RigPair& p : rig.pairs) {
    const PairBodies pb{body_of.at(p.proximal), body_of.at(p.distal)};
    bodies.push_back(pb);
    const JointPath path = JointsBetween(m, pb.proximal, pb.distal);
    chains.push_back(path.joints);
    nlohmann::json joints = nlohmann::json::array();
    for (const int j : path.joints) {
      const char* n = mj_id2name(m, mjOBJ_JOINT, j);
      joints.push_back({{"name", n ? n : ""}, {"type", JointTypeName(m->jnt_type[j])}});
    }
    pairs.push_back({{"joint", p.joint},
                     {"proximal", p.proximal},
                     {"distal", p.distal},
                     {"sequence", p.sequence.Name()},
                     {"axis_names", p.axis_names},
                     {"signs", p.signs},
                     {"hinge", p.hinge.value_or(path.hinge)},
                     {"hinge_from", p.hinge ? "scenario" : "model"},
                     {"chain", path.connected ? "proximal_is_ancestor" : "not_a_chain"},
                     {"joints_between", joints},
                     {"dofs_between", path.dofs}});
    for (const auto& a : p.axis_names) angle_cols.push_back(fmt::format("{}_{}_deg", p.joint, a));
  }
  // The calibration protocol around the motion (simgen/motion/rig_protocol.h), or the motion alone.
  const bool protocol = rig.calibration.standard();
  std::vector<int> imu_bodies;
  for (const auto& [name, body] : body_of) imu_bodies.push_back(body);
  const RigProtocolJoints protocol_joints =
      ResolveProtocolJoints(rig.calibration, m, chains, imu_bodies);
  const RigProtocol nominal(rig.calibration, protocol_joints, RealismParams{}, 0, m, motion,
                            sc.duration_s);
  std::vector<dataset::Phase> phases;  // the trial's (user phases after the protocol's)
  if (protocol) phases = nominal.phases();
  const double offset_s = protocol ? nominal.motion_start_s() : 0.0;
  for (const auto& p : rig.phases)
    phases.push_back({p.label, p.t_start_s + offset_s, p.t_end_s + offset_s});
  if (protocol) {
    std::stable_sort(phases.begin(), phases.end(),
                     [](const auto& a, const auto& b) { return a.t_start_s < b.t_start_s; });
  }
  std::vector<std::string> score_phases = rig.score_phases;
  if (protocol && score_phases.empty()) score_phases = {dataset::kPhaseMotion};
  dataset::StagedDir staged(out_dir, options.overwrite);
  const std::unique_ptr<Hdf5Tables> hdf5 = Hdf5Output(staged.path(), options);
  TableOutput& tables = options.tables ? *options.tables : hdf5 ? *hdf5 : CsvFiles();
  const MagneticField field(sc.field);
  std::vector<nlohmann::json> trial_json(static_cast<std::size_t>(sc.trials));
  std::mutex progress_mutex;
  int done = 0;
  ParallelFor(sc.trials, options.jobs, [&](int k) {
    const std::string id = fmt::format("trial{:02d}", k + 1);
    const std::uint64_t trial_seed = DeriveSeed(sc.seed, id);
    TrialSpec spec = ScenarioTrialSpec(sc, m, field);
    for (const RigImu& ri : rig.imus) {
      spec.imus.push_back(ScenarioTrialImu(sc, ri.name, ri.site,
                                           DeriveSeed(sc.seed, "device/" + ri.name),
                                           DeriveSeed(trial_seed, "imu/" + ri.name)));
    }
    nlohmann::json realism_json = nlohmann::json::object();
    ApplyTrialVariation(sc.realism, trial_seed, spec, realism_json);
    std::optional<RigProtocol> trial_protocol;
    if (protocol) {
      trial_protocol.emplace(rig.calibration, protocol_joints, sc.realism,
                             DeriveSeed(trial_seed, "calibration"), m, motion, sc.duration_s);
      spec.duration_s = trial_protocol->duration_s();
      spec.state = [&](double t, double* q, double* qd, double* qdd) {
        trial_protocol->Eval(t, q, qd, qdd);
      };
    } else {
      spec.state = [&](double t, double* q, double* qd, double* qdd) {
        motion.Eval(t, q, qd, qdd);
      };
    }
    // Truth angles from the body frames at the nominal instants (forward kinematics of its own).
    const MjModelPtr kin = KinematicsOnlyModel(m);
    const MjDataPtr data(mj_makeData(kin.get()));
    spec.angle_columns = angle_cols;
    spec.angles = [&](const double* q, double* out) {
      mjData* d = data.get();
      for (int i = 0; i < kin->nq; ++i) d->qpos[i] = q[i];
      mj_kinematics(kin.get(), d);
      std::size_t c = 0;
      for (std::size_t i = 0; i < rig.pairs.size(); ++i) {
        const RigPair& p = rig.pairs[i];
        const Quat q_BpBd =
            BodyQuat(d, bodies[i].proximal).conjugate() * BodyQuat(d, bodies[i].distal);
        const rfu::Cardan a = rfu::CardanDecompose(p.sequence, q_BpBd);
        out[c++] = p.signs[0] * rfu::RadToDeg(a.a1_rad);
        out[c++] = p.signs[1] * rfu::RadToDeg(a.a2_rad);
        out[c++] = p.signs[2] * rfu::RadToDeg(a.a3_rad);
      }
    };
    const fs::path dir = staged.path() / "trials" / id;
    std::optional<AsyncTables> async;  // the tables written beside the simulation
    if (UsesWriterThreads(options)) async.emplace(tables);
    const TrialOutput written =
        WriteTrial(spec, dir, async ? static_cast<TableOutput&>(*async) : tables);
    tables.WritePhases(dir / "phases.csv", phases);
    trial_json[static_cast<std::size_t>(k)] = {{"id", id},
                                               {"subject", "rig"},
                                               {"index", k},
                                               {"seed", trial_seed},
                                               {"duration_s", spec.duration_s},
                                               {"imu_samples", written.imu_samples},
                                               {"imu_sample_period_s", spec.period_s},
                                               {"devices", written.devices}};
    if (!realism_json.empty()) trial_json[static_cast<std::size_t>(k)]["realism"] = realism_json;
    const std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (options.progress) options.progress(done, sc.trials);
  });
  nlohmann::json manifest =
      ManifestHeader(sc.ToJson(), sc.seed,
                     "trial seed = DeriveSeed(scenario seed, trial id); device seed = "
                     "DeriveSeed(scenario seed, device/<imu>); streams = DeriveSeed(trial "
                     "seed, stream name)");
  if (!rig.model_xml.empty()) {
    // The model built from the BVH goes with the data.
    dataset::WriteTextFile(staged.path() / "model.xml", rig.model_xml);
    manifest["model"] = {{"name", rig.bvh_file.stem().string()},
                         {"file", "model.xml"},
                         {"kind", "rig"},
                         {"built_from", rig.bvh_file.filename().string()}};
  } else {
    manifest["model"] = {{"name", sc.model.stem().string()},
                         {"file", sc.model.filename().string()},
                         {"kind", "rig"}};
  }
  manifest["imus"] = imus;
  manifest["pairs"] = pairs;
  manifest["score_phases"] = score_phases;
  if (protocol) {
    const auto moves = [&](const std::vector<RigProtocolJoints::Move>& list) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& mv : list) {
        const char* name = mj_id2name(m, mjOBJ_JOINT, mv.joint);  // null: an unnamed <freejoint/>
        out.push_back({{"joint", name ? std::string(name) : fmt::format("joint{}", mv.joint)},
                       {"type", JointTypeName(m->jnt_type[mv.joint])},
                       {"peak_deg", rfu::RadToDeg(mv.peak_rad)}});
      }
      return out;
    };
    manifest["calibration"] = {
        {"protocol", rig.calibration.protocol},
        {"motion_start_s", nominal.motion_start_s()},
        {"functional", moves(protocol_joints.functional)},
        {"together", moves(protocol_joints.together)},
        {"note",
         "phases.csv holds the protocol's phases; the motion's own phases are shifted by "
         "motion_start_s; a ball or free joint's peak_deg is its circumduction's amplitude"}};
  }
  const auto nominal_state = [&](double t, double* q, double* qd, double* qdd) {
    if (protocol)
      nominal.Eval(t, q, qd, qdd);
    else
      motion.Eval(t, q, qd, qdd);
  };
  if (const auto pose = StaticPose(sc, m, phases, nominal_state)) manifest["static_pose"] = *pose;
  manifest["subjects"] = nlohmann::json::array({{{"id", "rig"}, {"mountings", mountings}}});
  manifest["trials"] = trial_json;
  if (hdf5) hdf5->Finish(&manifest);
  dataset::WriteJsonFile(staged.path() / "manifest.json", manifest);
  staged.Commit();
}

}  // namespace simgen
