#pragma once
// A series of IMU samples, in the sensor frame S of that IMU (docs/conventions.md, "Sensor
// models").

#include <cstddef>
#include <vector>

#include "rfu/quat.h"

namespace rfu {

struct ImuSeries {
  std::vector<double> t_s;   // sample times [s], strictly increasing
  std::vector<Vec3> gyr;     // angular rate w_WS_S [rad/s]
  std::vector<Vec3> acc;     // specific force q_WS* (a_WSo_W - g_W) [m/s^2]
  std::vector<Vec3> mag_uT;  // magnetic field q_WS* m_W(p_WoSo_W) [uT]

  std::size_t size() const { return t_s.size(); }
  void reserve(std::size_t n) {
    t_s.reserve(n);
    gyr.reserve(n);
    acc.reserve(n);
    mag_uT.reserve(n);
  }
};

}  // namespace rfu
