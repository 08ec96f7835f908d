#pragma once
// Magnetic field in the world frame W, m_W(p) [uT] (docs/simulation.md). This first version has the
// uniform Earth field; the spatially varying part (dipoles, gradients) plugs in behind the same Eval().

#include "rfu/quat.h"

namespace simgen {

struct EarthFieldParams {
  double strength_uT = 50.0;      // total intensity [uT]
  double inclination_deg = 60.0;  // dip below the horizon, positive down (northern hemisphere) [deg]
  double declination_deg = 0.0;   // angle of the horizontal part East of the world's +y (North) [deg]
  void Validate() const;          // throws std::invalid_argument naming the field and value
};

// The Earth field vector in W: strength * (sin(dec) cos(inc), cos(dec) cos(inc), -sin(inc)).
rfu::Vec3 EarthFieldW(const EarthFieldParams& p);

class MagneticField {
 public:
  explicit MagneticField(const EarthFieldParams& earth) : earth_W_(EarthFieldW(earth)) {}
  // m_W at the world position p_W [m].
  rfu::Vec3 Eval(const rfu::Vec3& p_W) const {
    (void)p_W;
    return earth_W_;
  }

 private:
  rfu::Vec3 earth_W_;
};

}  // namespace simgen
