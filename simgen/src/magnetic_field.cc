#include "simgen/magnetic_field.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rfu/units.h"

namespace simgen {

void EarthFieldParams::Validate() const {
  if (!(strength_uT >= 0.0) || !std::isfinite(strength_uT)) {
    throw std::invalid_argument("field.earth_strength_uT = " + std::to_string(strength_uT) +
                                ": must be finite and >= 0");
  }
  if (!(std::abs(inclination_deg) <= 90.0)) {
    throw std::invalid_argument("field.earth_inclination_deg = " + std::to_string(inclination_deg) +
                                ": must be within [-90, 90]");
  }
  if (!(std::abs(declination_deg) <= 180.0)) {
    throw std::invalid_argument("field.earth_declination_deg = " + std::to_string(declination_deg) +
                                ": must be within [-180, 180]");
  }
}

rfu::Vec3 EarthFieldW(const EarthFieldParams& p) {
  const double inc = rfu::DegToRad(p.inclination_deg);
  const double dec = rfu::DegToRad(p.declination_deg);
  return p.strength_uT *
         rfu::Vec3(std::sin(dec) * std::cos(inc), std::cos(dec) * std::cos(inc), -std::sin(inc));
}

}  // namespace simgen
