#pragma once
// Units (docs/conventions.md): SI inside the code; anything else carries a suffix (_deg, _dps, _uT,
// _hz, _ms). Magnetic field is the one exception to "SI": it is carried in microtesla everywhere
// and named `_uT` where a name can say so, because that is what every IMU file uses.

#include <numbers>

namespace rfu {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// Standard gravity as used by the world frame W: g_W = (0, 0, -kGravity) m/s^2 (MuJoCo's default).
inline constexpr double kGravity = 9.81;

constexpr double DegToRad(double deg) { return deg * kRadPerDeg; }
constexpr double RadToDeg(double rad) { return rad * kDegPerRad; }

// Wraps an angle to (-pi, pi].
double WrapPi(double angle_rad);

}  // namespace rfu
