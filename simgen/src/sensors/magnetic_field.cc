#include "simgen/sensors/magnetic_field.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rfu/units.h"
#include "simgen/core/rng.h"

namespace simgen {

namespace {
// The floor's remanent moments per length [A m]: a calibration of the floor's strength to de Vries
// et al. 2009's heading SDs (29 deg at 5 cm above the floor, 3 deg at 100 cm), on this pattern over
// the walkway x in [-2.5, 2.5] m, y in [-0.75, 0.75] m (tests/simgen/magnetic_field_test.cc).
constexpr double kFloorMeshRemanentAm = 1.4;
constexpr double kFloorBeamRemanentAm = 64.0;
// The 30-m walkway's own calibration to the same two figures over its own survey (x from -2.5 to
// 25 m, y +-0.75 m, a 5-cm grid): the 7-m floor's strengths give 37.1 deg and 5.9 deg there,
// because its 5-m survey holds only about three beam spacings of one random pattern
// (docs/scenarios.md, "Floor").
constexpr double kWalkwayMeshRemanentAm = 1.56;
constexpr double kWalkwayBeamRemanentAm = 32.6;
}  // namespace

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

void FieldParams::ScaleSources(double k) {
  for (Dipole& d : dipoles) d.moment_W *= k;
  for (auto& [name, layer] : floor.layers) {
    layer.induced_Am_per_uT *= k;
    layer.remanent_sd_Am *= k;
  }
  gradient_uT_per_m *= k;
  for (HeadingZone& z : heading_zones) z.rotation_deg *= k;
}

void FieldParams::ScaleFloor(double k) {
  for (auto& [name, layer] : floor.layers) {
    layer.induced_Am_per_uT *= k;
    layer.remanent_sd_Am *= k;
  }
}

void FieldParams::Validate() const {
  earth.Validate();
  floor.Validate();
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

void SteelBarLayer::Validate(const std::string& name) const {
  const auto positive = [&](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(
          fmt::format("floor layer '{}': {} = {}: must be finite and > 0", name, what, v));
  };
  const auto finite = [&](double v, const char* what) {
    if (!std::isfinite(v))
      throw std::invalid_argument(
          fmt::format("floor layer '{}': {} = {}: must be finite", name, what, v));
  };
  positive(depth_m, "depth_m");
  positive(spacing_m, "spacing_m");
  positive(segment_m, "segment_m");
  positive(correlation_m, "correlation_m");
  finite(cross_gap_m, "cross_gap_m");
  finite(induced_Am_per_uT, "induced_Am_per_uT");
  finite(induced_sd, "induced_sd");
  finite(remanent_sd_Am, "remanent_sd_Am");
  if (!(x_max_m > x_min_m) || !(y_max_m > y_min_m) || !std::isfinite(x_max_m - x_min_m) ||
      !std::isfinite(y_max_m - y_min_m))
    throw std::invalid_argument(
        fmt::format("floor layer '{}': the extent must be finite and non-empty", name));
  if (!(keep_x_max_m >= keep_x_min_m) || !(keep_y_max_m >= keep_y_min_m))
    throw std::invalid_argument(fmt::format("floor layer '{}': the keep window is empty", name));
}

void FloorFieldParams::Validate() const {
  if (!std::isfinite(surface_z_m))
    throw std::invalid_argument(fmt::format("floor surface_z_m = {}: must be finite", surface_z_m));
  for (const auto& [name, layer] : layers) layer.Validate(name);
}

std::vector<Dipole> FloorDipoles(const FloorFieldParams& floor, const EarthFieldParams& earth) {
  floor.Validate();
  const rfu::Vec3 m_earth_W = EarthFieldW(earth);
  std::vector<Dipole> out;
  for (const auto& [name, L] : floor.layers) {
    const double rho = std::exp(-L.segment_m / L.correlation_m);
    const double innovation = std::sqrt(1.0 - rho * rho);
    for (const int axis : {0, 1}) {
      if (axis == 0 ? !L.along_x : !L.along_y) continue;
      // a: along the bar, b: across (the bars' positions).
      const double a0 = axis == 0 ? L.x_min_m : L.y_min_m, a1 = axis == 0 ? L.x_max_m : L.y_max_m;
      const double b0 = axis == 0 ? L.y_min_m : L.x_min_m, b1 = axis == 0 ? L.y_max_m : L.x_max_m;
      const rfu::Vec3 e = axis == 0 ? rfu::Vec3::UnitX() : rfu::Vec3::UnitY();
      const double z = floor.surface_z_m - L.depth_m - (axis == 0 ? 0.0 : L.cross_gap_m);
      const int n_bars = static_cast<int>(std::floor((b1 - b0) / L.spacing_m + 1e-9)) + 1;
      const int n_segments = std::max(1, static_cast<int>(std::lround((a1 - a0) / L.segment_m)));
      const double segment = (a1 - a0) / n_segments;
      for (int j = 0; j < n_bars; ++j) {
        const double b = b0 + j * L.spacing_m;
        Rng rng(DeriveSeed(floor.pattern_seed,
                           fmt::format("{}/{}/{}", name, axis == 0 ? "x" : "y", j)));
        const double induced =
            L.induced_Am_per_uT * (1.0 + L.induced_sd * rng.BoxMullerNormal()) * e.dot(m_earth_W);
        double r = rng.BoxMullerNormal();  // stationary start
        for (int k = 0; k < n_segments; ++k) {
          if (k > 0) r = rho * r + innovation * rng.BoxMullerNormal();
          const double a = a0 + (k + 0.5) * segment;
          const rfu::Vec3 p = axis == 0 ? rfu::Vec3(a, b, z) : rfu::Vec3(b, a, z);
          if (p.x() < L.keep_x_min_m || p.x() > L.keep_x_max_m || p.y() < L.keep_y_min_m ||
              p.y() > L.keep_y_max_m)
            continue;
          out.push_back({p, segment * (induced + L.remanent_sd_Am * r) * e});
        }
      }
    }
  }
  return out;
}

FloorFieldParams LabFloorParams(LabFloorArea area) {
  FloorFieldParams f;
  f.pattern_seed = DeriveSeed(0, "rfulab/lab_floor");
  // The slab's top reinforcement mesh: 12-mm bars every 0.2 m both ways, their axes 0.06 m below
  // the surface (concrete cover plus a screed). Induced: chi_eff ~ 100 along a long thin bar, so
  // m / length = chi A B / mu0 = 100 * 1.13e-4 m^2 / (4 pi 1e-7) * 1e-6 = 9e-3 A m per uT.
  SteelBarLayer mesh;
  mesh.depth_m = 0.06;
  mesh.cross_gap_m = 0.012;
  mesh.spacing_m = 0.2;
  mesh.segment_m = 0.2;
  // The long walkway continues the bars along +x: the same segments from the same start, so the
  // AR(1) draws of steel_floor's part (and its y-bars, indexed from x_min) are unchanged.
  mesh.x_min_m = -3.5, mesh.x_max_m = area == LabFloorArea::kLongWalkway ? 26.5 : 3.5;
  mesh.y_min_m = -1.5, mesh.y_max_m = 1.5;
  mesh.induced_Am_per_uT = 9e-3;
  mesh.induced_sd = 0.2;
  mesh.remanent_sd_Am =
      area == LabFloorArea::kLongWalkway ? kWalkwayMeshRemanentAm : kFloorMeshRemanentAm;
  mesh.correlation_m = 0.5;
  if (area == LabFloorArea::kTreadmill) {
    mesh.keep_x_min_m = -1.05, mesh.keep_x_max_m = 1.05;
    mesh.keep_y_min_m = -0.85, mesh.keep_y_max_m = 0.85;
  }
  // Steel beams under the slab, both ways every 1.5 m, 0.6 m below the surface (about 50 cm^2 of
  // steel: 0.4 A m per uT induced).
  SteelBarLayer beams;
  beams.depth_m = 0.6;
  beams.cross_gap_m = 0.0;
  beams.spacing_m = 1.5;
  beams.segment_m = 0.3;
  beams.x_min_m = -4.5, beams.x_max_m = area == LabFloorArea::kLongWalkway ? 27.0 : 4.5;
  beams.y_min_m = -3.0, beams.y_max_m = 3.0;
  beams.induced_Am_per_uT = 0.4;
  beams.induced_sd = 0.2;
  beams.remanent_sd_Am =
      area == LabFloorArea::kLongWalkway ? kWalkwayBeamRemanentAm : kFloorBeamRemanentAm;
  beams.correlation_m = 1.0;
  if (area == LabFloorArea::kTreadmill) {
    beams.keep_x_min_m = -3.05, beams.keep_x_max_m = 3.05;
    beams.keep_y_min_m = -2.3, beams.keep_y_max_m = 2.3;
  }
  f.layers = {{"mesh", mesh}, {"beams", beams}};
  return f;
}

std::vector<std::string> FieldParams::PresetNames() {
  return {"earth",
          "lab",
          "steel_floor",
          "plates_walkway",
          "plates_treadmill",
          "plates_treadmill_floor",
          "steel_walkway",
          "direction_only",
          "norm_dip"};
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
    // A reinforced-concrete lab floor under a walkway along x (docs/scenarios.md): the slab's top
    // mesh and the steel beams under it (LabFloorParams), calibrated to de Vries et al. 2009.
    f.floor = LabFloorParams(LabFloorArea::kWalkway);
    return f;
  }
  if (name == "steel_walkway") {
    // The same floor continued along a 30-m walkway (x from -3.5 to 26.5 m), for overground walks
    // of up to about 24 m that stay over it (docs/scenarios.md).
    f.floor = LabFloorParams(LabFloorArea::kLongWalkway);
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
  if (name == "plates_treadmill" || name == "plates_treadmill_floor") {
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
    // The same lab's floor under the treadmill (its belt at floor level, z = 0).
    if (name == "plates_treadmill_floor") f.floor = LabFloorParams(LabFloorArea::kTreadmill);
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
  for (const auto& d : FloorDipoles(params_.floor, params_.earth)) {
    floor_px_.push_back(d.p_W.x());
    floor_py_.push_back(d.p_W.y());
    floor_pz_.push_back(d.p_W.z());
    floor_mx_.push_back(d.moment_W.x());
    floor_my_.push_back(d.moment_W.y());
    floor_mz_.push_back(d.moment_W.z());
  }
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
  if (!floor_px_.empty()) {
    // B = mu0/(4 pi) (3 (m.r) r / |r|^2 - m) / |r|^3, as DipoleField_uT, in fewer operations.
    double bx = 0.0, by = 0.0, bz = 0.0;
    const std::size_t n = floor_px_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double rx = p_W.x() - floor_px_[i], ry = p_W.y() - floor_py_[i],
                   rz = p_W.z() - floor_pz_[i];
      const double r2 = rx * rx + ry * ry + rz * rz;
      if (!(r2 > 1e-18)) continue;
      const double inv_r2 = 1.0 / r2;
      const double inv_r3 = inv_r2 * std::sqrt(inv_r2);
      const double k = 3.0 * (floor_mx_[i] * rx + floor_my_[i] * ry + floor_mz_[i] * rz) * inv_r2;
      bx += (k * rx - floor_mx_[i]) * inv_r3;
      by += (k * ry - floor_my_[i]) * inv_r3;
      bz += (k * rz - floor_mz_[i]) * inv_r3;
    }
    m += 0.1 * rfu::Vec3(bx, by, bz);  // mu0/(4 pi) = 1e-7 T m/A, in uT: 0.1
  }
  if (has_gradient_) m += params_.gradient_uT_per_m * (p_W - params_.gradient_origin_W);
  return m;
}

}  // namespace simgen
