// kind: rig, read from its scenario blocks (motion, imus, pairs, phases, score_phases) and checked
// against its model and motion through simgen/scenario/rig_model.h: the reader itself never touches
// MuJoCo.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "dataset/json_values.h"
#include "rfu/units.h"
#include "scenario/read_helpers.h"
#include "simgen/core/error.h"
#include "simgen/motion/bvh.h"
#include "simgen/motion/mot_file.h"
#include "simgen/scenario/rig_model.h"
#include "simgen/scenario/scenario_fields.h"

namespace simgen::detail {
namespace fs = std::filesystem;
namespace {

// A .mot file through the scenario's column map, as a motion table of the model: every column
// either drives a hinge (<joint>_deg, degrees whatever the file's unit) or slide (<joint>_m) joint,
// or is listed in motion.ignore.
dataset::Table MappedMot(const Scenario& s, const RigModelView& model, const Fields& mot) {
  const RigSpec& rig = s.As<RigSpec>();
  const MotTable mt = ReadMotTable(rig.mot_file);
  dataset::Table t;
  t.path = rig.mot_file;
  t.columns = {"t_s"};
  const double t0 = mt.values[0].front();
  std::vector<double> time = mt.values[0];
  for (auto& v : time) v -= t0;
  t.values.push_back(time);
  const MotUnits units =
      ResolveMotUnits(rig.mot_file, mt, {rig.mot_in_degrees, {}}, mot.Path("in_degrees"));
  // Every column neither mapped nor ignored, at once, with the line that ignores them.
  std::vector<std::string> unmapped;
  for (std::size_t c = 1; c < mt.columns.size(); ++c) {
    const std::string& col = mt.columns[c];
    const bool ignored =
        std::find(rig.mot_ignore.begin(), rig.mot_ignore.end(), col) != rig.mot_ignore.end();
    if (!ignored && !rig.mot_columns.count(col)) unmapped.push_back(col);
  }
  if (!unmapped.empty()) {
    std::vector<std::string> all = rig.mot_ignore;
    all.insert(all.end(), unmapped.begin(), unmapped.end());
    mot.Fail(
        mot.Path("columns"), unmapped.front(),
        fmt::format("{} of {} neither mapped to a joint nor listed in motion.ignore ({}); to "
                    "leave them out: `ignore: [{}]`",
                    unmapped.size() == 1 ? "a column" : fmt::format("{} columns", unmapped.size()),
                    rig.mot_file.filename().string(), Names(unmapped), Names(all)));
  }
  for (std::size_t i = 0; i < rig.mot_ignore.size(); ++i) {
    if (std::find(mt.columns.begin() + 1, mt.columns.end(), rig.mot_ignore[i]) ==
        mt.columns.end()) {
      mot.Fail(fmt::format("{}[{}]", mot.Path("ignore"), i), rig.mot_ignore[i],
               fmt::format("{} has no such column", rig.mot_file.filename().string()));
    }
  }
  std::set<std::string> used;
  for (std::size_t c = 1; c < mt.columns.size(); ++c) {
    const std::string& col = mt.columns[c];
    if (std::find(rig.mot_ignore.begin(), rig.mot_ignore.end(), col) != rig.mot_ignore.end())
      continue;
    const auto it = rig.mot_columns.find(col);
    const RigJointType type = model.JointType(it->second);
    const std::string where = mot.Path("columns." + col);
    if (type == RigJointType::kNone)
      mot.Fail(where, it->second,
               fmt::format("no joint of that name in {}", s.model.filename().string()));
    if (type != RigJointType::kHinge && type != RigJointType::kSlide)
      mot.Fail(where, it->second, "a .mot column drives a hinge or slide joint");
    if (!used.insert(it->second).second) mot.Fail(where, it->second, "is driven by two columns");
    const double sign = rig.mot_signs.count(col) ? rig.mot_signs.at(col) : 1.0;
    std::vector<double> v = mt.values[c];
    // A slide as the file gives it, or relative to its first row where the scenario says so.
    const double x0 =
        type == RigJointType::kSlide && rig.mot_translations == "relative" ? v.front() : 0.0;
    for (auto& x : v)
      x = sign * (type == RigJointType::kSlide ? x - x0 : units.in_degrees ? x : rfu::RadToDeg(x));
    t.columns.push_back(it->second + (type == RigJointType::kHinge ? "_deg" : "_m"));
    t.values.push_back(std::move(v));
  }
  for (const auto& [col, joint] : rig.mot_columns) {
    if (std::find(mt.columns.begin(), mt.columns.end(), col) == mt.columns.end()) {
      mot.Fail(mot.Path("columns." + col), joint,
               fmt::format("{} has no column '{}'", rig.mot_file.filename().string(), col));
    }
  }
  return t;
}

}  // namespace

// kind: rig. The model is loaded here, so that a site or joint that does not exist is reported with
// the scenario's field; the motion file is read (and checked against the model's joints) here too.
void ReadRig(Fields& top, Scenario& s) {
  RigSpec& rig = s.As<RigSpec>();
  std::error_code ec;
  Fields mot = top.Sub("motion");
  const bool bvh = mot.Has("bvh");
  if (bvh) {
    if (mot.Has("file")) mot.Fail(mot.Path("file"), "", "give motion.file or motion.bvh, not both");
    if (top.Has("model"))
      top.Fail("model", "", "a rig built from motion.bvh takes no model (the BVH defines it)");
    const std::string file = mot.String("bvh", "");
    const fs::path p(file);
    rig.bvh_file = p.is_absolute() ? p : fs::absolute(s.file).parent_path() / p;
    if (!fs::is_regular_file(rig.bvh_file, ec))
      mot.Fail(mot.Path("bvh"), file, "file does not exist");
    rig.bvh_unit_m = mot.Number("bvh_length_unit_m", rig.bvh_unit_m, 1e-6, 1e3);
    s.model = rig.bvh_file;
  } else if (mot.Has("mot")) {
    if (mot.Has("file")) mot.Fail(mot.Path("file"), "", "give motion.file or motion.mot, not both");
    const std::string file = mot.String("mot", "");
    const fs::path p(file);
    rig.mot_file = p.is_absolute() ? p : fs::absolute(s.file).parent_path() / p;
    if (!fs::is_regular_file(rig.mot_file, ec))
      mot.Fail(mot.Path("mot"), file, "file does not exist");
    Fields cols = mot.Sub("columns");
    for (const auto& k : cols.Keys()) rig.mot_columns[k] = cols.String(k, "");
    cols.Finish();
    Fields signs = mot.Sub("signs");
    for (const auto& k : signs.Keys()) {
      const double v = signs.Number(k, 1.0, -1.0, 1.0);
      if (std::abs(v) != 1.0) signs.Fail(signs.Path(k), fmt::format("{}", v), "must be 1 or -1");
      if (!rig.mot_columns.count(k))
        signs.Fail(signs.Path(k), "", "is not a column of motion.columns");
      rig.mot_signs[k] = v;
    }
    signs.Finish();
    if (mot.Has("in_degrees"))
      rig.mot_in_degrees = mot.String("in_degrees", "", {"yes", "no"}) == "yes";
    rig.mot_translations =
        mot.String("translations", rig.mot_translations, {"relative", "absolute"});
    if (const YAML::Node ig = mot.Get("ignore")) {
      if (!ig.IsSequence()) mot.Fail(mot.Path("ignore"), "", "must be a list of .mot column names");
      for (const auto& v : ig) rig.mot_ignore.push_back(v.IsScalar() ? v.Scalar() : "");
    }
    if (!fs::is_regular_file(s.model, ec))
      top.Fail("model", s.model.string(), "is not a file (an MJCF model)");
  } else {
    if (!mot.Has("file")) {
      mot.Fail(
          mot.Path("file"), "",
          "missing: the motion CSV (t_s, then one column per joint), motion.mot or motion.bvh");
    }
    const std::string file = mot.String("file", "");
    const fs::path p(file);
    rig.motion_file = p.is_absolute() ? p : fs::absolute(s.file).parent_path() / p;
    if (!fs::is_regular_file(rig.motion_file, ec))
      mot.Fail(mot.Path("file"), file, "file does not exist");
    if (!fs::is_regular_file(s.model, ec))
      top.Fail("model", s.model.string(), "is not a file (an MJCF model)");
  }
  mot.Finish();
  std::shared_ptr<const Bvh> hierarchy;
  if (bvh) hierarchy = std::make_shared<const Bvh>(ReadBvh(rig.bvh_file));
  std::vector<std::string> imu_names;
  for (Fields f : top.Items("imus")) {
    RigImu imu;
    imu.name = PlainString(f, "name", "", true);
    if (std::find(imu_names.begin(), imu_names.end(), imu.name) != imu_names.end()) {
      f.Fail(f.Path("name"), imu.name, "appears twice");
    }
    if (imu.name.rfind("truth_", 0) == 0 || imu.name == "angles" || imu.name == "omc_angles" ||
        imu.name == "phases" || imu.name == "encoders") {
      f.Fail(f.Path("name"), imu.name, "is the name of another file of a trial");
    }
    if (bvh) {
      // On a BVH segment: the site is made where the scenario says.
      if (!f.Has("segment"))
        f.Fail(f.Path("segment"), "", "missing: the BVH joint whose segment carries the IMU");
      imu.segment = f.String("segment", "");
      if (hierarchy->Find(imu.segment) < 0) {
        std::vector<std::string> names;
        for (const auto& j : hierarchy->joints) names.push_back(j.name);
        f.Fail(f.Path("segment"), imu.segment,
               fmt::format("no joint of that name in {} (joints: {})",
                           rig.bvh_file.filename().string(), Names(names)));
      }
      imu.offset_m = f.Vector("offset_m", rfu::Vec3::Zero(), -100.0, 100.0);
      if (const YAML::Node q = f.Get("q_SB")) {
        if (!q.IsSequence() || q.size() != 4)
          f.Fail(f.Path("q_SB"), "", "must be a quaternion [w, x, y, z]");
        double v[4] = {0, 0, 0, 0};
        for (std::size_t i = 0; i < 4; ++i) {
          if (!q[i].IsScalar() || !YAML::convert<double>::decode(q[i], v[i]) ||
              !std::isfinite(v[i])) {
            f.Fail(fmt::format("{}[{}]", f.Path("q_SB"), i), q[i].IsScalar() ? q[i].Scalar() : "",
                   "must be a finite number");
          }
        }
        const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
        if (!(norm > 1e-6)) f.Fail(f.Path("q_SB"), "", "must not be zero");
        imu.q_SB = rfu::QuatFromWxyz(v[0], v[1], v[2], v[3]);
      }
      imu.site = BvhSiteName(imu.name);
    } else {
      imu.site = f.String("site", imu.name);
    }
    f.Finish();
    imu_names.push_back(imu.name);
    rig.imus.push_back(imu);
  }
  if (rig.imus.empty()) top.Fail("imus", "", "missing: a rig needs at least one IMU");
  if (bvh) {
    std::vector<BvhImu> imus;
    for (const RigImu& i : rig.imus) imus.push_back({i.name, i.segment, i.offset_m, i.q_SB});
    rig.model_xml = BvhModelXml(*hierarchy, rig.bvh_unit_m, imus, rig.bvh_file.stem().string());
    rig.motion_table =
        std::make_shared<const dataset::Table>(BvhMotionTable(*hierarchy, rig.bvh_unit_m));
  }
  std::unique_ptr<RigModelView> model;
  try {
    model = OpenRigModel(s);
  } catch (const ModelError& e) {
    top.Fail(bvh ? "motion.bvh" : "model", s.model.string(), e.what());
  }
  if (!rig.mot_file.empty())
    rig.motion_table = std::make_shared<const dataset::Table>(MappedMot(s, *model, mot));
  const std::vector<std::string> sites = model->SiteNames();
  for (std::size_t k = 0; k < rig.imus.size(); ++k) {
    const RigImu& imu = rig.imus[k];
    if (std::find(sites.begin(), sites.end(), imu.site) == sites.end()) {
      top.Fail(fmt::format("imus[{}].site", k), imu.site,
               fmt::format("no site of that name in {} (sites: {})", s.model.filename().string(),
                           sites.empty() ? "none" : Names(sites)));
    }
  }
  {
    const double motion_s = model->MotionDuration_s(s);
    const std::string source = (bvh                     ? rig.bvh_file
                                : !rig.mot_file.empty() ? rig.mot_file
                                                        : rig.motion_file)
                                   .filename()
                                   .string();
    if (!top.Has("duration_s")) {
      s.duration_s = motion_s;
    } else if (s.duration_s > motion_s + 1e-9) {
      top.Fail("duration_s", fmt::format("{}", s.duration_s),
               fmt::format("exceeds the motion's length ({} s in {})", motion_s, source));
    }
  }
  std::vector<std::string> joints;
  for (Fields f : top.Items("pairs")) {
    RigPair pair;
    pair.joint = PlainString(f, "joint", "", true);
    if (std::find(joints.begin(), joints.end(), pair.joint) != joints.end())
      f.Fail(f.Path("joint"), pair.joint, "appears twice");
    for (auto [key, member] :
         {std::pair{"proximal", &pair.proximal}, std::pair{"distal", &pair.distal}}) {
      if (!f.Has(key)) f.Fail(f.Path(key), "", "missing (an IMU name)");
      *member = f.String(key, "");
      if (std::find(imu_names.begin(), imu_names.end(), *member) == imu_names.end()) {
        f.Fail(f.Path(key), *member,
               fmt::format("names no IMU of the rig (imus: {})", Names(imu_names)));
      }
    }
    if (pair.proximal == pair.distal)
      f.Fail(f.Path("distal"), pair.distal, "is the proximal IMU too");
    const std::string seq = f.String("sequence", "ZXY");
    if (!rfu::ParseCardanSequence(seq, &pair.sequence)) {
      f.Fail(f.Path("sequence"), seq,
             fmt::format("must be one of: {}", rfu::CardanSequenceNames()));
    }
    if (const YAML::Node n = f.Get("axis_names")) {
      if (!n.IsSequence() || n.size() != 3)
        f.Fail(f.Path("axis_names"), "", "must be a list of 3 names");
      for (std::size_t i = 0; i < 3; ++i) {
        const std::string where = fmt::format("{}[{}]", f.Path("axis_names"), i);
        if (!n[i].IsScalar() || !PlainName(n[i].Scalar()) || !dataset::ValidUtf8(n[i].Scalar())) {
          f.Fail(where, n[i].IsScalar() ? n[i].Scalar() : "", "must be a plain name");
        }
        pair.axis_names[i] = n[i].Scalar();
        for (std::size_t k = 0; k < i; ++k) {
          if (pair.axis_names[k] == pair.axis_names[i])
            f.Fail(where, pair.axis_names[i], "appears twice");
        }
      }
    }
    if (const YAML::Node h = f.Get("hinge")) {
      bool v = false;
      if (!h.IsScalar() || !YAML::convert<bool>::decode(h, v)) {
        f.Fail(f.Path("hinge"), h.IsScalar() ? h.Scalar() : "", "must be true or false");
      }
      pair.hinge = v;
    }
    const rfu::Vec3 signs = f.Vector("signs", rfu::Vec3::Ones(), -1.0, 1.0);
    for (int i = 0; i < 3; ++i) {
      if (std::abs(signs[i]) != 1.0)
        f.Fail(fmt::format("{}[{}]", f.Path("signs"), i), fmt::format("{}", signs[i]),
               "must be 1 or -1");
      pair.signs[static_cast<std::size_t>(i)] = signs[i];
    }
    f.Finish();
    joints.push_back(pair.joint);
    rig.pairs.push_back(pair);
  }
  std::vector<std::string> labels;
  for (Fields f : top.Items("phases")) {
    RigPhase ph;
    ph.label = PlainString(f, "phase", "", true);
    ph.t_start_s = f.Number("t_start_s", 0.0, 0.0, s.duration_s);
    ph.t_end_s = f.Number("t_end_s", s.duration_s, 0.0, s.duration_s);
    if (!(ph.t_end_s > ph.t_start_s))
      f.Fail(f.Path("t_end_s"), fmt::format("{}", ph.t_end_s), "must be after t_start_s");
    f.Finish();
    labels.push_back(ph.label);
    rig.phases.push_back(ph);
  }
  // The calibration protocol: its fields, its joints on the model, and labels it owns.
  Fields cal = top.Sub("calibration");
  ReadTable(cal, RigCalibrationFields(), rig.calibration);
  for (const char* block : {"functional", "together"}) {
    Fields f = cal.Sub(block);
    std::map<std::string, double>& map =
        std::string(block) == "functional" ? rig.calibration.functional : rig.calibration.together;
    for (const auto& k : f.Keys()) {
      const double v = f.Number(k, 0.0, -180.0, 180.0);
      if (v == 0.0) f.Fail(f.Path(k), "0", "must be a peak in degrees, not 0");
      const RigJointType type = model->JointType(k);
      if (type == RigJointType::kNone) f.Fail(f.Path(k), "", "names no joint of the model");
      if (type == RigJointType::kSlide)
        f.Fail(f.Path(k), "", "is a slide joint: the protocol turns hinge, ball and free joints");
      map[k] = v;
    }
    f.Finish();
  }
  cal.Finish();
  if (rig.calibration.standard()) {
    const std::vector<std::string> own = {
        dataset::kPhaseStaticPre,  dataset::kPhaseFunctionalPre,  dataset::kPhaseTogetherPre,
        dataset::kPhaseToMotion,   dataset::kPhaseMotion,         dataset::kPhaseFromMotion,
        dataset::kPhaseStaticPost, dataset::kPhaseFunctionalPost, dataset::kPhaseTogetherPost};
    for (std::size_t i = 0; i < rig.phases.size(); ++i) {
      if (std::find(own.begin(), own.end(), rig.phases[i].label) != own.end()) {
        top.Fail(fmt::format("phases[{}].phase", i), rig.phases[i].label,
                 "is a phase of calibration.protocol: standard (choose another label)");
      }
    }
    labels.push_back(dataset::kPhaseMotion);
  } else if (!rig.calibration.functional.empty() || !rig.calibration.together.empty()) {
    top.Fail("calibration.protocol", rig.calibration.protocol,
             "calibration.functional and calibration.together need protocol: standard");
  }
  if (const YAML::Node n = top.Get("score_phases")) {
    if (!n.IsSequence()) top.Fail("score_phases", "", "must be a list of phase labels");
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string v = n[i].IsScalar() ? n[i].Scalar() : "";
      if (std::find(labels.begin(), labels.end(), v) == labels.end()) {
        top.Fail(fmt::format("score_phases[{}]", i), v,
                 fmt::format("names no phase of the scenario (phases: {})",
                             labels.empty() ? "none" : Names(labels)));
      }
      rig.score_phases.push_back(v);
    }
  }
  for (const auto& a : s.imu.attached) {
    if (std::find(imu_names.begin(), imu_names.end(), a.imu) == imu_names.end()) {
      top.Fail("imu.attached." + a.imu, "",
               fmt::format("no such IMU (the rig has {})", Names(imu_names)));
    }
  }
}

}  // namespace simgen::detail
