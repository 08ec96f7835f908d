#include "dataset/dataset.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "dataset/hdf5.h"
#include "dataset/table_store.h"
#include "rfulab/version.h"
#include "staging.h"

namespace dataset {
namespace fs = std::filesystem;
using nlohmann::json;

json UnitsJson() {
  return {{"time", "s"},
          {"angular_rate", "rad/s"},
          {"specific_force", "m/s^2"},
          {"magnetic_field", "uT"},
          {"position", "m"},
          {"angle", "deg"}};
}

json ConventionsJson() {
  return {{"world_frame", "ENU (x East, y North, z Up); gravity g_W = (0, 0, -9.81) m/s^2"},
          {"quaternion", "Hamilton, scalar first [w, x, y, z]; q_AB maps B coordinates into A"},
          {"sensor_frame", "IMU site frame of the model"},
          {"gyroscope", "w_WS_S"},
          {"accelerometer", "specific force q_WS* (a_WSo_W - g_W)"},
          {"magnetometer", "q_WS* m_W(p_WoSo_W)"},
          {"joint_angles",
           "ISB: q_BpBd decomposed Z, X', Y''; hip/knee/ankle flexion, adduction, "
           "internal rotation positive; knee flexion = -Z"},
          {"gimbal_angles", "hinge angles j1, j2, j3 (right-handed about the hinge axes)"}};
}

std::vector<std::string> TruthColumns() {
  std::vector<std::string> cols = {"t_s", "t_true_s"};
  auto add = [&cols](const auto& names) { cols.insert(cols.end(), names.begin(), names.end()); };
  add(QuatColumns("q_WS"));
  add(VecColumns("p_WS_W", "m"));
  add(VecColumns("gyr_true", "rad_s"));
  add(VecColumns("acc_true", "m_s2"));
  add(VecColumns("mag_true", "uT"));
  add(VecColumns("gyr_bias", "rad_s"));
  add(VecColumns("acc_bias", "m_s2"));
  add(VecColumns("mag_bias", "uT"));
  return cols;
}

namespace {

[[noreturn]] void Bad(const fs::path& file, const std::string& field, const std::string& what) {
  throw FormatError(fmt::format("{}: field '{}': {}", file.string(), field, what));
}

const json& Field(const json& j, const fs::path& file, const std::string& name) {
  if (!j.is_object() || !j.contains(name)) Bad(file, name, "missing");
  return j.at(name);
}

// A name that becomes one path component: not empty, not "." or "..", no separators or control
// characters.
bool PlainName(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::none_of(name.begin(), name.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return ch == '/' || ch == '\\' || c < 0x20 || c == 0x7f;
  });
}

// `dir` names a staging directory (<name>.partial) of StagedDir.
bool IsStagingName(const fs::path& dir) {
  const fs::path d = dir.has_filename() ? dir : dir.parent_path();
  const std::string name = d.filename().string();
  const std::string suffix = ".partial";
  return name.size() > suffix.size() &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// `j` is an array of `n` finite numbers (a vector or quaternion of the manifest).
void NumberArray(const json& j, const fs::path& file, const std::string& field, std::size_t n) {
  if (!j.is_array() || j.size() != n)
    Bad(file, field, fmt::format("value {} is not a list of {} numbers", JsonValueText(j), n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) {
      Bad(file, fmt::format("{}[{}]", field, i),
          fmt::format("value {} is not a finite number", JsonValueText(j[i])));
    }
  }
}

rfu::Vec3 Vec3Field(const json& j, const fs::path& file, const std::string& field) {
  NumberArray(j, file, field, 3);
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

rfu::Quat QuatField(const json& j, const fs::path& file, const std::string& field) {
  NumberArray(j, file, field, 4);
  return rfu::QuatFromWxyz(j[0].get<double>(), j[1].get<double>(), j[2].get<double>(),
                           j[3].get<double>());
}

// `j[key]`, which must be a string; `fallback` where it is absent (`required`: missing is an
// error).
std::string StringField(const json& j, const fs::path& file, const std::string& where,
                        const char* key, bool required, const std::string& fallback = "") {
  const std::string field = where.empty() ? key : where + "." + key;
  if (!j.contains(key)) {
    if (required) Bad(file, field, "missing or not a string");
    return fallback;
  }
  if (!j.at(key).is_string())
    Bad(file, field, fmt::format("value {} is not a string", JsonValueText(j.at(key))));
  return j.at(key).get<std::string>();
}

// `j` is a string naming one of the manifest's IMUs.
std::string ImuRef(const json& j, const fs::path& file, const std::string& field,
                   const std::set<std::string>& imus) {
  if (!j.is_string()) Bad(file, field, fmt::format("value {} is not a string", JsonValueText(j)));
  if (!imus.count(j.get<std::string>()))
    Bad(file, field, fmt::format("value {} is not one of the manifest's imus", JsonValueText(j)));
  return j.get<std::string>();
}

void CheckObject(const json& j, const fs::path& file, const std::string& field) {
  if (!j.is_object()) Bad(file, field, fmt::format("value {} is not an object", JsonValueText(j)));
}

GimbalInfo ParseGimbal(const json& g, const fs::path& file, const std::set<std::string>& imus) {
  CheckObject(g, file, "gimbal");
  GimbalInfo out;
  if (!g.contains("joint") || !g.at("joint").is_string())
    Bad(file, "gimbal.joint", "missing or not a string");
  out.joint = g.at("joint").get<std::string>();
  for (const char* f : {"proximal_imu", "distal_imu"}) {
    if (!g.contains(f)) Bad(file, std::string("gimbal.") + f, "missing");
  }
  out.proximal_imu = ImuRef(g.at("proximal_imu"), file, "gimbal.proximal_imu", imus);
  out.distal_imu = ImuRef(g.at("distal_imu"), file, "gimbal.distal_imu", imus);
  if (!g.contains("q_S3S2_null")) Bad(file, "gimbal.q_S3S2_null", "missing");
  out.q_S3S2_null = QuatField(g.at("q_S3S2_null"), file, "gimbal.q_S3S2_null");
  if (!g.contains("j2_S3")) Bad(file, "gimbal.j2_S3", "missing");
  out.j2_S3 = Vec3Field(g.at("j2_S3"), file, "gimbal.j2_S3");
  return out;
}

}  // namespace

const char* ToString(rfu::Joint role) {
  switch (role) {
    case rfu::Joint::kHip:
      return "hip";
    case rfu::Joint::kKnee:
      return "knee";
    case rfu::Joint::kAnkle:
      return "ankle";
  }
  return "unknown";
}

std::optional<rfu::Joint> JointRoleFromName(const std::string& name) {
  for (const rfu::Joint j : {rfu::Joint::kHip, rfu::Joint::kKnee, rfu::Joint::kAnkle}) {
    if (name == ToString(j)) return j;
  }
  return std::nullopt;
}

namespace {

JointPair ParsePair(const json& p, const fs::path& file, const std::string& where,
                    const std::set<std::string>& imus) {
  if (!p.is_object()) Bad(file, where, fmt::format("value {} is not an object", JsonValueText(p)));
  JointPair out;
  if (!p.contains("joint") || !p.at("joint").is_string())
    Bad(file, where + ".joint", "missing or not a string");
  out.joint = p.at("joint").get<std::string>();
  for (const char* f : {"proximal", "distal"}) {
    if (!p.contains(f)) Bad(file, where + "." + f, "missing");
  }
  out.proximal = ImuRef(p.at("proximal"), file, where + ".proximal", imus);
  out.distal = ImuRef(p.at("distal"), file, where + ".distal", imus);
  if (p.contains("sequence")) {
    const json& q = p.at("sequence");
    rfu::CardanSequence seq;
    if (!q.is_string() || !rfu::ParseCardanSequence(q.get<std::string>(), &seq)) {
      Bad(file, where + ".sequence",
          fmt::format("value {}: must be one of {}", JsonValueText(q), rfu::CardanSequenceNames()));
    }
    out.sequence = seq;
  }
  if (p.contains("role")) {
    const json& r = p.at("role");
    out.role = r.is_string() ? JointRoleFromName(r.get<std::string>()) : std::nullopt;
    if (!out.role)
      Bad(file, where + ".role",
          fmt::format("value {}: must be hip, knee or ankle", JsonValueText(r)));
  }
  if (!out.sequence && !out.role) {
    // A manifest from before the roles: the walking joints' names were their roles.
    out.role = JointRoleFromName(out.joint);
    if (!out.role) {
      Bad(file, where + ".role",
          fmt::format("missing: joint '{}' has no sequence, and its name is not a role (hip, knee, "
                      "ankle)",
                      out.joint));
    }
  }
  if (p.contains("axis_names")) {
    const json& n = p.at("axis_names");
    if (!n.is_array() || n.size() != 3)
      Bad(file, where + ".axis_names",
          fmt::format("value {} is not a list of 3 names", JsonValueText(n)));
    for (std::size_t i = 0; i < 3; ++i) {
      if (!n[i].is_string()) {
        Bad(file, fmt::format("{}.axis_names[{}]", where, i),
            fmt::format("value {} is not a name", JsonValueText(n[i])));
      }
      out.axis_names[i] = n[i].get<std::string>();
    }
  }
  if (p.contains("signs")) {
    const json& sg = p.at("signs");
    NumberArray(sg, file, where + ".signs", 3);
    for (std::size_t i = 0; i < 3; ++i) {
      if (std::abs(sg[i].get<double>()) != 1.0) {
        Bad(file, fmt::format("{}.signs[{}]", where, i),
            fmt::format("value {} is not 1 or -1", JsonValueText(sg[i])));
      }
      out.signs[i] = sg[i].get<double>();
    }
  }
  if (p.contains("hinge")) {
    if (!p.at("hinge").is_boolean()) {
      Bad(file, where + ".hinge",
          fmt::format("value {} is not true or false", JsonValueText(p.at("hinge"))));
    }
    out.hinge = p.at("hinge").get<bool>();
  }
  out.hinge_from = StringField(p, file, where, "hinge_from", false);
  out.chain = StringField(p, file, where, "chain", false);
  return out;
}

Subject ParseSubject(const json& sj, const fs::path& file, const std::string& where) {
  if (!sj.is_object() || !sj.contains("id") || !sj.at("id").is_string())
    Bad(file, where + ".id", "missing or not a string");
  Subject out;
  out.id = sj.at("id").get<std::string>();
  if (!sj.contains("mountings")) return out;
  const json& mountings = sj.at("mountings");
  CheckObject(mountings, file, where + ".mountings");
  for (const auto& [imu, mount] : mountings.items()) {
    const std::string at = where + ".mountings." + Shown(imu);
    if (!mount.is_object() || !mount.contains("q_SB")) Bad(file, at + ".q_SB", "missing");
    Mounting mt;
    mt.q_SB = QuatField(mount.at("q_SB"), file, at + ".q_SB");
    mt.segment = StringField(mount, file, at, "segment", false);
    if (mount.contains("p_BS_B_m"))
      mt.p_BS_B_m = Vec3Field(mount.at("p_BS_B_m"), file, at + ".p_BS_B_m");
    out.mountings.emplace(imu, mt);
  }
  return out;
}

StaticPose ParseStaticPose(const json& sp, const fs::path& file,
                           const std::set<std::string>& imus) {
  CheckObject(sp, file, "static_pose");
  StaticPose out;
  out.phase = StringField(sp, file, "static_pose", "phase", true);
  if (sp.contains("t_s")) {
    const json& t = sp.at("t_s");
    if (!t.is_number() || !std::isfinite(t.get<double>()))
      Bad(file, "static_pose.t_s",
          fmt::format("value {} is not a finite number", JsonValueText(t)));
    out.t_s = t.get<double>();
  }
  if (!sp.contains("q_WB")) Bad(file, "static_pose.q_WB", "missing");
  const json& q_WB = sp.at("q_WB");
  CheckObject(q_WB, file, "static_pose.q_WB");
  for (const auto& [imu, q] : q_WB.items()) {
    out.q_WB.emplace(imu, QuatField(q, file, "static_pose.q_WB." + Shown(imu)));
  }
  if (!sp.contains("base_imu")) Bad(file, "static_pose.base_imu", "missing");
  out.base_imu = ImuRef(sp.at("base_imu"), file, "static_pose.base_imu", imus);
  for (const char* f : {"heading_axis_B", "heading_axis_S"}) {
    if (!sp.contains(f)) Bad(file, std::string("static_pose.") + f, "missing");
  }
  out.heading_axis_B = Vec3Field(sp.at("heading_axis_B"), file, "static_pose.heading_axis_B");
  out.heading_axis_S = Vec3Field(sp.at("heading_axis_S"), file, "static_pose.heading_axis_S");
  return out;
}

std::optional<double> NumberField(const json& j, const fs::path& file, const std::string& where,
                                  const char* key) {
  if (!j.contains(key)) return std::nullopt;
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    Bad(file, where + "." + key, fmt::format("value {} is not a finite number", JsonValueText(v)));
  return v.get<double>();
}

ScenarioTriad ParseTriad(const json& t, const fs::path& file, const std::string& where,
                         const std::string& unit) {
  CheckObject(t, file, where);
  ScenarioTriad out;
  const std::string bias = "bias_sigma_" + unit;
  if (t.contains(bias)) out.bias_sigma = Vec3Field(t.at(bias), file, where + "." + bias);
  out.bias_instability = NumberField(t, file, where, ("bias_instability_" + unit).c_str());
  out.bias_correlation_time_s = NumberField(t, file, where, "bias_correlation_time_s");
  out.noise_density = NumberField(t, file, where, ("noise_density_" + unit + "_rthz").c_str());
  out.noise_rms = NumberField(t, file, where, ("noise_rms_" + unit).c_str());
  return out;
}

ScenarioInfo ParseScenario(const json& sc, const fs::path& file) {
  CheckObject(sc, file, "scenario");
  ScenarioInfo out;
  out.name = StringField(sc, file, "scenario", "name", false);
  if (sc.contains("seed")) {
    if (!sc.at("seed").is_number_unsigned()) {
      Bad(file, "scenario.seed",
          fmt::format("value {} is not a non-negative integer", JsonValueText(sc.at("seed"))));
    }
    out.seed = sc.at("seed").get<std::uint64_t>();
  }
  out.duration_s = NumberField(sc, file, "scenario", "duration_s");
  if (sc.contains("imu")) {
    const json& imu = sc.at("imu");
    CheckObject(imu, file, "scenario.imu");
    out.imu_sample_period_ms = NumberField(imu, file, "scenario.imu", "sample_period_ms");
    out.imu_preset = StringField(imu, file, "scenario.imu", "preset", false);
    if (imu.contains("gyr")) out.gyr = ParseTriad(imu.at("gyr"), file, "scenario.imu.gyr", "rad_s");
    if (imu.contains("acc")) out.acc = ParseTriad(imu.at("acc"), file, "scenario.imu.acc", "m_s2");
    if (imu.contains("mag")) out.mag = ParseTriad(imu.at("mag"), file, "scenario.imu.mag", "uT");
  }
  if (sc.contains("field")) {
    CheckObject(sc.at("field"), file, "scenario.field");
    out.field_preset = StringField(sc.at("field"), file, "scenario.field", "preset", false);
  }
  return out;
}

// The model kind: model.kind where given, else from the blocks (docs/dataset_format.md).
ModelKind KindOf(const json& j, const json& model, const fs::path& file) {
  if (model.contains("kind")) {
    const json& k = model.at("kind");
    for (const ModelKind kind : {ModelKind::kGimbal, ModelKind::kWalking, ModelKind::kRig}) {
      if (k.is_string() && k.get<std::string>() == ToString(kind)) return kind;
    }
    Bad(file, "model.kind",
        fmt::format("value {} is not \"gimbal\", \"walking\" or \"rig\"", JsonValueText(k)));
  }
  if (j.contains("gimbal")) return ModelKind::kGimbal;
  if (j.contains("pairs")) return ModelKind::kWalking;
  return ModelKind::kOther;
}

// The optional blocks readers of a dataset rely on (docs/dataset_format.md): the IMUs' lateral
// hints, the gimbal geometry, the joint pairs, the subjects' true mountings, a rig's score_phases
// and static_pose.
void ReadOptionalBlocks(const json& j, const fs::path& file, const std::set<std::string>& imus,
                        Manifest* m) {
  const json& imu_list = j.at("imus");
  for (std::size_t i = 0; i < imu_list.size(); ++i) {
    const std::string where = fmt::format("imus[{}]", i);
    ImuInfo& imu = m->imus[i];
    if (imu_list[i].contains("lateral_hint_S")) {
      imu.lateral_hint_S =
          Vec3Field(imu_list[i].at("lateral_hint_S"), file, where + ".lateral_hint_S");
    }
    imu.site = StringField(imu_list[i], file, where, "site", false);
    imu.body = StringField(imu_list[i], file, where, "body", false);
  }
  if (j.contains("gimbal")) m->gimbal = ParseGimbal(j.at("gimbal"), file, imus);
  if (j.contains("pairs")) {
    const json& pairs = j.at("pairs");
    if (!pairs.is_array() || pairs.empty()) Bad(file, "pairs", "must be a non-empty array");
    for (std::size_t i = 0; i < pairs.size(); ++i)
      m->pairs.push_back(ParsePair(pairs[i], file, fmt::format("pairs[{}]", i), imus));
  }
  if (j.contains("subjects")) {
    const json& subjects = j.at("subjects");
    if (!subjects.is_array())
      Bad(file, "subjects", fmt::format("value {} is not an array", JsonValueText(subjects)));
    std::set<std::string> ids;
    for (std::size_t i = 0; i < subjects.size(); ++i) {
      const std::string where = fmt::format("subjects[{}]", i);
      m->subjects.push_back(ParseSubject(subjects[i], file, where));
      if (!ids.insert(m->subjects.back().id).second) {
        Bad(file, where + ".id",
            fmt::format("value \"{}\" appears twice", Shown(m->subjects.back().id)));
      }
    }
  }
  if (j.contains("score_phases")) {
    const json& sp = j.at("score_phases");
    if (!sp.is_array())
      Bad(file, "score_phases",
          fmt::format("value {} is not a list of phase labels", JsonValueText(sp)));
    for (std::size_t i = 0; i < sp.size(); ++i) {
      if (!sp[i].is_string()) {
        Bad(file, fmt::format("score_phases[{}]", i),
            fmt::format("value {}: not a phase label", JsonValueText(sp[i])));
      }
      m->score_phases.push_back(sp[i].get<std::string>());
    }
  }
  if (j.contains("static_pose")) m->static_pose = ParseStaticPose(j.at("static_pose"), file, imus);
  if (j.contains("scenario")) m->scenario = ParseScenario(j.at("scenario"), file);
}

// Checks one IMU file's times against what the manifest says about the trial.
// `table` names the IMU table for messages; CSV rows are named by line (i + 2), HDF5 rows by
// number (i + 1).
void CheckImuTimes(const fs::path& manifest_file, const TrialInfo& trial, const std::string& table,
                   bool csv_lines, const std::vector<double>& t) {
  if (trial.imu_sample_period_s > 0.0) {
    const double max_step = kMaxStepInPeriods * trial.imu_sample_period_s;
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (t[i] - t[i - 1] > max_step) {
        throw FormatError(
            fmt::format("{}{}{}: column 't_s': value '{}': a gap of {} s after {} (more than {} "
                        "sample periods of {} s, {} field 'trials[{}].imu_sample_period_s')",
                        table, csv_lines ? ":" : ": row ", csv_lines ? i + 2 : i + 1,
                        FormatNumber(t[i]), FormatNumber(t[i] - t[i - 1]), FormatNumber(t[i - 1]),
                        kMaxStepInPeriods, FormatNumber(trial.imu_sample_period_s),
                        manifest_file.filename().string(), trial.index));
      }
    }
  }
  if (trial.imu_samples && t.size() != *trial.imu_samples) {
    throw FormatError(
        fmt::format("{}: {} data rows, but {} field 'trials[{}].imu_samples' has value {} "
                    "(a truncated or extended file)",
                    table, t.size(), manifest_file.string(), trial.index, *trial.imu_samples));
  }
}

}  // namespace

json ParseJson(std::istream& in, const fs::path& file) {
  try {
    // The callback sees every value with its depth: deep nesting is refused before it is built
    // (copying or printing it would recurse once per level).
    return json::parse(in, [&file](int depth, json::parse_event_t, json&) {
      if (depth > kMaxJsonDepth) {
        throw FormatError(
            fmt::format("{}: nested deeper than {} levels", file.string(), kMaxJsonDepth));
      }
      return true;
    });
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers such as 1e400
    throw FormatError(fmt::format("{}: malformed JSON: {}", file.string(), e.what()));
  }
}

std::string JsonValueText(const json& v) {
  if (v.is_array()) return fmt::format("[...] (an array of {})", v.size());
  if (v.is_object()) return fmt::format("{{...}} (an object of {} fields)", v.size());
  return Shown(v.dump(-1, ' ', false, json::error_handler_t::replace), 60);
}

// One entry of `trials` or `calibrations` (`where`, e.g. "trials[3]"), with its tables in `group`:
// id, duration, subject, block start, sample counts, and that its files exist.
TrialInfo ParseRecording(const json& t, const std::string& where, const std::string& group,
                         std::size_t index, const Manifest& m, const Hdf5Reader* hdf5,
                         std::set<std::string>* ids) {
  const fs::path file = m.file();
  const char* what = group == "trials" ? "trial" : "calibration";
  if (!t.is_object() || !t.contains("id") || !t.at("id").is_string())
    Bad(file, where + ".id", "missing or not a string");
  TrialInfo info;
  info.index = index;
  info.id = t.at("id").get<std::string>();
  if (!PlainName(info.id)) {
    Bad(file, where + ".id",
        fmt::format("value \"{}\" is not a plain folder name", Shown(info.id)));
  }
  if (!ids->insert(info.id).second) {
    Bad(file, where + ".id", fmt::format("value \"{}\" appears twice", Shown(info.id)));
  }
  info.group = group;
  info.dir = m.dir / group / info.id;
  if (!t.contains("duration_s") || !t.at("duration_s").is_number() ||
      !(t.at("duration_s").get<double>() > 0)) {
    Bad(file, where + ".duration_s", "missing or not a positive number");
  }
  info.duration_s = t.at("duration_s").get<double>();
  if (t.contains("subject")) {
    if (!t.at("subject").is_string()) {
      Bad(file, where + ".subject",
          fmt::format("value {} is not a string", JsonValueText(t.at("subject"))));
    }
    info.subject = t.at("subject").get<std::string>();
  }
  if (t.contains("block_start_s")) {
    const json& b = t.at("block_start_s");
    if (!b.is_number() || !std::isfinite(b.get<double>()) || b.get<double>() < 0.0) {
      Bad(file, where + ".block_start_s",
          fmt::format("value {} is not a number >= 0", JsonValueText(b)));
    }
    info.block_start_s = b.get<double>();
  }
  if (t.contains("imu_samples")) {
    const json& n = t.at("imu_samples");
    if (!n.is_number_unsigned() || n.get<std::uint64_t>() < 1) {
      Bad(file, where + ".imu_samples",
          fmt::format("value {} is not a positive integer", JsonValueText(n)));
    }
    info.imu_samples = static_cast<std::size_t>(n.get<std::uint64_t>());
  }
  if (t.contains("imu_sample_period_s")) {
    const json& p = t.at("imu_sample_period_s");
    if (!p.is_number() || !(p.get<double>() > 0.0)) {
      Bad(file, where + ".imu_sample_period_s",
          fmt::format("value {} is not a positive number", JsonValueText(p)));
    }
    info.imu_sample_period_s = p.get<double>();
  }
  if (m.storage.format == StorageFormat::kCsv) {
    if (!fs::is_directory(info.dir))
      Bad(file, where + ".id", fmt::format("{} folder {} is missing", what, info.dir.string()));
    for (const auto& imu : m.imus) {
      const fs::path csv = info.dir / (imu.name + ".csv");
      if (!fs::exists(csv)) Bad(file, where, fmt::format("file {} is missing", csv.string()));
    }
  } else {
    if (!hdf5->Has(group + "/" + info.id)) {
      Bad(file, where + ".id",
          fmt::format("{} group /{}/{} is missing from {}", what, group, info.id,
                      m.storage.file.string()));
    }
    for (const auto& imu : m.imus) {
      const std::string table = TrialTable(info, imu.name);
      if (!hdf5->Has(table)) {
        Bad(file, where, fmt::format("table {}:/{} is missing", m.storage.file.string(), table));
      }
    }
  }
  return info;
}

Manifest ReadManifest(const fs::path& dir, bool accept_export) {
  const fs::path file = dir / "manifest.json";
  if (!fs::is_directory(dir)) throw FormatError(fmt::format("{}: not a directory", dir.string()));
  if (IsStagingName(dir)) {
    throw FormatError(
        fmt::format("{}: a staging directory of an unfinished or interrupted run (.partial), "
                    "not a dataset",
                    dir.string()));
  }
  std::ifstream in(file);
  if (!in) {
    throw FormatError(
        fmt::format("{}: no manifest (not a dataset, or an incomplete one)", file.string()));
  }
  Manifest m;
  m.dir = fs::absolute(dir);
  m.json = ParseJson(in, file);
  const json& j = m.json;
  const json& format = Field(j, file, "format");
  if (format != kFormatName)
    Bad(file, "format", fmt::format("value {} is not \"{}\"", JsonValueText(format), kFormatName));
  const json& version = Field(j, file, "format_version");
  if (!version.is_number_integer() || version != kFormatVersion) {
    Bad(file, "format_version",
        fmt::format("value {} is not supported (this reader reads version {})",
                    JsonValueText(version), kFormatVersion));
  }
  if (j.is_object() && j.contains("export") && !accept_export) {
    const json& e = j.at("export");
    const std::string frame = e.is_object() && e.value("frame", json()).is_string()
                                  ? e.at("frame").get<std::string>()
                                  : "?";
    const std::string order = e.is_object() && e.value("quat_order", json()).is_string()
                                  ? e.at("quat_order").get<std::string>()
                                  : "?";
    Bad(file, "export",
        fmt::format(
            "a copy in other tools' conventions (frame {}, quaternion order {}); rfulab reads its "
            "own: "
            "convert it back with 'rfulab export {} --out <dir> --frame enu --quat-order wxyz'",
            frame, order, dir.string()));
  }
  const json& complete = Field(j, file, "complete");
  if (complete != true)
    Bad(file, "complete",
        fmt::format("value {}: the dataset was not finished", JsonValueText(complete)));
  const json& units = Field(j, file, "units");
  const json expected = UnitsJson();
  if (!units.is_object())
    Bad(file, "units", fmt::format("value {} is not an object", JsonValueText(units)));
  for (const auto& [key, value] : expected.items()) {
    if (!units.contains(key)) Bad(file, "units." + key, "missing");
    if (units.at(key) != value) {
      Bad(file, "units." + key,
          fmt::format("value {} (expected {})", JsonValueText(units.at(key)), value.dump()));
    }
  }
  const json& model = Field(j, file, "model");
  if (!model.is_object() || !model.contains("name") || !model.at("name").is_string()) {
    Bad(file, "model.name", "missing or not a string");
  }
  m.model.name = model.at("name").get<std::string>();
  m.model.file = StringField(model, file, "model", "file", false);
  m.model.kind = KindOf(j, model, file);
  const json& imus = Field(j, file, "imus");
  if (!imus.is_array() || imus.empty()) Bad(file, "imus", "must be a non-empty array");
  std::set<std::string> imu_names;
  for (std::size_t i = 0; i < imus.size(); ++i) {
    const std::string where = fmt::format("imus[{}].name", i);
    if (!imus[i].is_object() || !imus[i].contains("name") || !imus[i].at("name").is_string()) {
      Bad(file, where, "missing or not a string");
    }
    const std::string name = imus[i].at("name").get<std::string>();
    if (!PlainName(name))
      Bad(file, where, fmt::format("value \"{}\" is not a plain file name", Shown(name)));
    if (!imu_names.insert(name).second)
      Bad(file, where, fmt::format("value \"{}\" appears twice", Shown(name)));
    ImuInfo imu;
    imu.name = name;
    m.imus.push_back(imu);
  }
  m.storage = ReadStorage(j, m.dir, file);
  std::unique_ptr<Hdf5Reader> hdf5;
  if (m.storage.format == StorageFormat::kHdf5) hdf5 = std::make_unique<Hdf5Reader>(m.storage.file);
  const json& trials = Field(j, file, "trials");
  if (!trials.is_array() || trials.empty()) Bad(file, "trials", "must be a non-empty array");
  // Trials and calibration recordings share one id space (both name folders of one dataset).
  std::set<std::string> ids;
  if (j.contains("calibrations")) {
    const json& cals = j.at("calibrations");
    if (!cals.is_array())
      Bad(file, "calibrations", fmt::format("value {} is not an array", JsonValueText(cals)));
    for (std::size_t i = 0; i < cals.size(); ++i) {
      m.calibrations.push_back(ParseRecording(cals[i], fmt::format("calibrations[{}]", i),
                                              "calibrations", i, m, hdf5.get(), &ids));
    }
  }
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const std::string where = fmt::format("trials[{}]", i);
    TrialInfo info = ParseRecording(trials[i], where, "trials", i, m, hdf5.get(), &ids);
    if (trials[i].contains("calibration")) {
      const json& c = trials[i].at("calibration");
      if (!c.is_object())
        Bad(file, where + ".calibration",
            fmt::format("value {} is not an object", JsonValueText(c)));
      for (const char* key : {"pre", "post"}) {
        const std::string field = where + ".calibration." + key;
        if (!c.contains(key) || !c.at(key).is_string()) Bad(file, field, "missing or not a string");
        const std::string id = c.at(key).get<std::string>();
        if (!m.CalibrationOf(id))
          Bad(file, field, fmt::format("value \"{}\" is not listed in calibrations", Shown(id)));
        (std::string(key) == "pre" ? info.calibration_pre : info.calibration_post) = id;
      }
    }
    m.trials.push_back(info);
  }
  ReadOptionalBlocks(j, file, imu_names, &m);
  return m;
}

bool IsTogetherPhase(const std::string& label) {
  return label.rfind("hip_abduction", 0) == 0 || label == kPhaseTogetherPre ||
         label == kPhaseTogetherPost;
}

const char* ToString(ModelKind kind) {
  switch (kind) {
    case ModelKind::kGimbal:
      return "gimbal";
    case ModelKind::kWalking:
      return "walking";
    case ModelKind::kRig:
      return "rig";
    case ModelKind::kOther:
      return "other";
  }
  return "other";
}

std::vector<std::string> Manifest::ImuNames() const {
  std::vector<std::string> names;
  for (const auto& imu : imus) names.push_back(imu.name);
  return names;
}

const TrialInfo* Manifest::CalibrationOf(const std::string& id) const {
  for (const TrialInfo& c : calibrations) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const Subject* Manifest::SubjectOf(const TrialInfo& trial) const {
  if (!trial.subject) return nullptr;
  for (const auto& s : subjects) {
    if (s.id == *trial.subject) return &s;
  }
  return nullptr;
}

void WritePhases(const fs::path& path, const std::vector<Phase>& phases) {
  std::ostringstream out;
  out << "phase,t_start_s,t_end_s\n";
  for (const auto& p : phases) {
    if (p.label.empty() || p.label.find_first_of(",\r\n") != std::string::npos) {
      throw std::invalid_argument(
          fmt::format("{}: phase label \"{}\" must be non-empty without commas or line breaks",
                      path.string(), p.label));
    }
    out << p.label << ',' << FormatNumber(p.t_start_s) << ',' << FormatNumber(p.t_end_s) << '\n';
  }
  WriteTextFile(path, out.str());
}

std::vector<Phase> ReadPhases(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw FormatError(fmt::format("{}: cannot open file", path.string()));
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "phase,t_start_s,t_end_s") {
    throw FormatError(
        fmt::format("{}:1: header '{}' is not 'phase,t_start_s,t_end_s'", path.string(), line));
  }
  std::vector<Phase> out;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::istringstream row(line);
    Phase p;
    std::string a, b;
    if (!std::getline(row, p.label, ',') || !std::getline(row, a, ',') || !std::getline(row, b)) {
      throw FormatError(
          fmt::format("{}:{}: row '{}' does not have 3 cells", path.string(), lineno, line));
    }
    if (!ParseNumber(a, &p.t_start_s) || !ParseNumber(b, &p.t_end_s) ||
        !std::isfinite(p.t_start_s) || !std::isfinite(p.t_end_s)) {
      throw FormatError(fmt::format("{}:{}: times '{}', '{}' are not finite numbers", path.string(),
                                    lineno, a, b));
    }
    if (!(p.t_end_s >= p.t_start_s)) {
      throw FormatError(fmt::format("{}:{}: phase '{}' ends ({}) before it starts ({})",
                                    path.string(), lineno, p.label, b, a));
    }
    out.push_back(p);
  }
  return out;
}

TrialData ReadTrial(const Manifest& manifest, const TrialInfo& trial) {
  return ReadTrial(manifest, trial, TrialParts::kAll);
}

TrialData ReadTrial(const Manifest& manifest, const TrialInfo& trial, TrialParts parts) {
  const bool all = parts == TrialParts::kAll;
  TrialData d;
  d.info = trial;
  const fs::path manifest_file = manifest.dir / "manifest.json";
  const TableStore tables = DatasetTables(manifest);
  const bool csv = tables.format() == StorageFormat::kCsv;
  for (const auto& imu : manifest.imus) {
    const std::string& name = imu.name;
    const std::string table = TrialTable(trial, name);
    d.imu[name] = tables.ReadImu(table);
    CheckImuTimes(manifest_file, trial, tables.Describe(table), csv, d.imu[name].imu.t_s);
    const std::string truth = TrialTable(trial, "truth_" + name);
    if (all && tables.Has(truth)) {
      TableRules rules;
      rules.required = TruthColumns();
      d.truth.emplace(name, tables.Read(truth, rules));
    }
  }
  const std::string angles = TrialTable(trial, "angles");
  const std::string omc_angles = TrialTable(trial, "omc_angles");
  const std::string encoders = TrialTable(trial, "encoders");
  const std::string phases = TrialTable(trial, "phases");
  if (all && tables.Has(angles)) d.angles = tables.Read(angles);
  if (all && tables.Has(omc_angles)) d.omc_angles = tables.Read(omc_angles);
  if (all && tables.Has(encoders)) d.encoders = tables.Read(encoders);
  if (tables.Has(phases)) d.phases = tables.ReadPhases(phases);
  return d;
}

StagedDir::StagedDir(fs::path final_dir, bool overwrite)
    : final_(WithoutTrailingSlash(std::move(final_dir))), lock_(final_) {
  if (fs::exists(final_) && !overwrite) {
    throw IoError(
        fmt::format("{}: already exists (pass --overwrite to replace it)", final_.string()));
  }
  staging_ = final_;
  staging_ += ".partial";
  std::error_code ec;
  fs::remove_all(staging_, ec);  // left over from an interrupted run
  if (ec)
    throw IoError(fmt::format("{}: cannot remove the leftover of an earlier run: {}",
                              staging_.string(), ec.message()));
  if (final_.has_parent_path()) fs::create_directories(final_.parent_path(), ec);
  {
    std::lock_guard<std::mutex> lock(detail::StagingMutex());
    if (!fs::create_directories(staging_, ec) || ec) {
      throw IoError(fmt::format("{}: cannot create directory: {}", staging_.string(),
                                ec ? ec.message() : "it appeared meanwhile (another run?)"));
    }
    detail::StagingDirs().insert(staging_);
  }
}

StagedDir::~StagedDir() {
  if (!committed_) {
    std::lock_guard<std::mutex> lock(detail::StagingMutex());
    std::error_code ec;
    fs::remove_all(staging_, ec);
    detail::StagingDirs().erase(staging_);
  }
}

void StagedDir::Commit() {
  // With the lock held, an interrupt cleanup (dataset/interrupt.h) runs before or after the whole
  // commit.
  std::lock_guard<std::mutex> lock(detail::StagingMutex());
  std::error_code ec;
  if (fs::exists(final_)) {
    fs::remove_all(final_, ec);
    if (ec) throw IoError(fmt::format("{}: cannot replace: {}", final_.string(), ec.message()));
  }
  fs::rename(staging_, final_, ec);
  if (ec)
    throw IoError(fmt::format("{}: cannot move into place: {}", final_.string(), ec.message()));
  detail::StagingDirs().erase(staging_);
  committed_ = true;
}

void WriteTextFile(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += fmt::format(".tmp{}", static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(fmt::format("{}: cannot create file", tmp.string()));
    out << text;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignore;
      fs::remove(tmp, ignore);
      throw IoError(fmt::format("{}: write failed", tmp.string()));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw IoError(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  }
}

void WriteJsonFile(const fs::path& path, const json& j) { WriteTextFile(path, j.dump(2) + "\n"); }

}  // namespace dataset
