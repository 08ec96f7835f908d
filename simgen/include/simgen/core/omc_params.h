#pragma once
// The virtual optical reference's parameters (simgen/output/omc.h, docs/omc.md), apart from the
// functions that need MuJoCo, so that a scenario can hold them.

#include <array>
#include <cstddef>

namespace simgen {

// The segments that carry a marker cluster, in this order everywhere (MuJoCo body names).
inline constexpr std::array<const char*, 4> kOmcSegments = {"pelvis", "thigh", "shank", "foot"};
inline constexpr std::size_t kOmcNumSegments = kOmcSegments.size();
inline constexpr std::size_t kOmcNumAngles = 9;  // hip, knee, ankle x flexion, adduction, rotation

// One segment's marker cluster.
struct OmcSegmentParams {
  double cluster_radius_m = 0.06;  // markers on a circle of this radius about the cluster centre
  // Rigid soft-tissue artefact of the cluster: peak rotation [deg] and translation [mm] reached
  // over the normative gait ranges of the adjacent joints (per-subject random coefficients).
  double sta_deg = 0.0;
  double sta_mm = 0.0;
  double nonrigid_mm = 0.0;  // peak non-rigid displacement of each marker, likewise [mm]
};

struct OmcParams {
  bool enabled = false;    // write omc_angles.csv (the generator's switch; the functions ignore it)
  double rate_hz = 100.0;  // camera rate (the paper's Vicon: 100 Hz) [Hz]
  int markers_per_cluster = 4;   // 3..16
  double marker_noise_mm = 0.3;  // white noise of each marker coordinate, 1 sigma [mm]
  // Cluster geometry and STA per segment (docs/omc.md gives each figure's source).
  OmcSegmentParams pelvis{
      .cluster_radius_m = 0.05, .sta_deg = 2.0, .sta_mm = 5.0, .nonrigid_mm = 2.0};
  OmcSegmentParams thigh{
      .cluster_radius_m = 0.06, .sta_deg = 6.0, .sta_mm = 12.0, .nonrigid_mm = 4.0};
  OmcSegmentParams shank{
      .cluster_radius_m = 0.05, .sta_deg = 3.0, .sta_mm = 8.0, .nonrigid_mm = 3.0};
  OmcSegmentParams foot{
      .cluster_radius_m = 0.04, .sta_deg = 1.0, .sta_mm = 3.0, .nonrigid_mm = 1.0};
  // Anatomical landmark misplacement, per subject: each landmark's error has a uniform direction
  // and a length uniform in [landmark_min_mm, landmark_max_mm] [mm].
  double landmark_min_mm = 5.0;
  double landmark_max_mm = 10.0;
  // Low-pass of the marker trajectories before the fit; 0: none [Hz].
  double lowpass_hz = 6.0;
  int lowpass_passes = 1;    // bidirectional passes of the 2nd-order Butterworth (1: 4th order)
  int reflected_frames = 6;  // frames reflected about each end before filtering (Visual3D's 6)

  const OmcSegmentParams& Segment(std::size_t s) const;  // s in kOmcSegments order
  // Throws std::invalid_argument naming the field and value.
  void Validate() const;
  // Enabled, every error zero, no filter: the angles of angles.csv (tests, and the floor).
  static OmcParams Exact();
  // Enabled, the defaults above (the literature's magnitudes, docs/omc.md).
  static OmcParams Realistic();
};

}  // namespace simgen
