#include "dataset/json_values.h"

namespace dataset {

nlohmann::json Vec3Json(const rfu::Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json MatJson(const rfu::Mat3& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

nlohmann::json QuatJson(const rfu::Quat& q) {
  const auto w = rfu::QuatToWxyz(rfu::Canonical(q));
  return {w[0], w[1], w[2], w[3]};
}

}  // namespace dataset
