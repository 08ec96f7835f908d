#pragma once
// RAII ownership of MuJoCo models and data, and exact IMU signals from prescribed kinematics.
// simgen is the only part of rfulab that includes MuJoCo.

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rfu/quat.h"
#include "simgen/core/error.h"  // ModelError

namespace simgen {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Loads an MJCF file; throws ModelError with MuJoCo's own error text (never throws through MuJoCo).
MjModelPtr LoadModel(const std::filesystem::path& mjcf);

// Loads MJCF text held in memory (a model rfulab generated, e.g. from a BVH hierarchy); `name`
// names it in messages. Throws ModelError with MuJoCo's own error text.
MjModelPtr LoadModelFromXml(const std::string& xml, const std::string& name);

// A copy of `m` whose mjData is sized for the kinematics and sensor stages only: a small scratch
// stack (see KinematicSensors::kStackBase) and no room for contacts or constraint rows. Those
// stages give the same values with it; mj_makeData of the copy takes a fraction of a millisecond
// instead of zeroing ~13 MB.
MjModelPtr KinematicsOnlyModel(const mjModel* m);

// Exact signals of one IMU site at one instant.
struct SiteState {
  rfu::Vec3 p_WS_W;  // site origin in W [m]
  rfu::Quat q_WS;    // site orientation in W
  rfu::Vec3 gyr;     // w_WS_S [rad/s]
  rfu::Vec3 acc;     // specific force in S [m/s^2]
};

// Evaluates MuJoCo's kinematics and acceleration stages for given qpos, qvel, qacc: mj_kinematics,
// mj_comPos, mj_comVel and mj_rnePostConstraint (cacc); each site's gyroscope and accelerometer
// signals are then mj_objectVelocity and mj_objectAcceleration of that site, the functions
// MuJoCo's gyro and accelerometer sensors evaluate (the same values, without evaluating every
// sensor of the model for each site). This is what mj_inverse would compute for these sensors,
// without the inverse dynamics. It works on its own KinematicsOnlyModel copy of the model (the
// values are the same).
class KinematicSensors {
 public:
  // `sites`: names of IMU sites (with or without <gyro> and <accelerometer> sensors: the signals
  // are the same).
  KinematicSensors(const mjModel* model, const std::filesystem::path& model_file,
                   const std::vector<std::string>& sites);
  // Scratch stack of the copy [mjtNums]: base + per element x (nv + nbody + nsensordata), at most
  // the model's.
  static constexpr int kStackBase = 10000, kStackPerElement = 100;
  // Sets the state and evaluates: qpos of model->nq, qvel and qacc of model->nv (ball and free
  // joints included: MuJoCo's qvel conventions, docs/scenarios.md "Rig").
  void Evaluate(const double* qpos, const double* qvel, const double* qacc);
  // `alpha_WS_S`, if given: SiteAngularAcceleration(i) too, from the same MuJoCo call.
  SiteState Site(std::size_t i, rfu::Vec3* alpha_WS_S = nullptr) const;
  // The site's angular acceleration, w.r.t. W, in the site frame [rad/s^2] (what an attachment
  // that moves on the site needs for its accelerometer, simgen/sensors/soft_tissue.h).
  rfu::Vec3 SiteAngularAcceleration(std::size_t i) const;
  std::size_t num_sites() const { return site_ids_.size(); }
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }

 private:
  MjModelPtr model_;  // the copy
  MjDataPtr data_;
  std::vector<int> site_ids_;
};

// Id of a named element, or ModelError naming the file and element.
// A site's pose in its body, q_BS, as MuJoCo stores it (site_quat: w, x, y, z); SetSiteQuat
// writes one. The only places that index site_quat.
rfu::Quat SiteQuat(const mjModel* m, int site);
void SetSiteQuat(mjModel* m, int site, const rfu::Quat& q_BS);

int RequireId(const mjModel* m, const std::filesystem::path& file, mjtObj type,
              const std::string& name);

}  // namespace simgen
