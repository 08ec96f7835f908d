#include "simgen/motion/rig_motion.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>

#include "dataset/csv.h"
#include "rfu/units.h"
#include "simgen/core/error.h"

namespace simgen {
namespace fs = std::filesystem;

namespace {

// What a column is to its joint.
enum class Role { kPos, kVel, kAcc, kX, kY, kZ, kQw, kQx, kQy, kQz };

struct Binding {
  int joint;
  Role role;
};

const char* TypeName(int type) {
  switch (type) {
    case mjJNT_FREE:
      return "free";
    case mjJNT_BALL:
      return "ball";
    case mjJNT_SLIDE:
      return "slide";
    default:
      return "hinge";
  }
}

// Every column name the model's joints take.
std::map<std::string, Binding> ColumnsOf(const mjModel* m) {
  std::map<std::string, Binding> out;
  for (int j = 0; j < m->njnt; ++j) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    if (!name || !*name) continue;  // an unnamed joint cannot be driven
    const std::string n = name;
    switch (m->jnt_type[j]) {
      case mjJNT_HINGE:
        out[n + "_deg"] = {j, Role::kPos}, out[n + "_deg_s"] = {j, Role::kVel},
                out[n + "_deg_s2"] = {j, Role::kAcc};
        break;
      case mjJNT_SLIDE:
        out[n + "_m"] = {j, Role::kPos}, out[n + "_m_s"] = {j, Role::kVel},
                out[n + "_m_s2"] = {j, Role::kAcc};
        break;
      case mjJNT_FREE:
        out[n + "_x_m"] = {j, Role::kX}, out[n + "_y_m"] = {j, Role::kY},
                out[n + "_z_m"] = {j, Role::kZ};
        [[fallthrough]];
      case mjJNT_BALL:
        out[n + "_qw"] = {j, Role::kQw}, out[n + "_qx"] = {j, Role::kQx},
                out[n + "_qy"] = {j, Role::kQy};
        out[n + "_qz"] = {j, Role::kQz};
        break;
      default:
        break;
    }
  }
  return out;
}

std::string JointList(const mjModel* m) {
  std::string s;
  for (int j = 0; j < m->njnt && j < 40; ++j) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", name ? name : "(unnamed)",
                     TypeName(m->jnt_type[j]));
  }
  return s.empty() ? "none" : s;
}

// vec(a* b) for quaternions stored w, x, y, z.
Eigen::Vector3d ConjProductVec(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const Eigen::Vector3d av(a[1], a[2], a[3]), bv(b[1], b[2], b[3]);
  return a[0] * bv - b[0] * av - av.cross(bv);
}

}  // namespace

RigMotion::RigMotion(const fs::path& file, const mjModel* m, const fs::path& model_file)
    : RigMotion(
          [&] {
            dataset::TableRules rules;
            rules.required = {"t_s"};
            rules.check_units = false;
            return dataset::ReadTable(file, rules);
          }(),
          m, model_file.filename().string()) {}

RigMotion::RigMotion(const dataset::Table& table, const mjModel* m, const std::string& model_name) {
  const fs::path& file = table.path;
  if (table.columns.empty() || table.columns.front() != "t_s") {
    throw ScenarioError(fmt::format("{}: column '{}': the first column must be t_s", file.string(),
                                    table.columns.empty() ? "" : table.columns.front()));
  }
  if (table.rows() < 2) {
    throw ScenarioError(
        fmt::format("{}: {} data rows: a motion needs at least 2", file.string(), table.rows()));
  }
  const std::map<std::string, Binding> known = ColumnsOf(m);
  // Per joint, the column of each role (-1: absent).
  std::map<int, std::map<Role, std::size_t>> groups;
  for (std::size_t c = 1; c < table.columns.size(); ++c) {
    const std::string& name = table.columns[c];
    const auto it = known.find(name);
    if (it == known.end()) {
      throw ScenarioError(
          fmt::format("{}: column '{}': names no joint of {} (hinge <joint>_deg, slide <joint>_m, "
                      "ball <joint>_qw.._qz, free <joint>_x_m, _y_m, _z_m, _qw.._qz; joints: {})",
                      file.string(), name, model_name, JointList(m)));
    }
    if (!groups[it->second.joint].emplace(it->second.role, c).second) {
      throw ScenarioError(fmt::format("{}: column '{}': appears twice", file.string(), name));
    }
  }
  std::vector<double> t = table.values.front();
  const double t0 = t.front();
  if (t0 != 0.0) {
    for (auto& v : t) v -= t0;
  }
  table_ = std::make_shared<SampledMotion>(std::move(t));
  qpos0_.assign(m->qpos0, m->qpos0 + m->nq);
  nv_ = m->nv;
  auto column_name = [&](int j, const char* suffix) {
    return fmt::format("{}{}", mj_id2name(m, mjOBJ_JOINT, j), suffix);
  };
  auto missing = [&](int j, const char* have, const char* need) {
    throw ScenarioError(fmt::format("{}: column '{}': needs column '{}' too", file.string(),
                                    column_name(j, have), column_name(j, need)));
  };
  for (int j = 0; j < m->njnt; ++j) {
    const auto g = groups.find(j);
    if (g == groups.end()) continue;
    const auto& roles = g->second;
    const int type = m->jnt_type[j];
    const int qadr = m->jnt_qposadr[j], vadr = m->jnt_dofadr[j];
    if (type == mjJNT_HINGE || type == mjJNT_SLIDE) {
      const bool hinge = type == mjJNT_HINGE;
      const char* pos = hinge ? "_deg" : "_m";
      const char* vel = hinge ? "_deg_s" : "_m_s";
      const char* acc = hinge ? "_deg_s2" : "_m_s2";
      const bool v = roles.count(Role::kVel), a = roles.count(Role::kAcc);
      if (!roles.count(Role::kPos)) missing(j, v ? vel : acc, pos);
      if (v && !a) missing(j, vel, acc);
      if (a && !v) missing(j, acc, vel);
      const double scale = hinge ? rfu::kRadPerDeg : 1.0;
      const std::size_t col = v ? table_->AddQuintic(table.values[roles.at(Role::kPos)],
                                                     table.values[roles.at(Role::kVel)],
                                                     table.values[roles.at(Role::kAcc)])
                                : table_->AddCubic(table.values[roles.at(Role::kPos)]);
      scalars_.push_back({qadr, vadr, col, scale});
    } else {
      int rot_qadr = qadr, rot_vadr = vadr;
      if (type == mjJNT_FREE) {
        const Role xyz[3] = {Role::kX, Role::kY, Role::kZ};
        const char* names[3] = {"_x_m", "_y_m", "_z_m"};
        for (int k = 0; k < 3; ++k) {
          if (!roles.count(xyz[k]))
            missing(j,
                    roles.count(Role::kQw)  ? "_qw"
                    : roles.count(Role::kX) ? "_x_m"
                                            : "_y_m",
                    names[k]);
        }
        for (int k = 0; k < 3; ++k) {
          scalars_.push_back(
              {qadr + k, vadr + k, table_->AddCubic(table.values[roles.at(xyz[k])]), 1.0});
        }
        rot_qadr = qadr + 3, rot_vadr = vadr + 3;
      }
      const Role q[4] = {Role::kQw, Role::kQx, Role::kQy, Role::kQz};
      const char* qnames[4] = {"_qw", "_qx", "_qy", "_qz"};
      const char* have = type == mjJNT_FREE ? "_x_m" : nullptr;
      for (int k = 0; k < 4 && !have; ++k) {
        if (roles.count(q[k])) have = qnames[k];
      }
      for (int k = 0; k < 4; ++k) {
        if (!roles.count(q[k])) missing(j, have, qnames[k]);
      }
      // Unit rows, each in the hemisphere of the previous one (q and -q are one rotation; a spline
      // through both would pass near zero).
      const std::size_t n = table.rows();
      std::array<std::vector<double>, 4> comp;
      for (auto& c : comp) c.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        std::array<double, 4> v{};
        double norm2 = 0.0;
        for (int k = 0; k < 4; ++k) {
          v[static_cast<std::size_t>(k)] = table.values[roles.at(q[k])][i];
          norm2 += v[static_cast<std::size_t>(k)] * v[static_cast<std::size_t>(k)];
        }
        if (!(norm2 > 1e-12)) {
          throw ScenarioError(fmt::format("{}:{}: columns '{}'..'{}': a zero quaternion",
                                          file.string(), i + 2, column_name(j, "_qw"),
                                          column_name(j, "_qz")));
        }
        const double inv = 1.0 / std::sqrt(norm2);
        double dot = 0.0;
        for (std::size_t k = 0; k < 4; ++k) {
          v[k] *= inv;
          if (i > 0) dot += v[k] * comp[k][i - 1];
        }
        const double sign = dot < 0.0 ? -1.0 : 1.0;
        for (std::size_t k = 0; k < 4; ++k) comp[k][i] = sign * v[k];
      }
      Rotation r{rot_qadr, rot_vadr, {}};
      for (std::size_t k = 0; k < 4; ++k) r.col[k] = table_->AddCubic(std::move(comp[k]));
      rotations_.push_back(r);
    }
    driven_.push_back(mj_id2name(m, mjOBJ_JOINT, j));
  }
}

void RigMotion::Eval(double t, double* qpos, double* qvel, double* qacc) const {
  for (std::size_t i = 0; i < qpos0_.size(); ++i) qpos[i] = qpos0_[i];
  for (int i = 0; i < nv_; ++i) qvel[i] = qacc[i] = 0.0;
  const SampledMotion::Where where = table_->Locate(t);
  for (const Scalar& s : scalars_) {
    const Kin1 k = table_->Eval(s.col, where);
    qpos[s.qadr] = s.scale * k.q;
    qvel[s.vadr] = s.scale * k.qd;
    qacc[s.vadr] = s.scale * k.qdd;
  }
  for (const Rotation& r : rotations_) {
    // u = p / |p| with p the splined components: u' and u'' by the quotient rule.
    Eigen::Vector4d p, dp, ddp;
    for (int k = 0; k < 4; ++k) {
      const Kin1 c = table_->Eval(r.col[k], where);
      p[k] = c.q, dp[k] = c.qd, ddp[k] = c.qdd;
    }
    const double n = p.norm();
    const Eigen::Vector4d u = p / n;
    const double n_dot = u.dot(dp);
    const Eigen::Vector4d rr = dp - u * n_dot;  // n u'
    const Eigen::Vector4d du = rr / n;
    const Eigen::Vector4d drr = ddp - du * n_dot - u * (du.dot(dp) + u.dot(ddp));
    const Eigen::Vector4d ddu = drr / n - rr * n_dot / (n * n);
    const std::array<double, 4> uq = {u[0], u[1], u[2], u[3]}, duq = {du[0], du[1], du[2], du[3]},
                                dduq = {ddu[0], ddu[1], ddu[2], ddu[3]};
    // Body-frame rates: w = 2 vec(u* u'), w' = 2 vec(u* u'') (u'* u' is real).
    const Eigen::Vector3d w = 2.0 * ConjProductVec(uq, duq), dw = 2.0 * ConjProductVec(uq, dduq);
    for (int k = 0; k < 4; ++k) qpos[r.qadr + k] = u[k];
    for (int k = 0; k < 3; ++k) {
      qvel[r.vadr + k] = w[k];
      qacc[r.vadr + k] = dw[k];
    }
  }
}

}  // namespace simgen
