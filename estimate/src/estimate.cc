#include "estimate/estimate.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "dataset/dataset.h"
#include "dataset/hdf5.h"
#include "dataset/json_values.h"
#include "dataset/table_store.h"
#include "estimates_write.h"
#include "eval/block_calibration.h"
#include "eval/estimates_files.h"
#include "eval/score.h"
#include "rfu/alignment.h"
#include "rfu/euler.h"
#include "rfu/joint_axis.h"
#include "rfu/joint_center.h"
#include "rfu/magnetometer_free_filter.h"
#include "rfu/parallel.h"
#include "rfu/units.h"
#include "rfulab/version.h"

namespace eval {
namespace fs = std::filesystem;
using dataset::QuatJson;
using dataset::Vec3Json;
using nlohmann::json;
using rfu::Quat;
using rfu::Vec3;

namespace {

// A pair as the estimation uses it: the dataset's pair, and what the estimation adds to it.
struct Pair {
  dataset::JointPair pair;  // joint (its name), role, proximal, distal, sequence, axis_names, ...
  std::optional<Vec3> hint1,
      hint2;  // joint-axis sign hints in each sensor (from the manifest, if it has them)
  bool joint_angles = false;
  // The joint axis may use the accelerometer residual (EstimateOptions::joint_axis): a hinge (the
  // knee, the gimbal's j2, a rig's hinge). Not the hip (a ball joint) or the ankle (two axes),
  // where a1_J.j1 = a2_J.j2 does not hold (docs/rfu.md): Seel's gyroscope fit of the dominant axis.
  bool axis_acc = true;
  // The design's axes in each sensor, where the dataset declares them (the gimbal).
  std::optional<Vec3> known1, known2;
  const std::string& name() const { return pair.joint; }
};

bool IsRig(const dataset::Manifest& m) { return m.model.kind == dataset::ModelKind::kRig; }

// Methods whose correction rests on the hinge-joint axis (the registry's
// rfu::RfuMethodInfo::needs_hinge: joint_axis, heading, yi2021, yi2021_jc).
bool NeedsHinge(const std::string& method) { return rfu::FindRfuMethod(method).needs_hinge; }

std::vector<Pair> PairsOf(const dataset::Manifest& m) {
  std::vector<Pair> out;
  if (!m.pairs.empty()) {
    std::map<std::string, Vec3> hint;
    for (const auto& imu : m.imus) {
      if (imu.lateral_hint_S) hint[imu.name] = *imu.lateral_hint_S;
    }
    for (const dataset::JointPair& p : m.pairs) {
      Pair q;
      q.pair = p;
      if (hint.count(p.proximal)) q.hint1 = hint[p.proximal];
      if (hint.count(p.distal)) q.hint2 = hint[p.distal];
      q.joint_angles = true;
      // A rig's joint: a hinge by its pair; a walking joint by its role (the manifest's, never its
      // name: dataset::JointPair::role).
      q.axis_acc = p.sequence ? p.hinge : p.role == rfu::Joint::kKnee;
      out.push_back(q);
    }
  } else if (m.gimbal) {
    const dataset::GimbalInfo& g = *m.gimbal;
    Pair q;
    q.pair.joint = g.joint;
    q.pair.proximal = g.proximal_imu;
    q.pair.distal = g.distal_imu;
    q.hint2 = g.j2_S3;
    q.hint1 = g.q_S3S2_null.conjugate() * *q.hint2;
    q.known1 = q.hint1, q.known2 = q.hint2;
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

// The options checked against the dataset and resolved (estimate.h); `shown` is the dataset
// directory as the caller named it, for messages.
void CheckMethods(const std::vector<std::string>& methods) {
  const auto names = rfu::RfuMethodNames();
  for (const auto& method : methods) {
    if (std::find(names.begin(), names.end(), method) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument(
          fmt::format("--methods: unknown method '{}' (known: {})", method, known));
    }
  }
}

EstimateOptions Resolve(const dataset::Manifest& m, const EstimateOptions& options,
                        const fs::path& shown) {
  // 6D orientations: the RFU methods must not read the field either.
  EstimateOptions o = options;
  o.rfu.use_magnetometer = !rfu::IsMagnetometerFree(o.filter.name);
  o.joint_axis.Validate();
  CheckMethods(o.methods);
  const std::vector<Pair> pairs = PairsOf(m);  // no pairs: refused before anything runs
  if (o.axis_source == AxisSource::kKnown &&
      std::any_of(pairs.begin(), pairs.end(), [](const Pair& p) { return !p.known1; })) {
    throw std::invalid_argument(
        fmt::format("--joint-axis known: {} declares no design axes (only a gimbal's manifest "
                    "does: its `gimbal` block); use gyr_acc or gyr",
                    (shown / "manifest.json").string()));
  }
  if (o.alignment == Alignment::kAuto) {
    // Rigs: their true mountings (a rig's functional alignment would need placement hints it does
    // not have, with or without its calibration protocol); everything else: as before (the walking
    // protocol's functional calibration where it has one).
    o.alignment = IsRig(m) ? Alignment::kTruth : Alignment::kFunctional;
  }
  if (o.alignment == Alignment::kStaticPose) {
    if (!m.static_pose) {
      throw std::invalid_argument(
          fmt::format("--alignment static_pose: {} has no usable static_pose block (phase, "
                      "q_WB per IMU, base_imu, heading_axis_B, heading_axis_S; a rig with a "
                      "static_pre phase writes one)",
                      (shown / "manifest.json").string()));
    }
    for (const auto& imu : m.imus) {
      if (!m.static_pose->q_WB.count(imu.name)) {
        throw std::invalid_argument(
            fmt::format("--alignment static_pose: {}: field 'static_pose.q_WB': no pose of IMU "
                        "'{}'",
                        (shown / "manifest.json").string(), imu.name));
      }
    }
  }
  if (o.alignment == Alignment::kFunctional && IsRig(m)) {
    throw std::invalid_argument(
        fmt::format("--alignment functional: {} is a rig dataset without the walking "
                    "protocol's calibration phases (use --alignment truth)",
                    shown.string()));
  }
  return o;
}

// Whether any recording of the dataset holds calibration movements for the methods that take
// their correction from them (rfu::RfuMethodInfo::uses_calibration_movements: the hip abduction
// phases, PairData::together), in a trial's own phases or in its block's calibration recordings.
bool HasCalibrationMovements(const dataset::Manifest& m) {
  const dataset::TableStore tables = dataset::DatasetTables(m);
  for (const dataset::TrialInfo& t : m.trials) {
    if (!t.calibration_pre.empty()) return true;
    const std::string phases = dataset::TrialTable(t, "phases");
    if (!tables.Has(phases)) continue;
    for (const dataset::Phase& ph : tables.ReadPhases(phases)) {
      if (dataset::IsTogetherPhase(ph.label)) return true;
    }
  }
  return false;
}

// The dataset-level part of the estimates (the estimates manifest): `o` resolved, no trials. Its
// pairs say which methods are not run on them, and why: the hinge methods on a joint that is not
// a hinge; the calibration-movement methods where no recording has any (a status, not the identity
// correction scored as if it were one).
DatasetEstimates Header(const dataset::Manifest& m, const EstimateOptions& o) {
  DatasetEstimates d;
  d.dataset = m.dir;
  d.filter = o.filter.name;
  d.alignment = ToString(o.alignment);
  d.methods = o.methods;
  const bool movements = std::none_of(o.methods.begin(), o.methods.end(),
                                      [](const std::string& x) {
                                        return rfu::FindRfuMethod(x).uses_calibration_movements;
                                      }) ||
                         HasCalibrationMovements(m);
  for (const Pair& p : PairsOf(m)) {
    EstimatesPair e{p.pair, p.pair.sequence.has_value(), {}};
    for (const auto& method : o.methods) {
      if (!p.pair.hinge && NeedsHinge(method)) {
        e.skipped.push_back({method, kNotHingeStatus});
      } else if (!movements && rfu::FindRfuMethod(method).uses_calibration_movements) {
        e.skipped.push_back({method, kNoCalibrationMovementsStatus});
      }
    }
    d.pairs.push_back(e);
  }
  return d;
}

// OpenSense-style alignment (Alignment::kStaticPose): q_SB = q_ES(static)* q_EW q_WB(known pose),
// with one heading q_EW about the vertical for every IMU, from the base IMU: its heading axis seen
// in E (through its orientation estimate) against its segment's heading axis in W (through the
// known pose).
void StaticPoseAlignment(const dataset::Manifest& m, const dataset::TrialData& trial,
                         const std::map<std::string, std::vector<Quat>>& q_ES,
                         const std::map<std::string, Quat>& true_q_SB,
                         std::map<std::string, Quat>* q_SB, TrialEstimates* out) {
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
    AlignmentEstimate a;
    a.imu = imu;
    a.q_SB = q;
    a.method = "static pose (" + label + "), heading from " + base;
    a.ok = true;
    a.heading_deg = rfu::RadToDeg(psi);
    if (true_q_SB.count(imu)) a.error_deg = rfu::RadToDeg(rfu::AngleBetween(q, true_q_SB.at(imu)));
    out->alignments.push_back(a);
  }
}

// A calibration recording of the trial's block (per block), with its own filter run.
struct CalibrationRecording {
  dataset::TrialData data;
  std::map<std::string, std::vector<Quat>> q_ES;
  double block_start_s = 0.0;
};

// Where `r` starts on its block's clock; FormatError where the manifest does not say.
double BlockStart(const dataset::Manifest& m, const dataset::TrialInfo& r) {
  if (!r.block_start_s) {
    throw dataset::FormatError(fmt::format(
        "{}: field '{}[{}].block_start_s': missing (a trial estimated with calibration recordings "
        "needs every recording of its block placed on the block's clock)",
        m.file().string(), r.group, r.index));
  }
  return *r.block_start_s;
}

CalibrationRecording ReadCalibration(const dataset::Manifest& m, const std::string& id,
                                     const FilterConfig& filter) {
  const dataset::TrialInfo& info = *m.CalibrationOf(id);  // ReadManifest checked the reference
  CalibrationRecording c;
  c.data = dataset::ReadTrial(m, info);
  for (const auto& imu : m.ImuNames()) c.q_ES[imu] = EstimateOrientation(c.data, imu, filter);
  c.block_start_s = BlockStart(m, info);
  return c;
}

// One pair's data of a recording: orientations, signals, and its calibration movements (the hip
// abduction phases).
rfu::PairData PairDataOf(const dataset::TrialData& td,
                         const std::map<std::string, std::vector<Quat>>& q_ES, const Pair& p) {
  const auto& s1 = td.imu.at(p.pair.proximal).imu;
  const auto& s2 = td.imu.at(p.pair.distal).imu;
  if (s1.t_s != s2.t_s) {
    throw dataset::FormatError(fmt::format("{}: {} and {} are not sampled at the same times",
                                           td.info.dir.string(), p.pair.proximal, p.pair.distal));
  }
  rfu::PairData d;
  d.t_s = s1.t_s;
  d.q_E1S1 = q_ES.at(p.pair.proximal);
  d.q_E2S2 = q_ES.at(p.pair.distal);
  d.gyr1 = s1.gyr, d.gyr2 = s2.gyr, d.acc1 = s1.acc, d.acc2 = s2.acc, d.mag1_uT = s1.mag_uT,
  d.mag2_uT = s2.mag_uT;
  for (const auto& ph : td.phases) {
    if (dataset::IsTogetherPhase(ph.label)) d.together.push_back({ph.t_start_s, ph.t_end_s});
  }
  return d;
}

// One trial's recordings and orientation estimates, as the steps of EstimateResolved share them.
struct TrialContext {
  dataset::TrialData trial;
  // Per block: the calibration recordings made before and after the trial's block.
  std::optional<CalibrationRecording> pre, post;
  double trial_start_s = 0.0;
  std::map<std::string, std::vector<Quat>> q_ES;  // every IMU's orientation estimate
  std::map<std::string, Quat> true_q_SB;          // the subject's true mountings (simulation)
  std::map<std::string, Quat> q_SB;               // the mountings as aligned (AlignImus)
  bool walking = false;                           // the trial has a walking phase
};

// Step 2: each IMU's mounting on its segment (o.alignment), into c.q_SB and out->alignments.
void AlignImus(const dataset::Manifest& m, const dataset::TrialInfo& info, const EstimateOptions& o,
               const std::vector<Pair>& pairs, TrialContext& ctx, TrialEstimates* out) {
  const dataset::TrialData& trial = ctx.trial;
  // Where the calibration phases are: the trial's own, or the recording before its block.
  const dataset::TrialData& calibration = ctx.pre ? ctx.pre->data : trial;
  const auto& q_ES = ctx.q_ES;
  auto& true_q_SB = ctx.true_q_SB;
  auto& q_SB = ctx.q_SB;
  const bool walking = ctx.walking;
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
                        m.file().string(), info.id, imu));
      }
      q_SB[imu] = true_q_SB[imu];
      AlignmentEstimate a;
      a.imu = imu;
      a.q_SB = q_SB[imu];
      a.method = "truth";
      a.ok = true;
      a.error_deg = 0.0;
      out->alignments.push_back(a);
    }
  } else if (o.alignment == Alignment::kStaticPose && any_angles) {
    StaticPoseAlignment(m, trial, q_ES, true_q_SB, &q_SB, out);
  } else if (walking) {
    // Functional calibration (Palermo 2014): static_pre for Y, functional_pre for Z.
    std::map<std::string, Vec3> lateral;
    for (const auto& p : pairs) {
      if (p.hint1) lateral.emplace(p.pair.proximal, *p.hint1);
      if (p.hint2) lateral.emplace(p.pair.distal, *p.hint2);
    }
    for (const auto& imu : m.ImuNames()) {
      std::vector<Vec3> acc, gyr;
      const auto& c = calibration.imu.at(imu).imu;
      for (const std::size_t i : InPhase(c.t_s, calibration.phases, dataset::kPhaseStaticPre))
        acc.push_back(c.acc[i]);
      for (const std::size_t i : InPhase(c.t_s, calibration.phases, dataset::kPhaseFunctionalPre))
        gyr.push_back(c.gyr[i]);
      const Vec3 hint = lateral.count(imu) ? lateral[imu] : Vec3::UnitZ();
      rfu::AlignmentResult r = rfu::AlignSegment(acc, gyr, hint);
      std::string how = "functional calibration";
      if (r.status == rfu::AlignmentStatus::kNoMotion || r.axis_share < 0.5) {
        // A segment the functional movement does not rotate (the pelvis): Z from the placement
        // hint.
        r = rfu::AlignSegment(acc, {hint}, hint, 0.0);
        how = "static posture + placement hint";
      }
      q_SB[imu] = r.q_SB;
      AlignmentEstimate a;
      a.imu = imu;
      a.q_SB = r.q_SB;
      a.method = how;
      a.ok = r.status == rfu::AlignmentStatus::kOk;
      a.axis_share = r.axis_share;
      if (true_q_SB.count(imu))
        a.error_deg = rfu::RadToDeg(rfu::AngleBetween(r.q_SB, true_q_SB[imu]));
      out->alignments.push_back(a);
    }
  }
}

// The samples whose rates identify the joint axis: the walking phase where the trial has one (with
// a motion file: the file's motion), else every sample (a rig: its whole recording, the calibration
// protocol's functional and together movements included where it has one).
std::vector<std::size_t> MovingSamples(const dataset::TrialData& trial, const Pair& p,
                                       bool walking) {
  const auto& s1 = trial.imu.at(p.pair.proximal).imu;
  std::vector<std::size_t> moving =
      walking ? InPhase(s1.t_s, trial.phases, dataset::kPhaseWalking) : std::vector<std::size_t>{};
  if (moving.empty()) {
    for (std::size_t i = 0; i < s1.size(); ++i) moving.push_back(i);
  }
  return moving;
}

PairAxisFit FitPairAxis(const EstimateOptions& o, const Pair& p, const rfu::PairData& data,
                        const std::vector<std::size_t>& moving) {
  PairAxisFit fit;
  rfu::PairData d = data;
  const bool known = o.axis_source == AxisSource::kKnown ||
                     (o.axis_source == AxisSource::kAuto && p.known1 && p.known2);
  // The joint centre first, once per pair (from the whole series), where the joint axis fit
  // (gyr_acc) or a method compares joint-centre accelerations.
  const bool axis_acc = p.axis_acc && o.joint_axis.residual == rfu::JointAxisResidual::kGyrAcc;
  const bool needs_centre =
      axis_acc || std::any_of(o.methods.begin(), o.methods.end(), [&](const std::string& method) {
        return rfu::UsesJointCentre(method, o.rfu);
      });
  if (needs_centre && d.t_s.size() >= 3) {
    fit.centre = rfu::PairJointCenter(d);
    if (fit.centre->status != rfu::JointCenterStatus::kTooFewSamples) {
      d.r1_S1 = fit.centre->r1_S1;
      d.r2_S2 = fit.centre->r2_S2;
    }
  }
  if (known) {
    fit.known = true;
    fit.axis.j1_S1 = p.known1->normalized();
    fit.axis.j2_S2 = p.known2->normalized();
    fit.axis.status = rfu::JointAxisStatus::kOk;
    return fit;
  }
  // The accelerometer residual holds at a point of the axis: only where the centre was found (ok,
  // or hinge_like: any point of the axis line). A centre the solver did not find (the gimbal's
  // proximal IMU turns about one axis only) or could not fit gives accelerations that pull the axis
  // anywhere (the paper gimbal's combined fits, 44-86 deg off, before December 2026): Seel's
  // gyroscope fit alone, whose identifiability then says what the movement determines.
  const bool centre_found =
      fit.centre && (fit.centre->status == rfu::JointCenterStatus::kOk ||
                     fit.centre->status == rfu::JointCenterStatus::kHingeLike);
  // Then the joint axis on the moving samples: rates, and with gyr_acc the accelerations at the
  // centre (the raw ones where no centre was found).
  std::vector<Vec3> g1, g2, a1_J, a2_J;
  for (const std::size_t i : moving) {
    g1.push_back(d.gyr1[i]);
    g2.push_back(d.gyr2[i]);
  }
  if (axis_acc && centre_found) {
    const rfu::PairData at = rfu::AtJointCentre(d);
    for (const std::size_t i : moving) {
      a1_J.push_back(at.acc1[i]);
      a2_J.push_back(at.acc2[i]);
    }
    fit.axis = rfu::IdentifyJointAxis(g1, g2, a1_J, a2_J, o.joint_axis, p.hint1, p.hint2);
  } else {
    fit.axis = rfu::IdentifyJointAxis(g1, g2, o.joint_axis, p.hint1, p.hint2);
  }
  return fit;
}

// Step 3: one pair's joint centre, joint axis, every method's correction and the joint angles.
// `found`: the pair's centre and axis where already found (AxisFits), else found here.
PairEstimates EstimatePair(const EstimateOptions& o, const Pair& p, const EstimatesPair& header,
                           const TrialContext& ctx, const PairAxisFit* found) {
  const dataset::TrialData& trial = ctx.trial;
  const auto& pre = ctx.pre;
  const auto& post = ctx.post;
  const double trial_start_s = ctx.trial_start_s;
  const bool walking = ctx.walking;
  const auto& q_ES = ctx.q_ES;
  std::map<std::string, Quat> q_SB = ctx.q_SB;  // (operator[] below)
  rfu::PairData d = PairDataOf(trial, q_ES, p);
  const PairAxisFit fit = found ? *found : FitPairAxis(o, p, d, MovingSamples(trial, p, walking));
  PairEstimates pe;
  if (fit.centre) {
    const rfu::JointCenterResult& c = *fit.centre;
    if (c.status != rfu::JointCenterStatus::kTooFewSamples) {
      d.r1_S1 = c.r1_S1;
      d.r2_S2 = c.r2_S2;
    }
    pe.centre = JointCentreEstimate{c.r1_S1, c.r2_S2, rfu::ToString(c.status), c.relative_residual,
                                    c.observability};
  }
  const rfu::JointAxisResult& axis = fit.axis;
  d.j1_S1 = axis.j1_S1;
  d.j2_S2 = axis.j2_S2;
  // A hinge whose axis the movement did not determine gives multi_vector no axis vector.
  d.hinge = p.pair.hinge && fit.identified();
  pe.joint = p.name();
  pe.proximal = p.pair.proximal;
  pe.distal = p.pair.distal;
  pe.axis_names = p.pair.axis_names;
  pe.t_s = d.t_s;
  pe.axis = {axis.j1_S1,
             axis.j2_S2,
             axis.status == rfu::JointAxisStatus::kOk,
             axis.relative_residual,
             axis.samples_used,
             rfu::ToString(axis.residual),
             axis.rms_acc_residual_m_s2,
             axis.gyr_residual_ratio,
             fit.known ? "known" : rfu::ToString(axis.status),
             axis.identifiability};
  pe.angles = p.joint_angles && q_SB.count(p.pair.proximal) && q_SB.count(p.pair.distal);
  for (const auto& method : o.methods) {
    MethodEstimate me;
    me.method = method;
    if (const std::string* why = header.SkipStatus(method)) {
      // Not run (Header): a hinge constraint on a joint that is not a hinge, or a correction from
      // calibration movements nobody recorded, would be a silent wrong answer.
      me.not_run = *why;
      pe.methods.push_back(std::move(me));
      continue;
    }
    if (NeedsHinge(method) && !fit.identified()) {
      // A trial estimated on its own (EstimateTrial without AxisFits): the same status.
      me.not_run = kAxisNotIdentifiedStatus;
      pe.methods.push_back(std::move(me));
      continue;
    }
    rfu::RfuResult r;
    if (pre && rfu::FindRfuMethod(method).uses_calibration_movements) {
      // The block's calibrations: its recordings joined on the block's clock, the trial's part
      // kept.
      const rfu::PairData d_pre = PairDataOf(pre->data, pre->q_ES, p);
      const rfu::PairData d_post = PairDataOf(post->data, post->q_ES, p);
      rfu::PairData joined = JoinBlock(
          {{&d_pre, pre->block_start_s}, {&d, trial_start_s}, {&d_post, post->block_start_s}});
      joined.j1_S1 = d.j1_S1, joined.j2_S2 = d.j2_S2, joined.r1_S1 = d.r1_S1,
      joined.r2_S2 = d.r2_S2, joined.hinge = d.hinge;  // the trial's
      r = SliceResult(rfu::EstimateCorrection(method, joined, o.rfu), d_pre.t_s.size(),
                      d.t_s.size());
    } else {
      r = rfu::EstimateCorrection(method, d, o.rfu);
    }
    me.status = r.status;
    if (pe.angles) {
      me.angles_deg.resize(d.t_s.size());
      for (std::size_t i = 0; i < d.t_s.size(); ++i) {
        std::array<double, 3>& row = me.angles_deg[i];
        if (p.pair.sequence) {
          const Quat q_BpBd = (d.q_E1S1[i] * q_SB[p.pair.proximal]).conjugate() * r.q_E1E2[i] *
                              (d.q_E2S2[i] * q_SB[p.pair.distal]);
          const rfu::Cardan a = rfu::CardanDecompose(*p.pair.sequence, q_BpBd.normalized());
          row = {p.pair.signs[0] * rfu::RadToDeg(a.a1_rad),
                 p.pair.signs[1] * rfu::RadToDeg(a.a2_rad),
                 p.pair.signs[2] * rfu::RadToDeg(a.a3_rad)};
        } else {
          const rfu::JointAngles ja =
              rfu::JointAnglesFromEstimates(*p.pair.role, d.q_E1S1[i], q_SB[p.pair.proximal],
                                            r.q_E1E2[i], d.q_E2S2[i], q_SB[p.pair.distal]);
          row = {rfu::RadToDeg(ja.flexion_rad), rfu::RadToDeg(ja.adduction_rad),
                 rfu::RadToDeg(ja.rotation_rad)};
        }
      }
    }
    me.q_E1E2 = std::move(r.q_E1E2);
    me.fusion_weight = std::move(r.weight);
    pe.methods.push_back(std::move(me));
  }
  return pe;
}

// EstimateTrial with `o` resolved: step 1, the trial's recordings and every IMU's orientation; then
// AlignImus and EstimatePair.
TrialEstimates EstimateResolved(const dataset::Manifest& m, const dataset::TrialInfo& info,
                                const EstimateOptions& o, const DatasetEstimates& header) {
  const auto found = header.axis_fits.find(info.id);
  const std::vector<PairAxisFit>* fits = found == header.axis_fits.end() ? nullptr : &found->second;
  const std::vector<Pair> pairs = PairsOf(m);
  TrialContext c;
  c.trial = dataset::ReadTrial(m, info);
  const dataset::TrialData& trial = c.trial;
  TrialEstimates out;
  out.trial = info.id;
  out.filter = o.filter.name;
  if (!info.calibration_pre.empty()) {
    c.pre = ReadCalibration(m, info.calibration_pre, o.filter);
    c.post = ReadCalibration(m, info.calibration_post, o.filter);
    c.trial_start_s = BlockStart(m, info);
    out.calibration_pre = info.calibration_pre;
    out.calibration_post = info.calibration_post;
  }
  for (const auto& imu : m.ImuNames()) {
    c.q_ES[imu] = EstimateOrientation(trial, imu, o.filter);
    out.orientations.push_back({imu, trial.imu.at(imu).imu.t_s, c.q_ES[imu]});
  }
  if (const dataset::Subject* subject = m.SubjectOf(info)) {
    for (const auto& [imu, mount] : subject->mountings) c.true_q_SB[imu] = mount.q_SB;
  }
  c.walking = std::any_of(trial.phases.begin(), trial.phases.end(),
                          [](const auto& p) { return p.label == dataset::kPhaseWalking; });
  AlignImus(m, info, o, pairs, c, &out);
  for (std::size_t i = 0; i < pairs.size(); ++i)
    out.pairs.push_back(
        EstimatePair(o, pairs[i], header.pairs.at(i), c, fits ? &fits->at(i) : nullptr));
  return out;
}

// fn(k) for every trial k of `m`, o.jobs at a time, then o.progress (serialised).
void ForEachTrial(const dataset::Manifest& m, const EstimateOptions& o,
                  const std::function<void(std::size_t)>& fn) {
  const int total = static_cast<int>(m.trials.size());
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  rfu::ParallelFor(total, o.jobs, [&](int k) {
    fn(static_cast<std::size_t>(k));
    const int n = ++done;
    if (o.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress(n, total);
    }
  });
}

// Pass 1 over a dataset, where a method rests on the joint axis: every trial's pairs' centres and
// axes into header->axis_fits (reused by pass 2), and in `header` those methods skipped
// (kAxisNotIdentifiedStatus) on a hinge pair whose axis the movement of any trial does not
// determine: one trial's arbitrary axis would otherwise be averaged into the tables beside the
// others'. Nothing where no method needs it.
void AxisFits(const dataset::Manifest& m, const EstimateOptions& o, DatasetEstimates* header) {
  if (std::none_of(o.methods.begin(), o.methods.end(), NeedsHinge)) return;
  const std::vector<Pair> pairs = PairsOf(m);
  std::vector<std::vector<PairAxisFit>> fits(m.trials.size());
  EstimateOptions quiet = o;
  quiet.progress = nullptr;
  ForEachTrial(m, quiet, [&](std::size_t k) {
    const dataset::TrialData trial =
        dataset::ReadTrial(m, m.trials[k], dataset::TrialParts::kSignals);
    std::map<std::string, std::vector<Quat>> q_ES;  // the axis fit reads no orientations
    for (const auto& [imu, data] : trial.imu)
      q_ES[imu].assign(data.imu.t_s.size(), Quat::Identity());
    const bool walking = std::any_of(trial.phases.begin(), trial.phases.end(), [](const auto& p) {
      return p.label == dataset::kPhaseWalking;
    });
    for (const Pair& p : pairs) {
      fits[k].push_back(
          FitPairAxis(o, p, PairDataOf(trial, q_ES, p), MovingSamples(trial, p, walking)));
    }
  });
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const bool identified =
        std::all_of(fits.begin(), fits.end(), [&](const auto& f) { return f.at(i).identified(); });
    if (identified || !pairs[i].pair.hinge) continue;
    EstimatesPair& e = header->pairs.at(i);
    for (const auto& method : o.methods) {
      if (NeedsHinge(method) && !e.SkipStatus(method))
        e.skipped.push_back({method, kAxisNotIdentifiedStatus});
    }
  }
  for (std::size_t k = 0; k < m.trials.size(); ++k)
    header->axis_fits[m.trials[k].id] = std::move(fits[k]);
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

TrialEstimates EstimateTrial(const dataset::Manifest& m, const dataset::TrialInfo& trial,
                             const EstimateOptions& options) {
  const EstimateOptions o = Resolve(m, options, m.dir);
  return EstimateResolved(m, trial, o, Header(m, o));
}

TrialEstimates EstimateTrial(const dataset::Manifest& m, const dataset::TrialInfo& trial,
                             const EstimateOptions& options, const DatasetEstimates& header) {
  return EstimateResolved(m, trial, Resolve(m, options, m.dir), header);
}

DatasetEstimates EstimatesHeader(const dataset::Manifest& m, const EstimateOptions& options) {
  const EstimateOptions o = Resolve(m, options, m.dir);
  DatasetEstimates d = Header(m, o);
  AxisFits(m, o, &d);
  return d;
}

DatasetEstimates EstimateDataset(const dataset::Manifest& m, const EstimateOptions& options) {
  const EstimateOptions o = Resolve(m, options, m.dir);
  DatasetEstimates d = Header(m, o);
  AxisFits(m, o, &d);
  d.trials.resize(m.trials.size());
  ForEachTrial(m, o, [&](std::size_t k) { d.trials[k] = EstimateResolved(m, m.trials[k], o, d); });
  return d;
}

void RunEstimate(const fs::path& dataset_dir, const fs::path& out_dir,
                 const EstimateOptions& options) {
  CheckMethods(options.methods);
  const dataset::Manifest m = dataset::ReadManifest(dataset_dir);
  const EstimateOptions o = Resolve(m, options, dataset_dir);
  DatasetEstimates header = Header(m, o);
  o.storage.Validate();
  AxisFits(m, o, &header);
  dataset::StagedDir staged(out_dir, o.overwrite);
  const auto hdf5 = estimate_detail::EstimatesHdf5(staged.path(), o.storage);
  std::vector<std::string> ids;
  for (const auto& info : m.trials) ids.push_back(info.id);
  ForEachTrial(m, o, [&](std::size_t k) {
    const auto& info = m.trials[k];
    WriteTrialEstimates(EstimateResolved(m, info, o, header), staged.path() / info.id, hdf5.get(),
                        info.id);
  });
  estimate_detail::WriteEstimatesManifest(
      staged.path(), estimate_detail::EstimatesManifest(header, ids), o.storage, hdf5.get());
  staged.Commit();
}

}  // namespace eval
