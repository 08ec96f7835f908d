#include "simgen/motion/bvh.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "rfu/units.h"
#include "simgen/core/error.h"

namespace simgen {
namespace fs = std::filesystem;
using rfu::Quat;
using rfu::Vec3;

int Bvh::Find(const std::string& joint) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint) return static_cast<int>(i);
  }
  return -1;
}

namespace {

// Whitespace-separated tokens with their line numbers.
class Tokens {
 public:
  explicit Tokens(const fs::path& file) : file_(file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ScenarioError(fmt::format("{}: cannot open the BVH file", file.string()));
    std::string line;
    std::size_t n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::istringstream s(line);
      std::string tok;
      while (s >> tok) tokens_.push_back({tok, n});
    }
    last_line_ = n;
  }
  bool Done() const { return pos_ >= tokens_.size(); }
  std::size_t Line() const { return Done() ? last_line_ : tokens_[pos_].line; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw ScenarioError(fmt::format("{}:{}: {}", file_.string(), Line(), dataset::OneLine(what)));
  }
  std::string Next(const char* expected) {
    if (Done()) Fail(fmt::format("the file ends where {} was expected", expected));
    return tokens_[pos_++].text;
  }
  void Expect(const std::string& word) {
    const std::string t = Next(("'" + word + "'").c_str());
    if (t != word) {
      --pos_;
      Fail(fmt::format("'{}' where '{}' was expected", dataset::Shown(t, 40), word));
    }
  }
  double Number(const char* what) {
    const std::string t = Next(what);
    double v = 0.0;
    if (!dataset::ParseNumber(t, &v) || !std::isfinite(v)) {
      --pos_;
      Fail(fmt::format("{}: value '{}' is not a finite number", what, dataset::Shown(t, 40)));
    }
    return v;
  }
  const std::string& Peek() const { return tokens_[pos_].text; }

 private:
  struct Token {
    std::string text;
    std::size_t line;
  };
  fs::path file_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::size_t last_line_ = 0;
};

Vec3 Offset(Tokens& t) {
  t.Expect("OFFSET");
  const double x = t.Number("OFFSET x"), y = t.Number("OFFSET y"), z = t.Number("OFFSET z");
  return {x, y, z};
}

void ReadJoint(Tokens& t, Bvh& bvh, int parent, std::set<std::string>& names) {
  BvhJoint j;
  j.parent = parent;
  j.name = t.Next("a joint name");
  if (j.name == "{") t.Fail("a joint needs a name before '{'");
  if (!names.insert(j.name).second)
    t.Fail(fmt::format("joint '{}' appears twice", dataset::Shown(j.name, 60)));
  t.Expect("{");
  j.offset = Offset(t);
  if (!t.Done() && t.Peek() == "CHANNELS") {
    t.Next("CHANNELS");
    const double n = t.Number("CHANNELS count");
    if (!(n >= 0 && n <= 6 && n == std::floor(n)))
      t.Fail(fmt::format("CHANNELS count {} is not 0..6", n));
    static const std::set<std::string> kKnown = {"Xposition", "Yposition", "Zposition",
                                                 "Xrotation", "Yrotation", "Zrotation"};
    for (int i = 0; i < static_cast<int>(n); ++i) {
      const std::string c = t.Next("a channel name");
      if (!kKnown.count(c))
        t.Fail(
            fmt::format("channel '{}' is not one of Xposition..Zrotation", dataset::Shown(c, 40)));
      j.channels.push_back(c);
    }
  }
  if (parent >= 0) {
    for (const auto& c : j.channels) {
      if (c.find("position") != std::string::npos) {
        t.Fail(fmt::format("joint '{}': position channels are supported on the root only", j.name));
      }
    }
  }
  j.first_channel = bvh.channels;
  bvh.channels += j.channels.size();
  const int index = static_cast<int>(bvh.joints.size());
  bvh.joints.push_back(j);
  for (;;) {
    const std::string k = t.Next("'JOINT', 'End Site' or '}'");
    if (k == "}") return;
    if (k == "JOINT") {
      ReadJoint(t, bvh, index, names);
    } else if (k == "End") {
      t.Expect("Site");
      t.Expect("{");
      const Vec3 o = Offset(t);
      t.Expect("}");
      bvh.joints[static_cast<std::size_t>(index)].end_sites.push_back(o);
    } else {
      t.Fail(fmt::format("'{}' where 'JOINT', 'End Site' or '}}' was expected (a broken hierarchy)",
                         dataset::Shown(k, 40)));
    }
  }
}

Quat AxisRotation(char axis, double deg) {
  const Vec3 a = axis == 'X' ? Vec3::UnitX() : axis == 'Y' ? Vec3::UnitY() : Vec3::UnitZ();
  return Quat(Eigen::AngleAxisd(rfu::DegToRad(deg), a));
}

// A joint's rotation in a frame: its rotation channels in the order listed.
Quat JointRotation(const BvhJoint& j, const std::vector<double>& frame) {
  Quat q = Quat::Identity();
  for (std::size_t c = 0; c < j.channels.size(); ++c) {
    if (j.channels[c][1] == 'r') q = q * AxisRotation(j.channels[c][0], frame[j.first_channel + c]);
  }
  return q.normalized();
}

bool Rotates(const BvhJoint& j) {
  for (const auto& c : j.channels) {
    if (c[1] == 'r') return true;
  }
  return false;
}

std::string Num(double v) { return fmt::format("{:.17g}", v); }
std::string Vec(const Vec3& v) {
  return fmt::format("{} {} {}", Num(v.x()), Num(v.y()), Num(v.z()));
}

}  // namespace

Bvh ReadBvh(const fs::path& file) {
  Tokens t(file);
  Bvh bvh;
  bvh.file = file;
  t.Expect("HIERARCHY");
  t.Expect("ROOT");
  std::set<std::string> names;
  ReadJoint(t, bvh, -1, names);
  t.Expect("MOTION");
  t.Expect("Frames:");
  const double n = t.Number("Frames");
  if (!(n >= 2 && n == std::floor(n) && n < 1e8))
    t.Fail(fmt::format("Frames: {}: needs a whole number >= 2", n));
  t.Expect("Frame");
  t.Expect("Time:");
  bvh.frame_time_s = t.Number("Frame Time");
  if (!(bvh.frame_time_s > 0.0))
    t.Fail(fmt::format("Frame Time: {}: must be > 0", bvh.frame_time_s));
  const auto frames = static_cast<std::size_t>(n);
  bvh.frames.reserve(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    std::vector<double> row(bvh.channels);
    for (std::size_t c = 0; c < bvh.channels; ++c) {
      if (t.Done()) {
        t.Fail(fmt::format(
            "frame {} of {} ends after {} of its {} values (or 'Frames:' says too many)", f + 1,
            frames, c, bvh.channels));
      }
      row[c] = t.Number("a frame value");
    }
    bvh.frames.push_back(std::move(row));
  }
  if (!t.Done())
    t.Fail(fmt::format("more values after the {} frames that 'Frames:' announces", frames));
  return bvh;
}

Quat WorldFromBvh() { return Quat(Eigen::AngleAxisd(rfu::kPi / 2.0, Vec3::UnitX())); }

std::string BvhSiteName(const std::string& imu) { return "imu_" + imu; }

std::string BvhModelXml(const Bvh& bvh, double unit_m, const std::vector<BvhImu>& imus,
                        const std::string& model_name) {
  std::string xml = fmt::format(
      "<!-- Generated by rfulab from {} (length unit {} m): W = the BVH frame turned +90 deg about "
      "X. -->\n"
      "<mujoco model=\"{}\">\n  <compiler angle=\"radian\"/>\n  <option gravity=\"0 0 -9.81\" "
      "magnetic=\"0 0 0\"/>\n"
      "  <default><geom density=\"1000\" contype=\"0\" conaffinity=\"0\"/></default>\n  "
      "<worldbody>\n",
      bvh.file.filename().string(), Num(unit_m), model_name);
  std::vector<std::vector<std::size_t>> children(bvh.joints.size());
  for (std::size_t i = 1; i < bvh.joints.size(); ++i)
    children[static_cast<std::size_t>(bvh.joints[i].parent)].push_back(i);
  const Quat q_WV = WorldFromBvh();  // V: the BVH file's frame
  // Depth-first, closing each body after its children.
  auto emit = [&](auto&& self, std::size_t i, int depth) -> void {
    const BvhJoint& j = bvh.joints[i];
    const std::string pad(static_cast<std::size_t>(2 * depth + 4), ' ');
    if (j.parent < 0) {
      xml += fmt::format(
          "{}<body name=\"{}\" pos=\"{}\" quat=\"{} {} {} {}\">\n{}  <freejoint name=\"{}\"/>\n",
          pad, j.name, Vec(q_WV * (unit_m * j.offset)), Num(q_WV.w()), Num(q_WV.x()), Num(q_WV.y()),
          Num(q_WV.z()), pad, j.name);
    } else {
      xml += fmt::format("{}<body name=\"{}\" pos=\"{}\">\n", pad, j.name, Vec(unit_m * j.offset));
      if (Rotates(j)) xml += fmt::format("{}  <joint name=\"{}\" type=\"ball\"/>\n", pad, j.name);
    }
    std::vector<Vec3> ends;
    for (const std::size_t c : children[i]) ends.push_back(unit_m * bvh.joints[c].offset);
    for (const Vec3& e : j.end_sites) ends.push_back(unit_m * e);
    bool geom = false;
    for (const Vec3& e : ends) {
      if (e.norm() < 1e-6) continue;
      xml += fmt::format("{}  <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\"/>\n", pad,
                         Vec(e), Num(std::max(0.005, 0.12 * e.norm())));
      geom = true;
    }
    if (!geom) xml += fmt::format("{}  <geom type=\"sphere\" size=\"0.03\"/>\n", pad);
    for (const BvhImu& imu : imus) {
      if (imu.segment != j.name) continue;
      const Quat q_BS = imu.q_SB.conjugate().normalized();
      xml += fmt::format("{}  <site name=\"{}\" pos=\"{}\" quat=\"{} {} {} {}\" size=\"0.01\"/>\n",
                         pad, BvhSiteName(imu.name), Vec(imu.offset_m), Num(q_BS.w()),
                         Num(q_BS.x()), Num(q_BS.y()), Num(q_BS.z()));
    }
    for (const std::size_t c : children[i]) self(self, c, depth + 1);
    xml += pad + "</body>\n";
  };
  emit(emit, 0, 0);
  xml += "  </worldbody>\n</mujoco>\n";
  return xml;
}

dataset::Table BvhMotionTable(const Bvh& bvh, double unit_m) {
  dataset::Table t;
  t.path = bvh.file;
  const BvhJoint& root = bvh.joints.front();
  t.columns = {"t_s"};
  for (const char* s : {"_x_m", "_y_m", "_z_m", "_qw", "_qx", "_qy", "_qz"})
    t.columns.push_back(root.name + s);
  std::vector<std::size_t> rotating;
  for (std::size_t i = 1; i < bvh.joints.size(); ++i) {
    if (!Rotates(bvh.joints[i])) continue;
    rotating.push_back(i);
    for (const char* s : {"_qw", "_qx", "_qy", "_qz"}) t.columns.push_back(bvh.joints[i].name + s);
  }
  t.values.assign(t.columns.size(), std::vector<double>(bvh.frames.size()));
  const Quat q_WV = WorldFromBvh();  // V: the BVH file's frame
  for (std::size_t f = 0; f < bvh.frames.size(); ++f) {
    const std::vector<double>& frame = bvh.frames[f];
    std::size_t c = 0;
    t.values[c++][f] = static_cast<double>(f) * bvh.frame_time_s;
    Vec3 p_V = root.offset;  // the root's position in the BVH frame [file unit]
    for (std::size_t k = 0; k < root.channels.size(); ++k) {
      const std::string& ch = root.channels[k];
      if (ch[1] == 'p') p_V[ch[0] - 'X'] += frame[root.first_channel + k];
    }
    const Vec3 p_W = q_WV * (unit_m * p_V);
    const Quat q_W_root = (q_WV * JointRotation(root, frame)).normalized();
    for (const double v :
         {p_W.x(), p_W.y(), p_W.z(), q_W_root.w(), q_W_root.x(), q_W_root.y(), q_W_root.z()}) {
      t.values[c++][f] = v;
    }
    for (const std::size_t i : rotating) {
      const Quat r = JointRotation(bvh.joints[i], frame);  // the segment in its parent
      for (const double v : {r.w(), r.x(), r.y(), r.z()}) t.values[c++][f] = v;
    }
  }
  return t;
}

}  // namespace simgen
