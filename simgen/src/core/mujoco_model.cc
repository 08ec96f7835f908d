#include "simgen/core/mujoco_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <memory>

namespace simgen {

MjModelPtr LoadModel(const std::filesystem::path& mjcf) {
  if (!std::filesystem::exists(mjcf)) {
    throw ModelError(fmt::format("{}: model file does not exist", mjcf.string()));
  }
  std::array<char, 1024> error{};
  mjModel* m =
      mj_loadXML(mjcf.string().c_str(), nullptr, error.data(), static_cast<int>(error.size()));
  if (!m) {
    std::string msg(error.data());
    for (auto& c : msg) {
      if (c == '\n') c = ' ';
    }
    throw ModelError(fmt::format("{}: MuJoCo cannot load the model: {}", mjcf.string(), msg));
  }
  return MjModelPtr(m);
}

MjModelPtr LoadModelFromXml(const std::string& xml, const std::string& name) {
  // MuJoCo reads from a virtual file system in memory (the struct is large: on the heap).
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string file = "model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(xml.size())) != 0) {
    throw ModelError(fmt::format("{}: cannot hold the generated MJCF in memory", name));
  }
  const int i = mj_findFileVFS(vfs.get(), file.c_str());
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[i]));
  std::array<char, 1024> error{};
  mjModel* m = mj_loadXML(file.c_str(), vfs.get(), error.data(), static_cast<int>(error.size()));
  mj_deleteVFS(vfs.get());
  if (!m) {
    std::string msg(error.data());
    for (auto& ch : msg) {
      if (ch == '\n') ch = ' ';
    }
    throw ModelError(fmt::format("{}: MuJoCo cannot load the generated model: {}", name, msg));
  }
  return MjModelPtr(m);
}

int RequireId(const mjModel* m, const std::filesystem::path& file, mjtObj type,
              const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) {
    throw ModelError(fmt::format("{}: no {} named '{}'", file.string(), mju_type2Str(type), name));
  }
  return id;
}

// The shipped models use a few mjtNums of scratch stack in these stages
// (tests/simgen/streaming_test.cc checks the margin), contacts and constraint rows none.
MjModelPtr KinematicsOnlyModel(const mjModel* m) {
  MjModelPtr copy(mj_copyModel(nullptr, m));
  const int stack = KinematicSensors::kStackBase +
                    KinematicSensors::kStackPerElement * (m->nv + m->nbody + m->nsensordata);
  copy->nstack = std::min(m->nstack, stack);
  copy->njmax = 1;
  copy->nconmax = 1;
  return copy;
}

KinematicSensors::KinematicSensors(const mjModel* model, const std::filesystem::path& model_file,
                                   const std::vector<std::string>& sites)
    : model_(KinematicsOnlyModel(model)), data_(mj_makeData(model_.get())) {
  for (const auto& name : sites)
    site_ids_.push_back(RequireId(model, model_file, mjOBJ_SITE, name));
}

void KinematicSensors::Evaluate(const double* qpos, const double* qvel, const double* qacc) {
  mjData* d = data_.get();
  const mjModel* m = model_.get();
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = qpos[i];
  for (int i = 0; i < m->nv; ++i) {
    d->qvel[i] = qvel[i];
    d->qacc[i] = qacc[i];
  }
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  // cacc (body accelerations, gravity included). Site() then evaluates its own site only, with
  // the functions MuJoCo's gyro and accelerometer evaluate (the same values, bit for bit: the
  // golden hashes of tests/simgen/streaming_test.cc), instead of mj_sensorVel and mj_sensorAcc
  // evaluating every sensor of the model at every instant: IMUs sampling at their own instants
  // each need one site of an evaluation.
  mj_rnePostConstraint(m, d);
}

rfu::Vec3 KinematicSensors::SiteAngularAcceleration(std::size_t i) const {
  // cacc is there: Evaluate computes it.
  mjtNum acc[6];
  mj_objectAcceleration(model_.get(), data_.get(), mjOBJ_SITE, site_ids_[i], acc, 1);
  return rfu::Vec3(acc[0], acc[1], acc[2]);
}

SiteState KinematicSensors::Site(std::size_t i, rfu::Vec3* alpha_WS_S) const {
  const mjData* d = data_.get();
  const int sid = site_ids_[i];
  SiteState s;
  s.p_WS_W = rfu::Vec3(d->site_xpos[3 * sid], d->site_xpos[3 * sid + 1], d->site_xpos[3 * sid + 2]);
  rfu::Mat3 R_WS;  // MuJoCo's xmat is row-major
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R_WS(r, c) = d->site_xmat[9 * sid + 3 * r + c];
  }
  s.q_WS = rfu::QuatFromMatrix(R_WS);
  // [angular; linear] in the site frame; the linear acceleration is the specific force (cacc
  // carries -g).
  mjtNum vel[6], acc[6];
  mj_objectVelocity(model_.get(), d, mjOBJ_SITE, sid, vel, 1);
  mj_objectAcceleration(model_.get(), d, mjOBJ_SITE, sid, acc, 1);
  s.gyr = rfu::Vec3(vel[0], vel[1], vel[2]);
  s.acc = rfu::Vec3(acc[3], acc[4], acc[5]);
  if (alpha_WS_S) *alpha_WS_S = rfu::Vec3(acc[0], acc[1], acc[2]);
  return s;
}

rfu::Quat SiteQuat(const mjModel* m, int site) {
  const double* q = m->site_quat + 4 * site;
  return rfu::Quat(q[0], q[1], q[2], q[3]);
}

void SetSiteQuat(mjModel* m, int site, const rfu::Quat& q_BS) {
  double* q = m->site_quat + 4 * site;
  q[0] = q_BS.w();
  q[1] = q_BS.x();
  q[2] = q_BS.y();
  q[3] = q_BS.z();
}

}  // namespace simgen
