#include "eval/estimate.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>

#include "dataset/dataset.h"
#include "eval/score.h"
#include "rfu/alignment.h"
#include "rfu/euler.h"
#include "rfu/joint_axis.h"
#include "rfu/magnetometer_free_filter.h"
#include "rfu/parallel.h"
#include "rfu/units.h"
#include "rfulab/version.h"

namespace eval {
namespace fs = std::filesystem;
using nlohmann::json;
using rfu::Quat;
using rfu::Vec3;

namespace {

struct Pair {
  std::string name;  // hip, knee, ankle (walking), the gimbal's joint, or a rig's joint
  std::string proximal, distal;
  std::optional<Vec3> hint1,
      hint2;  // joint-axis sign hints in each sensor (from the manifest, if it has them)
  bool joint_angles = false;
  rfu::Joint joint = rfu::Joint::kKnee;
  // A rig's joint (the manifest gives its sequence): angles decomposed in `sequence`, times
  // `signs`.
  std::optional<rfu::CardanSequence> sequence;
  std::array<std::string, 3> axis_names = {"flexion", "adduction", "rotation"};
  std::array<double, 3> signs = {1.0, 1.0, 1.0};
  bool hinge =
      true;  // false: the methods that rest on a hinge constraint are not run (status not_hinge)
};

bool IsRig(const dataset::Manifest& m) { return m.model.kind == dataset::ModelKind::kRig; }

// Methods whose correction rests on the hinge-joint axis (rfu/rfu_methods.h): joint_axis, heading,
// yi2021.
bool NeedsHinge(const std::string& method) {
  return method == "joint_axis" || method == "heading" || method == "yi2021";
}

json VecJson(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
json QuatJson(const Quat& q) {
  const auto w = rfu::QuatToWxyz(rfu::Canonical(q));
  return {w[0], w[1], w[2], w[3]};
}

std::vector<Pair> PairsOf(const dataset::Manifest& m) {
  std::vector<Pair> out;
  if (!m.pairs.empty()) {
    std::map<std::string, Vec3> hint;
    for (const auto& imu : m.imus) {
      if (imu.lateral_hint_S) hint[imu.name] = *imu.lateral_hint_S;
    }
    for (const dataset::JointPair& p : m.pairs) {
      Pair q;
      q.name = p.joint;
      q.proximal = p.proximal;
      q.distal = p.distal;
      if (hint.count(q.proximal)) q.hint1 = hint[q.proximal];
      if (hint.count(q.distal)) q.hint2 = hint[q.distal];
      q.joint_angles = true;
      q.axis_names = p.axis_names;
      if (p.sequence) {
        q.sequence = p.sequence;
        q.signs = p.signs;
        q.hinge = p.hinge;
      } else {
        q.joint = q.name == "hip"    ? rfu::Joint::kHip
                  : q.name == "knee" ? rfu::Joint::kKnee
                                     : rfu::Joint::kAnkle;
      }
      out.push_back(q);
    }
  } else if (m.gimbal) {
    const dataset::GimbalInfo& g = *m.gimbal;
    Pair q;
    q.name = g.joint;
    q.proximal = g.proximal_imu;
    q.distal = g.distal_imu;
    q.hint2 = g.j2_S3;
    q.hint1 = g.q_S3S2_null.conjugate() * *q.hint2;
    out.push_back(q);
  } else {
    throw dataset::FormatError(
        fmt::format("{}: field 'pairs': missing (no joint pairs to estimate)", m.file().string()));
  }
  return out;
}

std::vector<std::size_t> InPhase(const std::vector<double>& t,
                                 const std::vector<dataset::Phase>& phases,
                                 const std::string& label) {
  std::vector<std::size_t> out;
  for (const auto& p : phases) {
    if (p.label != label) continue;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= p.t_start_s && t[i] <= p.t_end_s) out.push_back(i);
    }
  }
  return out;
}

// OpenSense-style alignment (Alignment::kStaticPose): q_SB = q_ES(static)* q_EW q_WB(known pose),
// with one heading q_EW about the vertical for every IMU, from the base IMU: its heading axis seen
// in E (through its orientation estimate) against its segment's heading axis in W (through the
// known pose).
void StaticPoseAlignment(const dataset::Manifest& m, const dataset::TrialData& trial,
                         const std::map<std::string, std::vector<Quat>>& q_ES,
                         const std::map<std::string, Quat>& true_q_SB,
                         std::map<std::string, Quat>* q_SB, json* summary) {
  const dataset::StaticPose& sp = *m.static_pose;
  const std::string& label = sp.phase;
  std::map<std::string, Quat> mean;
  for (const auto& imu : m.ImuNames()) {
    const auto& t = trial.imu.at(imu).imu.t_s;
    std::vector<Quat> in;
    for (const std::size_t i : InPhase(t, trial.phases, label)) in.push_back(q_ES.at(imu)[i]);
    if (in.empty()) {
      throw dataset::FormatError(
          fmt::format("{}: no samples of IMU '{}' in the static_pose phase '{}'",
                      (trial.info.dir / "phases.csv").string(), imu, label));
    }
    mean[imu] = MarkleyMean(in);
  }
  const std::string& base = sp.base_imu;
  const Vec3 h_E = mean.at(base) * sp.heading_axis_S;
  const Vec3 h_W = sp.q_WB.at(base) * sp.heading_axis_B;
  const double psi = std::atan2(h_E.y(), h_E.x()) - std::atan2(h_W.y(), h_W.x());
  const Quat q_EW(Eigen::AngleAxisd(psi, Vec3::UnitZ()));
  for (const auto& imu : m.ImuNames()) {
    const Quat q = (mean.at(imu).conjugate() * q_EW * sp.q_WB.at(imu)).normalized();
    (*q_SB)[imu] = q;
    json aj = {{"q_SB", QuatJson(q)},
               {"method", "static pose (" + label + "), heading from " + base},
               {"ok", true},
               {"heading_deg", rfu::RadToDeg(psi)}};
    if (true_q_SB.count(imu))
      aj["error_deg"] = rfu::RadToDeg(rfu::AngleBetween(q, true_q_SB.at(imu)));
    (*summary)["alignments"][imu] = aj;
  }
}

json EstimateTrial(const dataset::Manifest& m, const dataset::TrialInfo& info, const fs::path& dir,
                   const EstimateOptions& o, const std::vector<Pair>& pairs) {
  const dataset::TrialData trial = dataset::ReadTrial(m, info);
  fs::create_directories(dir);
  std::map<std::string, std::vector<Quat>> q_ES;
  for (const auto& imu : m.ImuNames()) {
    q_ES[imu] = EstimateOrientation(trial, imu, o.filter);
    dataset::CsvWriter w(dir / ("orientation_" + imu + ".csv"),
                         {"t_s", "q_ES_qw", "q_ES_qx", "q_ES_qy", "q_ES_qz"});
    const auto& t = trial.imu.at(imu).imu.t_s;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const auto c = rfu::QuatToWxyz(rfu::Canonical(q_ES[imu][i]));
      w.Row({t[i], c[0], c[1], c[2], c[3]});
    }
    w.Close();
  }
  // Subject's true mountings (simulation) to report alignment errors.
  std::map<std::string, Quat> true_q_SB;
  if (const dataset::Subject* subject = m.SubjectOf(info)) {
    for (const auto& [imu, mount] : subject->mountings) true_q_SB[imu] = mount.q_SB;
  }
  json summary = {{"trial", info.id},
                  {"filter", o.filter.name},
                  {"pairs", json::object()},
                  {"alignments", json::object()}};
  std::map<std::string, Quat> q_SB;
  const bool walking = std::any_of(trial.phases.begin(), trial.phases.end(),
                                   [](const auto& p) { return p.label == dataset::kPhaseWalking; });
  const bool any_angles =
      std::any_of(pairs.begin(), pairs.end(), [](const Pair& p) { return p.joint_angles; });
  if (o.alignment == Alignment::kTruth && any_angles) {
    // The manifest's true mountings: joint-angle errors are then the filter's and the correction's
    // alone.
    for (const auto& imu : m.ImuNames()) {
      if (!true_q_SB.count(imu)) {
        throw dataset::FormatError(
            fmt::format("{}: trial '{}': no true mounting of IMU '{}' (subjects[].mountings): "
                        "--alignment truth needs a simulated dataset",
                        (m.dir / "manifest.json").string(), info.id, imu));
      }
      q_SB[imu] = true_q_SB[imu];
      summary["alignments"][imu] = {
          {"q_SB", QuatJson(q_SB[imu])}, {"method", "truth"}, {"ok", true}, {"error_deg", 0.0}};
    }
  } else if (o.alignment == Alignment::kStaticPose && any_angles) {
    StaticPoseAlignment(m, trial, q_ES, true_q_SB, &q_SB, &summary);
  } else if (walking) {
    // Functional calibration (Palermo 2014): static_pre for Y, functional_pre for Z.
    std::map<std::string, Vec3> lateral;
    for (const auto& p : pairs) {
      if (p.hint1) lateral.emplace(p.proximal, *p.hint1);
      if (p.hint2) lateral.emplace(p.distal, *p.hint2);
    }
    for (const auto& imu : m.ImuNames()) {
      const auto& s = trial.imu.at(imu).imu;
      std::vector<Vec3> acc, gyr;
      for (const std::size_t i : InPhase(s.t_s, trial.phases, dataset::kPhaseStaticPre))
        acc.push_back(s.acc[i]);
      for (const std::size_t i : InPhase(s.t_s, trial.phases, dataset::kPhaseFunctionalPre))
        gyr.push_back(s.gyr[i]);
      const Vec3 hint = lateral.count(imu) ? lateral[imu] : Vec3::UnitZ();
      rfu::AlignmentResult a = rfu::AlignSegment(acc, gyr, hint);
      std::string how = "functional calibration";
      if (a.status == rfu::AlignmentStatus::kNoMotion || a.axis_share < 0.5) {
        // A segment the functional movement does not rotate (the pelvis): Z from the placement
        // hint.
        a = rfu::AlignSegment(acc, {hint}, hint, 0.0);
        how = "static posture + placement hint";
      }
      q_SB[imu] = a.q_SB;
      json aj = {{"q_SB", QuatJson(a.q_SB)},
                 {"method", how},
                 {"ok", a.status == rfu::AlignmentStatus::kOk},
                 {"axis_share", a.axis_share}};
      if (true_q_SB.count(imu))
        aj["error_deg"] = rfu::RadToDeg(rfu::AngleBetween(a.q_SB, true_q_SB[imu]));
      summary["alignments"][imu] = aj;
    }
  }
  for (const auto& p : pairs) {
    const auto& s1 = trial.imu.at(p.proximal).imu;
    const auto& s2 = trial.imu.at(p.distal).imu;
    if (s1.t_s != s2.t_s) {
      throw dataset::FormatError(fmt::format("{}: {} and {} are not sampled at the same times",
                                             info.dir.string(), p.proximal, p.distal));
    }
    std::vector<std::size_t> moving = walking
                                          ? InPhase(s1.t_s, trial.phases, dataset::kPhaseWalking)
                                          : std::vector<std::size_t>{};
    if (moving.empty()) {
      for (std::size_t i = 0; i < s1.size(); ++i) moving.push_back(i);
    }
    std::vector<Vec3> g1, g2;
    for (const std::size_t i : moving) {
      g1.push_back(s1.gyr[i]);
      g2.push_back(s2.gyr[i]);
    }
    const rfu::JointAxisResult axis = rfu::IdentifyJointAxis(g1, g2, {}, p.hint1, p.hint2);
    rfu::PairData d;
    d.t_s = s1.t_s;
    d.q_E1S1 = q_ES.at(p.proximal);
    d.q_E2S2 = q_ES.at(p.distal);
    d.gyr1 = s1.gyr, d.gyr2 = s2.gyr, d.acc1 = s1.acc, d.acc2 = s2.acc, d.mag1_uT = s1.mag_uT,
    d.mag2_uT = s2.mag_uT;
    d.j1_S1 = axis.j1_S1;
    d.j2_S2 = axis.j2_S2;
    for (const auto& ph : trial.phases) {
      if (dataset::IsHipAbductionPhase(ph.label)) d.together.push_back({ph.t_start_s, ph.t_end_s});
    }
    json pj = {{"proximal", p.proximal},
               {"distal", p.distal},
               {"joint_axis",
                {{"j1_S1", VecJson(axis.j1_S1)},
                 {"j2_S2", VecJson(axis.j2_S2)},
                 {"ok", axis.status == rfu::JointAxisStatus::kOk},
                 {"relative_residual", axis.relative_residual},
                 {"samples", axis.samples_used}}},
               {"methods", json::object()}};
    const char* kStatus[] = {"ok", "no_calibration", "one_calibration", "degenerate",
                             "no_magnetometer"};
    for (const auto& method : o.methods) {
      if (!p.hinge && NeedsHinge(method)) {
        // No file: a hinge constraint on a joint that is not a hinge would be a silent wrong
        // answer.
        pj["methods"][method] = {{"status", "not_hinge"}};
        continue;
      }
      const rfu::RfuResult r = rfu::EstimateCorrection(method, d, o.rfu);
      std::vector<std::string> cols = {"t_s", "q_E1E2_qw", "q_E1E2_qx", "q_E1E2_qy", "q_E1E2_qz"};
      const bool angles = p.joint_angles && q_SB.count(p.proximal) && q_SB.count(p.distal);
      if (angles) {
        for (const auto& a : p.axis_names) cols.push_back(fmt::format("{}_{}_deg", p.name, a));
      }
      if (!r.weight.empty()) cols.push_back("fusion_weight");
      dataset::CsvWriter w(dir / (p.name + "_" + method + ".csv"), cols);
      std::vector<double> row(cols.size());
      for (std::size_t i = 0; i < d.t_s.size(); ++i) {
        const auto c = rfu::QuatToWxyz(rfu::Canonical(r.q_E1E2[i]));
        std::size_t k = 0;
        row[k++] = d.t_s[i];
        for (const double v : c) row[k++] = v;
        if (angles && p.sequence) {
          const Quat q_BpBd = (d.q_E1S1[i] * q_SB[p.proximal]).conjugate() * r.q_E1E2[i] *
                              (d.q_E2S2[i] * q_SB[p.distal]);
          const rfu::Cardan a = rfu::CardanDecompose(*p.sequence, q_BpBd.normalized());
          row[k++] = p.signs[0] * rfu::RadToDeg(a.a1_rad);
          row[k++] = p.signs[1] * rfu::RadToDeg(a.a2_rad);
          row[k++] = p.signs[2] * rfu::RadToDeg(a.a3_rad);
        } else if (angles) {
          const rfu::JointAngles ja = rfu::JointAnglesFromEstimates(
              p.joint, d.q_E1S1[i], q_SB[p.proximal], r.q_E1E2[i], d.q_E2S2[i], q_SB[p.distal]);
          row[k++] = rfu::RadToDeg(ja.flexion_rad);
          row[k++] = rfu::RadToDeg(ja.adduction_rad);
          row[k++] = rfu::RadToDeg(ja.rotation_rad);
        }
        if (!r.weight.empty()) row[k++] = r.weight[i];
        w.Row(row);
      }
      w.Close();
      pj["methods"][method] = {{"status", kStatus[static_cast<int>(r.status)]}};
    }
    summary["pairs"][p.name] = pj;
  }
  dataset::WriteJsonFile(dir / "summary.json", summary);
  return {{"id", info.id}, {"dir", info.id}};
}

}  // namespace

const char* ToString(Alignment a) {
  switch (a) {
    case Alignment::kAuto:
      return "auto";
    case Alignment::kTruth:
      return "truth";
    case Alignment::kFunctional:
      return "functional";
    case Alignment::kStaticPose:
      return "static_pose";
  }
  return "unknown";
}

Alignment AlignmentFromName(const std::string& name) {
  for (const Alignment a :
       {Alignment::kAuto, Alignment::kTruth, Alignment::kFunctional, Alignment::kStaticPose}) {
    if (name == ToString(a)) return a;
  }
  throw std::invalid_argument(
      fmt::format("--alignment: value '{}': must be auto, truth, functional or static_pose", name));
}

void RunEstimate(const fs::path& dataset_dir, const fs::path& out_dir,
                 const EstimateOptions& options) {
  // 6D orientations: the RFU methods must not read the field either.
  EstimateOptions o = options;
  o.rfu.use_magnetometer = !rfu::IsMagnetometerFree(o.filter.name);
  for (const auto& m : o.methods) {
    const auto names = rfu::RfuMethodNames();
    if (std::find(names.begin(), names.end(), m) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument(
          fmt::format("--methods: unknown method '{}' (known: {})", m, known));
    }
  }
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  const std::vector<Pair> pairs = PairsOf(m);
  if (o.alignment == Alignment::kAuto) {
    // Rigs: their true mountings (a rig has no calibration protocol); everything else: as before
    // (the walking protocol's functional calibration where it has one).
    o.alignment = IsRig(m) ? Alignment::kTruth : Alignment::kFunctional;
  }
  if (o.alignment == Alignment::kStaticPose) {
    if (!m.static_pose) {
      throw std::invalid_argument(
          fmt::format("--alignment static_pose: {} has no usable static_pose block (phase, "
                      "q_WB per IMU, base_imu, heading_axis_B, heading_axis_S; a rig with a "
                      "static_pre phase writes one)",
                      (dataset_dir / "manifest.json").string()));
    }
    for (const auto& imu : m.ImuNames()) {
      if (!m.static_pose->q_WB.count(imu)) {
        throw std::invalid_argument(
            fmt::format("--alignment static_pose: {}: field 'static_pose.q_WB': no pose of IMU "
                        "'{}'",
                        (dataset_dir / "manifest.json").string(), imu));
      }
    }
  }
  if (o.alignment == Alignment::kFunctional && IsRig(m)) {
    throw std::invalid_argument(
        fmt::format("--alignment functional: {} is a rig dataset without the walking "
                    "protocol's calibration phases (use --alignment truth)",
                    dataset_dir.string()));
  }
  dataset::StagedDir staged(out_dir, o.overwrite);
  std::vector<json> trials(m.trials.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  rfu::ParallelFor(static_cast<int>(m.trials.size()), o.jobs, [&](int k) {
    const auto& info = m.trials[static_cast<std::size_t>(k)];
    trials[static_cast<std::size_t>(k)] = EstimateTrial(m, info, staged.path() / info.id, o, pairs);
    const int d = ++done;
    if (o.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress(d, static_cast<int>(m.trials.size()));
    }
  });
  json pj = json::array();
  for (const auto& p : pairs) {
    json e = {{"joint", p.name}, {"proximal", p.proximal}, {"distal", p.distal}};
    if (p.sequence) {
      e["axis_names"] = p.axis_names;
      json skipped = json::object();
      for (const auto& method : o.methods) {
        if (!p.hinge && NeedsHinge(method)) skipped[method] = "not_hinge";
      }
      e["skipped"] = skipped;
    }
    pj.push_back(e);
  }
  const json manifest = {{"format", "rfulab-estimates"},
                         {"format_version", 1},
                         {"complete", true},
                         {"software", {{"name", "rfulab"}, {"version", rfulab::kVersion}}},
                         {"dataset", fs::absolute(dataset_dir).lexically_normal().string()},
                         {"filter", o.filter.name},
                         {"alignment", ToString(o.alignment)},
                         {"methods", o.methods},
                         {"pairs", pj},
                         {"trials", trials}};
  dataset::WriteJsonFile(staged.path() / "manifest.json", manifest);
  staged.Commit();
}

}  // namespace eval
