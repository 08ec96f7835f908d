#include "simgen/magnetic_field.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "rfu/units.h"

namespace simgen {

void EarthFieldParams::Validate() const {
  if (!(strength_uT >= 0.0) || !std::isfinite(strength_uT)) {
    throw std::invalid_argument(
        fmt::format("field.earth_strength_uT = {}: must be finite and >= 0", strength_uT));
  }
  if (!(std::abs(inclination_deg) <= 90.0)) {
    throw std::invalid_argument(
        fmt::format("field.earth_inclination_deg = {}: must be within [-90, 90]", inclination_deg));
  }
  if (!(std::abs(declination_deg) <= 180.0)) {
    throw std::invalid_argument(fmt::format(
        "field.earth_declination_deg = {}: must be within [-180, 180]", declination_deg));
  }
}

void FieldParams::Validate() const {
  earth.Validate();
  for (std::size_t i = 0; i < dipoles.size(); ++i) {
    if (!dipoles[i].p_W.allFinite() || !dipoles[i].moment_W.allFinite()) {
      throw std::invalid_argument(
          fmt::format("field.dipoles[{}]: position and moment must be finite", i));
    }
  }
  if (!gradient_uT_per_m.allFinite() || !gradient_origin_W.allFinite()) {
    throw std::invalid_argument("field.gradient: must be finite");
  }
  for (std::size_t i = 0; i < heading_zones.size(); ++i) {
    if (!(heading_zones[i].radius_m > 0.0) || !std::isfinite(heading_zones[i].radius_m)) {
      throw std::invalid_argument(
          fmt::format("field.heading_zones[{}].radius_m = {}: must be finite and > 0", i,
                      heading_zones[i].radius_m));
    }
    if (!(std::abs(heading_zones[i].rotation_deg) <= 180.0)) {
      throw std::invalid_argument(
          fmt::format("field.heading_zones[{}].rotation_deg = {}: must be within [-180, 180]", i,
                      heading_zones[i].rotation_deg));
    }
  }
}

std::vector<std::string> FieldParams::PresetNames() {
  return {"earth",          "lab",     "steel_floor", "plates_walkway", "plates_treadmill",
          "direction_only", "norm_dip"};
}

FieldParams FieldParams::Preset(const std::string& name, const EarthFieldParams& earth) {
  FieldParams f;
  f.earth = earth;
  using rfu::Vec3;
  if (name == "earth") return f;
  if (name == "lab") {
    // A lab bench: the experiment sits on a table with a steel frame ~0.4 m below the IMUs (a line
    // of weak dipoles), a desktop computer 0.8 m away and the building's reinforced floor. Induced
    // moments of 0.3-1.5 A m^2: tens of uT at 0.3 m, a few uT at 1 m (docs/simulation_design.md:
    // office furniture disturbs within 20-30 cm, a few uT beyond).
    for (int i = -1; i <= 1; ++i)
      f.dipoles.push_back({Vec3(0.45 * i, -0.35, -0.12), Vec3(0.2, 0.1, -0.4)});
    for (int i = -1; i <= 1; ++i)
      f.dipoles.push_back({Vec3(0.45 * i, 0.35, -0.12), Vec3(-0.1, 0.2, -0.4)});
    f.dipoles.push_back({Vec3(0.8, 0.3, 0.1), Vec3(1.0, -0.8, 0.5)});
    f.gradient_uT_per_m << 0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 2.0, 1.0,
        0.0;  // curl-free, from the floor
    return f;
  }
  if (name == "steel_floor") {
    // Reinforcement bars under the floor: a 0.3-m grid of weak vertical dipoles 0.1 m below ground
    // over 6 m x 2 m (de Vries et al. 2009: heading SD 29 deg at 5 cm above a lab floor, 3 deg
    // above 1 m).
    for (int i = 0; i < 20; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double m =
            (((i * 7 + j) * 37) % 11 - 5) * 0.02;  // fixed pattern in [-0.1, 0.1] A m^2
        f.dipoles.push_back(
            {Vec3(-3.0 + 0.3 * i, -0.9 + 0.3 * j, -0.1), Vec3(0.3 * m, -0.2 * m, m)});
      }
    }
    return f;
  }
  if (name == "plates_walkway") {
    // Ferromagnetic plates beside a walkway along +x (y = 0), at thigh (0.55 m) and shank (0.3 m)
    // height, 0.25 m to the right of the path, every 1.5 m (after Laidig et al. 2017, as in the
    // paper).
    for (int i = 0; i < 5; ++i) {
      const double x = -3.0 + 1.5 * i;
      f.dipoles.push_back({Vec3(x, -0.25, 0.55), Vec3(0.0, 1.2, 0.4)});
      f.dipoles.push_back({Vec3(x + 0.7, -0.25, 0.30), Vec3(0.3, -1.0, 0.5)});
    }
    return f;
  }
  if (name == "plates_treadmill") {
    // Ferromagnetic plates fixed beside a treadmill (the subject walks in place towards +x, their
    // right is -y): at thigh (0.55 m) and shank (0.3 m) height, 0.27 m to the right of the right
    // leg, at the front, middle and back of the stride, so the field at the thigh, shank and foot
    // IMUs changes as the leg swings.
    for (const double x : {-0.35, 0.0, 0.35}) {
      f.dipoles.push_back({Vec3(x, -0.35, 0.55), Vec3(0.2, 0.8, 0.5)});
      f.dipoles.push_back({Vec3(x + 0.1, -0.35, 0.30), Vec3(-0.3, 0.9, 0.4)});
    }
    f.dipoles.push_back(
        {Vec3(0.1, -0.3, 0.05), Vec3(0.0, 0.5, 1.0)});  // a steel treadmill frame near the foot
    return f;
  }
  if (name == "direction_only") {
    // The horizontal field turns by 25 deg around the origin (1-sigma radius 0.6 m); norm and dip
    // unchanged.
    f.heading_zones.push_back({Vec3(0.0, 0.0, 0.3), 0.6, 25.0});
    return f;
  }
  if (name == "norm_dip") {
    // One strong source 0.35 m from the origin: changes norm, dip and direction within ~0.5 m.
    f.dipoles.push_back({Vec3(0.35, 0.0, 0.3), Vec3(0.0, 0.0, 2.0)});
    return f;
  }
  std::string known;
  for (const auto& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown field preset '" + name + "' (known: " + known + ")");
}

rfu::Vec3 EarthFieldW(const EarthFieldParams& p) {
  const double inc = rfu::DegToRad(p.inclination_deg);
  const double dec = rfu::DegToRad(p.declination_deg);
  return p.strength_uT *
         rfu::Vec3(std::sin(dec) * std::cos(inc), std::cos(dec) * std::cos(inc), -std::sin(inc));
}

rfu::Vec3 DipoleField_uT(const rfu::Vec3& moment_Am2, const rfu::Vec3& r_m) {
  constexpr double kMu0Over4PiT = 1e-7;  // T m / A
  const double r = r_m.norm();
  if (!(r > 1e-9)) return rfu::Vec3::Zero();
  const rfu::Vec3 u = r_m / r;
  const rfu::Vec3 B_T = kMu0Over4PiT * (3.0 * moment_Am2.dot(u) * u - moment_Am2) / (r * r * r);
  return 1e6 * B_T;
}

MagneticField::MagneticField(const FieldParams& params)
    : params_(params),
      earth_W_(EarthFieldW(params.earth)),
      has_gradient_(!params.gradient_uT_per_m.isZero()) {
  params_.Validate();
}

rfu::Vec3 MagneticField::Eval(const rfu::Vec3& p_W) const {
  rfu::Vec3 m = earth_W_;
  if (!params_.heading_zones.empty()) {
    double delta_deg = 0.0;
    for (const auto& z : params_.heading_zones) {
      const double d2 = (p_W - z.center_W).squaredNorm() / (z.radius_m * z.radius_m);
      delta_deg += z.rotation_deg * std::exp(-0.5 * d2);
    }
    m = rfu::QuatFromAxisAngle(rfu::Vec3::UnitZ(), rfu::DegToRad(delta_deg)) * m;
  }
  for (const auto& d : params_.dipoles) m += DipoleField_uT(d.moment_W, p_W - d.p_W);
  if (has_gradient_) m += params_.gradient_uT_per_m * (p_W - params_.gradient_origin_W);
  return m;
}

}  // namespace simgen
