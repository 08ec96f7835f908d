#pragma once
// The virtual subjects of the walking scenario (Yi et al. 2021, Section 3.2): the lower limb
// model's degrees of freedom and IMUs, the walking parameters, and the seeded population of
// subjects.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "rfu/quat.h"

namespace simgen {

// Degrees of freedom of models/lower_limb.xml, in this order everywhere (joint names in the model).
inline constexpr std::array<const char*, 15> kLimbDofs = {
    "pelvis_tx",       "pelvis_ty",     "pelvis_tz",     "pelvis_tilt",     "pelvis_list",
    "pelvis_rotation", "hip_flexion",   "hip_adduction", "hip_rotation",    "knee_flexion",
    "knee_adduction",  "knee_rotation", "ankle_flexion", "ankle_adduction", "ankle_rotation"};
inline constexpr std::size_t kRootDofs =
    6;  // the first six: root translations and pelvis rotations
// The knee's slide (models/lower_limb.xml): the tibia's anterior translation relative to the femur
// [m], not one of kLimbDofs (it carries no ISB angle); 0 unless realism.knee_ap_translation_mm.
inline constexpr const char* kKneeApJoint = "knee_ap_translation";

// IMUs of the walking model (file stems), their sites and segments.
inline constexpr std::array<const char*, 4> kLimbImus = {"pelvis", "thigh", "shank", "foot"};

struct WalkingParams {
  std::string mode =
      "treadmill";  // "treadmill" (pelvis oscillates about a fixed point) or "overground" (+x)
  double speed_m_s = 1.3;     // population mean walking speed [m/s]
  double speed_sd_m_s = 0.1;  // between-subject SD [m/s]
  double stride_variability_pct =
      2;                        // stride-to-stride variation of the stride frequency, 1 sigma [%]
  double amplitude_sd_pct = 8;  // between-subject SD of each joint's range [%]
  double offset_sd_deg = 2;     // between-subject SD of each joint angle's offset [deg]
  double misalignment_min_deg = 3;  // per-subject IMU mounting misalignment, drawn uniformly [deg]
  double misalignment_max_deg = 15;
  double static_s = 5;  // protocol phases [s]
  double functional_s = 12;
  double hip_abduction_s = 10;
  double transition_s = 2;
  // When the calibration phases are recorded (docs/walking.md, "Calibration per block"):
  // "per_trial" (each trial records its own before and after walking) or "per_block" (the paper's
  // protocol: one recording of them before a subject's first trial and one after the last; each
  // trial is its own recording, a still start and the walking, and is estimated with the block's).
  std::string calibration = "per_trial";
  double block_rest_s = 60;  // per_block: rest between consecutive recordings of a block [s]
  std::filesystem::path motion_file;  // if set: an OpenSim .mot drives the walking phase
  // The motion file's conventions (docs/walking.md, "Your own motion file"): its rotational columns
  // in degrees ("auto": as its header's inDegrees line says; "yes"; "no"), a sign (+1 or -1) per
  // column, and whether ranges no human right leg reaches are accepted ("no": refused, naming the
  // column and the likely cause).
  std::string motion_in_degrees = "auto";
  std::map<std::string, double> motion_signs;
  std::string allow_implausible = "no";
  // From standing to the file's first frame (and from its last back), outside the file [s].
  double motion_transition_s = 2;
};

struct Subject {
  std::string id;   // s01, s02, ...
  std::string sex;  // "male" / "female"
  int age_years = 25;
  double height_m = 1.75;
  double mass_kg = 70;
  double speed_m_s = 1.3;
  double stride_hz = 1.0;                             // strides per second (cadence / 2)
  double thigh_m = 0, shank_m = 0, foot_m = 0;        // segment lengths (de Leva 1996)
  std::array<double, kLimbDofs.size()> offset_deg{};  // per DoF (root translations unused)
  std::array<double, kLimbDofs.size()> amplitude{};   // per DoF scale of the range (1 = normative)
  // Mounting misalignment of each IMU, a rotation applied on top of the model's nominal site
  // orientation: the true mounting is q_BS = q_BS_nominal * misalignment (recorded in the manifest
  // as q_SB).
  std::array<rfu::Quat, kLimbImus.size()> misalignment;
};

// The population: n subjects, 70 % male (7 of 10), 20-30 years, 155-184 cm, 50-90 kg (the paper's),
// seeded.
std::vector<Subject> MakePopulation(int n, const WalkingParams& params, std::uint64_t seed);

}  // namespace simgen
