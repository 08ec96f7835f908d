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

// `j` is a string naming one of the manifest's IMUs.
void ImuRef(const json& j, const fs::path& file, const std::string& field,
            const std::set<std::string>& imus) {
  if (!j.is_string()) Bad(file, field, fmt::format("value {} is not a string", JsonValueText(j)));
  if (!imus.count(j.get<std::string>()))
    Bad(file, field, fmt::format("value {} is not one of the manifest's imus", JsonValueText(j)));
}

// The optional blocks readers of a dataset rely on (docs/dataset_format.md): the gimbal geometry,
// the joint pairs, the IMUs' lateral hints and the subjects' true mountings.
void CheckOptionalBlocks(const json& j, const fs::path& file, const std::set<std::string>& imus) {
  const json& imu_list = j.at("imus");
  for (std::size_t i = 0; i < imu_list.size(); ++i) {
    if (imu_list[i].contains("lateral_hint_S")) {
      NumberArray(imu_list[i].at("lateral_hint_S"), file, fmt::format("imus[{}].lateral_hint_S", i),
                  3);
    }
  }
  if (j.contains("gimbal")) {
    const json& g = j.at("gimbal");
    if (!g.is_object())
      Bad(file, "gimbal", fmt::format("value {} is not an object", JsonValueText(g)));
    if (!g.contains("joint") || !g.at("joint").is_string())
      Bad(file, "gimbal.joint", "missing or not a string");
    for (const char* f : {"proximal_imu", "distal_imu"}) {
      if (!g.contains(f)) Bad(file, std::string("gimbal.") + f, "missing");
      ImuRef(g.at(f), file, std::string("gimbal.") + f, imus);
    }
    if (!g.contains("q_S3S2_null")) Bad(file, "gimbal.q_S3S2_null", "missing");
    NumberArray(g.at("q_S3S2_null"), file, "gimbal.q_S3S2_null", 4);
    if (!g.contains("j2_S3")) Bad(file, "gimbal.j2_S3", "missing");
    NumberArray(g.at("j2_S3"), file, "gimbal.j2_S3", 3);
  }
  if (j.contains("pairs")) {
    const json& pairs = j.at("pairs");
    if (!pairs.is_array() || pairs.empty()) Bad(file, "pairs", "must be a non-empty array");
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const std::string where = fmt::format("pairs[{}]", i);
      const json& p = pairs[i];
      if (!p.is_object())
        Bad(file, where, fmt::format("value {} is not an object", JsonValueText(p)));
      if (!p.contains("joint") || !p.at("joint").is_string())
        Bad(file, where + ".joint", "missing or not a string");
      for (const char* f : {"proximal", "distal"}) {
        if (!p.contains(f)) Bad(file, where + "." + f, "missing");
        ImuRef(p.at(f), file, where + "." + f, imus);
      }
    }
  }
  if (j.contains("subjects")) {
    const json& subjects = j.at("subjects");
    if (!subjects.is_array())
      Bad(file, "subjects", fmt::format("value {} is not an array", JsonValueText(subjects)));
    for (std::size_t i = 0; i < subjects.size(); ++i) {
      const std::string where = fmt::format("subjects[{}]", i);
      const json& sj = subjects[i];
      if (!sj.is_object() || !sj.contains("id") || !sj.at("id").is_string())
        Bad(file, where + ".id", "missing or not a string");
      if (!sj.contains("mountings")) continue;
      const json& mountings = sj.at("mountings");
      if (!mountings.is_object())
        Bad(file, where + ".mountings",
            fmt::format("value {} is not an object", JsonValueText(mountings)));
      for (const auto& [imu, mount] : mountings.items()) {
        const std::string at = where + ".mountings." + Shown(imu);
        if (!mount.is_object() || !mount.contains("q_SB")) Bad(file, at + ".q_SB", "missing");
        NumberArray(mount.at("q_SB"), file, at + ".q_SB", 4);
      }
    }
  }
}

// Checks one IMU file's times against what the manifest says about the trial.
void CheckImuTimes(const fs::path& manifest_file, const TrialInfo& trial, const fs::path& csv,
                   const std::vector<double>& t) {
  if (trial.imu_sample_period_s > 0.0) {
    const double max_step = kMaxStepInPeriods * trial.imu_sample_period_s;
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (t[i] - t[i - 1] > max_step) {
        throw FormatError(fmt::format(
            "{}:{}: column 't_s': value '{}': a gap of {} s after {} (more than {} "
            "sample periods of {} s, {} field 'trials[{}].imu_sample_period_s')",
            csv.string(), i + 2, FormatNumber(t[i]), FormatNumber(t[i] - t[i - 1]),
            FormatNumber(t[i - 1]), kMaxStepInPeriods, FormatNumber(trial.imu_sample_period_s),
            manifest_file.filename().string(), trial.index));
      }
    }
  }
  if (trial.imu_samples && t.size() != *trial.imu_samples) {
    throw FormatError(fmt::format(
        "{}: {} data rows, but {} field 'trials[{}].imu_samples' has value {} "
        "(a truncated or extended file)",
        csv.string(), t.size(), manifest_file.string(), trial.index, *trial.imu_samples));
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
  m.model = model.at("name").get<std::string>();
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
    m.imus.push_back(name);
  }
  const json& trials = Field(j, file, "trials");
  if (!trials.is_array() || trials.empty()) Bad(file, "trials", "must be a non-empty array");
  std::set<std::string> trial_ids;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const std::string where = fmt::format("trials[{}]", i);
    const json& t = trials[i];
    if (!t.is_object() || !t.contains("id") || !t.at("id").is_string())
      Bad(file, where + ".id", "missing or not a string");
    TrialInfo info;
    info.index = i;
    info.id = t.at("id").get<std::string>();
    if (!PlainName(info.id)) {
      Bad(file, where + ".id",
          fmt::format("value \"{}\" is not a plain folder name", Shown(info.id)));
    }
    if (!trial_ids.insert(info.id).second) {
      Bad(file, where + ".id", fmt::format("value \"{}\" appears twice", Shown(info.id)));
    }
    info.dir = m.dir / "trials" / info.id;
    if (!t.contains("duration_s") || !t.at("duration_s").is_number() ||
        !(t.at("duration_s").get<double>() > 0)) {
      Bad(file, where + ".duration_s", "missing or not a positive number");
    }
    info.duration_s = t.at("duration_s").get<double>();
    if (t.contains("subject") && !t.at("subject").is_string()) {
      Bad(file, where + ".subject",
          fmt::format("value {} is not a string", JsonValueText(t.at("subject"))));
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
    if (!fs::is_directory(info.dir))
      Bad(file, where + ".id", fmt::format("trial folder {} is missing", info.dir.string()));
    for (const auto& imu : m.imus) {
      if (!fs::exists(info.dir / (imu + ".csv"))) {
        Bad(file, where, fmt::format("file {} is missing", (info.dir / (imu + ".csv")).string()));
      }
    }
    m.trials.push_back(info);
  }
  CheckOptionalBlocks(j, file, imu_names);
  return m;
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
  TrialData d;
  d.info = trial;
  const fs::path manifest_file = manifest.dir / "manifest.json";
  for (const auto& name : manifest.imus) {
    const fs::path csv = trial.dir / (name + ".csv");
    d.imu[name] = ReadImuCsv(csv);
    CheckImuTimes(manifest_file, trial, csv, d.imu[name].imu.t_s);
    const fs::path truth = trial.dir / ("truth_" + name + ".csv");
    if (fs::exists(truth)) {
      TableRules rules;
      rules.required = TruthColumns();
      d.truth.emplace(name, ReadTable(truth, rules));
    }
  }
  if (fs::exists(trial.dir / "angles.csv")) d.angles = ReadTable(trial.dir / "angles.csv");
  if (fs::exists(trial.dir / "encoders.csv")) d.encoders = ReadTable(trial.dir / "encoders.csv");
  if (fs::exists(trial.dir / "phases.csv")) d.phases = ReadPhases(trial.dir / "phases.csv");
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
