#pragma once
// Prescribed motion of any MJCF model from a CSV table (docs/scenarios.md, "Rig"). The first column
// is t_s (strictly increasing), then columns named after the model's joints:
//   hinge  <joint>_deg                      (+ optional <joint>_deg_s and <joint>_deg_s2, both or
//   neither) slide  <joint>_m                        (+ optional <joint>_m_s and <joint>_m_s2) ball
//   <joint>_qw, _qx, _qy, _qz        orientation of the child body in its parent, scalar first free
//   <joint>_x_m, _y_m, _z_m, <joint>_qw, _qx, _qy, _qz   body position and orientation in the world
// Joints without columns stay at qpos0, at rest. Scalar columns are natural cubic splines, or
// quintic Hermite segments where the derivatives are given (then exact at the rows). A quaternion
// group is four cubic splines of its components (signs made continuous from row to row),
// normalised: the rows are reproduced exactly and qvel, qacc follow analytically (MuJoCo's
// conventions: a ball joint's qvel is the child's angular velocity in its own frame; a free joint's
// is the linear velocity in the world, then the angular velocity in the body).

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "simgen/motion/sampled_motion.h"

namespace simgen {

class RigMotion {
 public:
  // Reads `file` and binds its columns to the joints of `m` (loaded from `model_file`, named in
  // messages). Throws ScenarioError or dataset::FormatError naming the file, line, column and
  // value: an unknown column, a column naming no joint, an incomplete group, fewer than 2 rows, a
  // time that does not increase.
  RigMotion(const std::filesystem::path& file, const mjModel* m,
            const std::filesystem::path& model_file);
  // The same from a table in memory (a BVH's frames, simgen/motion/bvh.h); `model_name` names the
  // model in messages.
  RigMotion(const dataset::Table& table, const mjModel* m, const std::string& model_name);

  // Seconds from the first row to the last.
  double duration_s() const { return table_->duration_s(); }
  // qpos (nq), qvel and qacc (nv) at t seconds from the first row (clamped to the table).
  void Eval(double t, double* qpos, double* qvel, double* qacc) const;
  // The joints the file drives, in model order.
  const std::vector<std::string>& driven_joints() const { return driven_; }

 private:
  struct Scalar {
    int qadr, vadr;
    std::size_t col;
    double scale;  // file unit -> SI
  };
  struct Rotation {
    int qadr, vadr;      // the quaternion's qpos address, the angular velocity's qvel address
    std::size_t col[4];  // w, x, y, z
  };
  std::shared_ptr<SampledMotion> table_;
  std::vector<double> qpos0_;
  int nv_ = 0;
  std::vector<Scalar> scalars_;      // hinge, slide and free-joint positions
  std::vector<Rotation> rotations_;  // ball and free-joint orientations
  std::vector<std::string> driven_;
};

}  // namespace simgen
