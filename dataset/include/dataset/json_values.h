#pragma once
// Vectors, matrices and quaternions as JSON arrays, the one way every manifest, summary and record
// of rfulab writes them: [x, y, z]; rows [[..], [..], [..]]; a quaternion [w, x, y, z] in its
// canonical hemisphere (w >= 0, docs/conventions.md).

#include <nlohmann/json.hpp>

#include "rfu/quat.h"

namespace dataset {

nlohmann::json Vec3Json(const rfu::Vec3& v);
nlohmann::json MatJson(const rfu::Mat3& m);
nlohmann::json QuatJson(const rfu::Quat& q);

}  // namespace dataset
