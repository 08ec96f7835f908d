#include "dataset/dataset.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "rfulab/version.h"

namespace dataset {
namespace fs = std::filesystem;
using nlohmann::json;

json UnitsJson() {
  return {{"time", "s"},           {"angular_rate", "rad/s"}, {"specific_force", "m/s^2"},
          {"magnetic_field", "uT"}, {"position", "m"},        {"angle", "deg"}};
}

json ConventionsJson() {
  return {{"world_frame", "ENU (x East, y North, z Up); gravity g_W = (0, 0, -9.81) m/s^2"},
          {"quaternion", "Hamilton, scalar first [w, x, y, z]; q_AB maps B coordinates into A"},
          {"sensor_frame", "IMU site frame of the model"},
          {"gyroscope", "w_WS_S"},
          {"accelerometer", "specific force q_WS* (a_WSo_W - g_W)"},
          {"magnetometer", "q_WS* m_W(p_WoSo_W)"},
          {"joint_angles", "ISB: q_BpBd decomposed Z, X', Y''; hip/knee/ankle flexion, adduction, "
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

}  // namespace

Manifest ReadManifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  if (!fs::is_directory(dir)) throw FormatError(fmt::format("{}: not a directory", dir.string()));
  std::ifstream in(file);
  if (!in) {
    throw FormatError(fmt::format("{}: no manifest (not a dataset, or an incomplete one)", file.string()));
  }
  Manifest m;
  m.dir = fs::absolute(dir);
  try {
    m.json = json::parse(in);
  } catch (const json::parse_error& e) {
    throw FormatError(fmt::format("{}: malformed JSON: {}", file.string(), e.what()));
  }
  const json& j = m.json;
  const json& format = Field(j, file, "format");
  if (format != kFormatName) Bad(file, "format", fmt::format("value {} is not \"{}\"", format.dump(), kFormatName));
  const json& version = Field(j, file, "format_version");
  if (!version.is_number_integer() || version != kFormatVersion) {
    Bad(file, "format_version",
        fmt::format("value {} is not supported (this reader reads version {})", version.dump(), kFormatVersion));
  }
  const json& complete = Field(j, file, "complete");
  if (complete != true) Bad(file, "complete", fmt::format("value {}: the dataset was not finished", complete.dump()));
  const json& units = Field(j, file, "units");
  const json expected = UnitsJson();
  for (const auto& [key, value] : expected.items()) {
    if (!units.contains(key)) Bad(file, "units." + key, "missing");
    if (units.at(key) != value) {
      Bad(file, "units." + key, fmt::format("value {} (expected {})", units.at(key).dump(), value.dump()));
    }
  }
  const json& model = Field(j, file, "model");
  if (!model.is_object() || !model.contains("name") || !model.at("name").is_string()) {
    Bad(file, "model.name", "missing or not a string");
  }
  m.model = model.at("name").get<std::string>();
  const json& imus = Field(j, file, "imus");
  if (!imus.is_array() || imus.empty()) Bad(file, "imus", "must be a non-empty array");
  for (std::size_t i = 0; i < imus.size(); ++i) {
    if (!imus[i].contains("name") || !imus[i].at("name").is_string()) {
      Bad(file, fmt::format("imus[{}].name", i), "missing or not a string");
    }
    m.imus.push_back(imus[i].at("name").get<std::string>());
  }
  const json& trials = Field(j, file, "trials");
  if (!trials.is_array() || trials.empty()) Bad(file, "trials", "must be a non-empty array");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const std::string where = fmt::format("trials[{}]", i);
    const json& t = trials[i];
    if (!t.contains("id") || !t.at("id").is_string()) Bad(file, where + ".id", "missing or not a string");
    TrialInfo info;
    info.id = t.at("id").get<std::string>();
    if (info.id.empty() || info.id == "." || info.id == ".." || info.id.find_first_of("/\\") != std::string::npos) {
      Bad(file, where + ".id", fmt::format("value \"{}\" is not a plain folder name", info.id));
    }
    for (const auto& seen : m.trials) {
      if (seen.id == info.id) Bad(file, where + ".id", fmt::format("value \"{}\" appears twice", info.id));
    }
    info.dir = m.dir / "trials" / info.id;
    if (!t.contains("duration_s") || !t.at("duration_s").is_number() || !(t.at("duration_s").get<double>() > 0)) {
      Bad(file, where + ".duration_s", "missing or not a positive number");
    }
    info.duration_s = t.at("duration_s").get<double>();
    if (!fs::is_directory(info.dir)) Bad(file, where + ".id", fmt::format("trial folder {} is missing", info.dir.string()));
    for (const auto& imu : m.imus) {
      if (!fs::exists(info.dir / (imu + ".csv"))) {
        Bad(file, where, fmt::format("file {} is missing", (info.dir / (imu + ".csv")).string()));
      }
    }
    m.trials.push_back(info);
  }
  return m;
}

void WritePhases(const fs::path& path, const std::vector<Phase>& phases) {
  std::ostringstream out;
  out << "phase,t_start_s,t_end_s\n";
  for (const auto& p : phases) {
    if (p.label.empty() || p.label.find_first_of(",\r\n") != std::string::npos) {
      throw std::invalid_argument(fmt::format("{}: phase label \"{}\" must be non-empty without commas or line breaks",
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
    throw FormatError(fmt::format("{}:1: header '{}' is not 'phase,t_start_s,t_end_s'", path.string(), line));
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
      throw FormatError(fmt::format("{}:{}: row '{}' does not have 3 cells", path.string(), lineno, line));
    }
    if (!ParseNumber(a, &p.t_start_s) || !ParseNumber(b, &p.t_end_s) || !std::isfinite(p.t_start_s) ||
        !std::isfinite(p.t_end_s)) {
      throw FormatError(fmt::format("{}:{}: times '{}', '{}' are not finite numbers", path.string(), lineno, a, b));
    }
    if (!(p.t_end_s >= p.t_start_s)) {
      throw FormatError(fmt::format("{}:{}: phase '{}' ends ({}) before it starts ({})", path.string(),
                                    lineno, p.label, b, a));
    }
    out.push_back(p);
  }
  return out;
}

TrialData ReadTrial(const Manifest& manifest, const TrialInfo& trial) {
  TrialData d;
  d.info = trial;
  for (const auto& name : manifest.imus) {
    d.imu[name] = ReadImuCsv(trial.dir / (name + ".csv"));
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

StagedDir::StagedDir(fs::path final_dir, bool overwrite) : final_(std::move(final_dir)) {
  if (final_.has_filename() == false) final_ = final_.parent_path();  // "out/" -> "out"
  if (fs::exists(final_) && !overwrite) {
    throw IoError(fmt::format("{}: already exists (pass --overwrite to replace it)", final_.string()));
  }
  staging_ = final_;
  staging_ += ".partial";
  std::error_code ec;
  fs::remove_all(staging_, ec);  // left over from an interrupted run
  if (final_.has_parent_path()) fs::create_directories(final_.parent_path(), ec);
  if (!fs::create_directories(staging_, ec) || ec) {
    throw IoError(fmt::format("{}: cannot create directory: {}", staging_.string(), ec.message()));
  }
}

StagedDir::~StagedDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDir::Commit() {
  std::error_code ec;
  if (fs::exists(final_)) {
    fs::remove_all(final_, ec);
    if (ec) throw IoError(fmt::format("{}: cannot replace: {}", final_.string(), ec.message()));
  }
  fs::rename(staging_, final_, ec);
  if (ec) throw IoError(fmt::format("{}: cannot move into place: {}", final_.string(), ec.message()));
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
