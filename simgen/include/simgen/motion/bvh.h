#pragma once
// Biovision BVH motion capture (docs/scenarios.md, "Rig from a BVH file"): the hierarchy becomes an
// MJCF model (a free root, a ball joint per rotating joint, a capsule per segment, IMU sites where
// the scenario puts them) and the frames a motion table for it (simgen/motion/rig_motion.h).
//
// Frames: BVH files are Y up; rfulab's world W is z up (ENU). W = the BVH frame turned +90 deg
// about its X axis (BVH +Y -> +z_W, BVH +Z -> -y_W, X kept). A joint's rotation channels are
// applied in the order listed, as intrinsic rotations of the joint's segment relative to its parent
// (R = R_c1 R_c2 R_c3), in degrees; offsets and root positions are in the file's length unit,
// scaled by the scenario's motion.bvh_length_unit_m.

#include <filesystem>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "rfu/quat.h"

namespace simgen {

struct BvhJoint {
  std::string name;
  int parent = -1;                       // index in Bvh::joints; -1 for the root
  rfu::Vec3 offset = rfu::Vec3::Zero();  // in the parent's frame [file unit]
  std::vector<std::string>
      channels;  // Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation
  std::size_t first_channel = 0;     // its first value's index in a frame
  std::vector<rfu::Vec3> end_sites;  // offsets of its End Site children [file unit]
};

struct Bvh {
  std::filesystem::path file;
  std::vector<BvhJoint> joints;  // depth first, the root first
  std::size_t channels = 0;      // values per frame
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> frames;
  double duration_s() const { return frame_time_s * static_cast<double>(frames.size() - 1); }
  int Find(const std::string& joint) const;  // -1 if absent
};

// Reads a BVH file; throws ScenarioError "<file>:<line>: ..." naming what is wrong (an unknown
// keyword, a brace that does not close, a channel that does not exist, a frame with the wrong
// number of values, a frame count that differs from "Frames:", a repeated joint name).
Bvh ReadBvh(const std::filesystem::path& file);

// q_W<BVH>: the fixed rotation from the BVH frame to W.
rfu::Quat WorldFromBvh();

// An IMU on a BVH segment: its site in the segment's body frame.
struct BvhImu {
  std::string name;
  std::string segment;
  rfu::Vec3 offset_m = rfu::Vec3::Zero();  // site position in the segment frame [m]
  rfu::Quat q_SB = rfu::Quat::Identity();  // the segment frame in the sensor frame (mounting)
};
// The site name an IMU gets in the generated model.
std::string BvhSiteName(const std::string& imu);

// The MJCF of the hierarchy: bodies and joints named after the BVH joints (the root's joint is
// free, every other joint with rotation channels a ball), a capsule from each joint to each child,
// IMU sites.
std::string BvhModelXml(const Bvh& bvh, double unit_m, const std::vector<BvhImu>& imus,
                        const std::string& model_name);

// The motion table of the frames for that model: t_s, <root>_x_m, _y_m, _z_m, <root>_qw.._qz (in
// W), then <joint>_qw.._qz for every other rotating joint (relative to its parent).
dataset::Table BvhMotionTable(const Bvh& bvh, double unit_m);

}  // namespace simgen
