#pragma once
// Magnetic field model (docs/scenarios.md, "Magnetic field").
//
//   m_W(p) = R_z(delta(p)) m_earth + sum_i B_dipole_i(p) + G (p - p_G)          [uT]
// evaluated at every IMU's world position at every sample, then rotated into the sensor frame. The
// parts:
//   - the Earth field (strength, inclination, declination);
//   - point dipoles fixed in the world: B(r) = mu0/(4 pi) [3 (m.r^) r^ - m] / |r|^3, r = p -
//   p_dipole
//     (mu0/(4 pi) = 1e-7 T m/A; moments in A m^2, so 1 A m^2 gives 200 uT on axis at 0.1 m);
//   - an optional uniform gradient G [uT/m] about a reference point;
//   - "heading zones": regions where the Earth field's horizontal direction turns by up to
//   `rotation_deg`
//     about the vertical (Gaussian in distance from the centre) while its norm and dip stay exactly
//     the same: a direction-only distortion that norm/dip-based disturbance detection cannot see.
// Body-fixed disturbances (a magnet or plate attached to an IMU) move with the sensor and act in
// the sensor frame: they are per-IMU hard/soft iron (simgen/imu_error_model.h, plus
// AttachedMagnetField).

#include <string>
#include <vector>

#include "rfu/quat.h"

namespace simgen {

struct EarthFieldParams {
  double strength_uT = 50.0;  // total intensity [uT]
  // Dip below the horizon, positive down (northern hemisphere) [deg].
  double inclination_deg = 60.0;
  // Angle of the horizontal part East of the world's +y (North) [deg].
  double declination_deg = 0.0;
  void Validate() const;  // throws std::invalid_argument naming the field and value
};

struct Dipole {
  rfu::Vec3 p_W = rfu::Vec3::Zero();       // position [m]
  rfu::Vec3 moment_W = rfu::Vec3::Zero();  // magnetic moment [A m^2]
};

struct HeadingZone {
  rfu::Vec3 center_W = rfu::Vec3::Zero();  // [m]
  double radius_m = 0.5;                   // Gaussian radius (1 sigma) of the rotation [m]
  double rotation_deg = 20.0;  // rotation of the horizontal field at the centre, about +z [deg]
};

struct FieldParams {
  EarthFieldParams earth;
  std::vector<Dipole> dipoles;
  rfu::Mat3 gradient_uT_per_m = rfu::Mat3::Zero();  // uniform gradient dm_W/dp_W [uT/m]
  rfu::Vec3 gradient_origin_W = rfu::Vec3::Zero();  // where the gradient term is zero [m]
  std::vector<HeadingZone> heading_zones;
  void Validate() const;

  // Named presets (docs/scenarios.md): "earth", "lab", "steel_floor", "plates_walkway",
  // "plates_treadmill", "direction_only", "norm_dip". Throws std::invalid_argument naming the value
  // and the known names.
  static FieldParams Preset(const std::string& name, const EarthFieldParams& earth);
  static std::vector<std::string> PresetNames();
};

// The Earth field vector in W: strength * (sin(dec) cos(inc), cos(dec) cos(inc), -sin(inc)).
rfu::Vec3 EarthFieldW(const EarthFieldParams& p);

// The field of one dipole at offset r from it [uT]; zero at r = 0 (inside the source, undefined).
rfu::Vec3 DipoleField_uT(const rfu::Vec3& moment_Am2, const rfu::Vec3& r_m);

class MagneticField {
 public:
  explicit MagneticField(const FieldParams& params);
  explicit MagneticField(const EarthFieldParams& earth)
      : MagneticField(FieldParams{earth, {}, {}, {}, {}}) {}
  // m_W at the world position p_W [m], in uT.
  rfu::Vec3 Eval(const rfu::Vec3& p_W) const;
  const FieldParams& params() const { return params_; }

 private:
  FieldParams params_;
  rfu::Vec3 earth_W_;
  bool has_gradient_;
};

}  // namespace simgen
