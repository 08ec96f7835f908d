// Quaternion conventions (docs/conventions.md, "Quaternions"): Hamilton, scalar first [w, x, y, z];
// q_AB is the orientation of B in A, v_A = q_AB v_B; compose q_AC = q_AB q_BC. Every function takes
// one quaternion (4,) or a series (N, 4) (and vectors (3,) or (N, 3)); a single value pairs with
// every sample of a series.

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "bind.h"
#include "convert.h"
#include "rfu/euler.h"
#include "rfu/frame_conventions.h"
#include "rfu/quat.h"

namespace rfupy {

namespace {

template <typename F>
py::object MapQuat(const py::handle& q_in, const char* name, F f) {
  const Series<rfu::Quat> q = ToQuatSeries(q_in, name);
  std::vector<rfu::Quat> out;
  out.reserve(q.size());
  for (const rfu::Quat& x : q.values) out.push_back(f(x));
  if (q.single) return FromQuat(out.front());
  return FromQuats(out);
}

py::object Doubles(const std::vector<double>& v, bool single) {
  if (single) return py::float_(v.front());
  return FromDoubles(v);
}

py::object Vecs(const std::vector<rfu::Vec3>& v, bool single) {
  if (single) return FromVec3(v.front());
  return FromVec3s(v);
}

rfu::CardanSequence Sequence(const std::string& name) {
  rfu::CardanSequence s;
  if (!rfu::ParseCardanSequence(name, &s)) {
    throw std::invalid_argument(
        fmt::format("sequence: value '{}': expected one of {}", name, rfu::CardanSequenceNames()));
  }
  return s;
}

}  // namespace

void BindQuat(py::module_& m) {
  m.def(
      "quat_multiply",
      [](const py::handle& q_AB, const py::handle& q_BC) {
        const Series<rfu::Quat> a = ToQuatSeries(q_AB, "q_AB"), b = ToQuatSeries(q_BC, "q_BC");
        const std::size_t n =
            CommonLength({{"q_AB", a.size(), a.single}, {"q_BC", b.size(), b.single}});
        std::vector<rfu::Quat> out;
        out.reserve(n);
        for (std::size_t i = 0; i < n; ++i) out.push_back(a.at(i) * b.at(i));
        return a.single && b.single ? py::object(FromQuat(out.front()))
                                    : py::object(FromQuats(out));
      },
      py::arg("q_AB"), py::arg("q_BC"),
      "Hamilton product q_AC = q_AB q_BC ([w, x, y, z], (4,) or (N, 4); inputs normalised).");
  m.def(
      "quat_conjugate",
      [](const py::handle& q) {
        return MapQuat(q, "q", [](const rfu::Quat& x) { return x.conjugate(); });
      },
      py::arg("q_AB"), "q_BA = q_AB* (the inverse of a unit quaternion).");
  m.def(
      "canonical",
      [](const py::handle& q) {
        return MapQuat(q, "q", [](const rfu::Quat& x) { return rfu::Canonical(x); });
      },
      py::arg("q"), "The same rotation with w >= 0 (the hemisphere rfulab's files store).");
  m.def(
      "rotate",
      [](const py::handle& q_AB, const py::handle& v_B) {
        const Series<rfu::Quat> q = ToQuatSeries(q_AB, "q_AB");
        const Series<rfu::Vec3> v = ToVec3Series(v_B, "v_B");
        const std::size_t n =
            CommonLength({{"q_AB", q.size(), q.single}, {"v_B", v.size(), v.single}});
        std::vector<rfu::Vec3> out;
        out.reserve(n);
        for (std::size_t i = 0; i < n; ++i) out.push_back(q.at(i) * v.at(i));
        return Vecs(out, q.single && v.single);
      },
      py::arg("q_AB"), py::arg("v_B"), "v_A = q_AB v_B q_AB* (a vector in B expressed in A).");
  m.def(
      "angle_between",
      [](const py::handle& q1, const py::handle& q2) {
        const Series<rfu::Quat> a = ToQuatSeries(q1, "q1"), b = ToQuatSeries(q2, "q2");
        const std::size_t n =
            CommonLength({{"q1", a.size(), a.single}, {"q2", b.size(), b.single}});
        std::vector<double> out;
        out.reserve(n);
        for (std::size_t i = 0; i < n; ++i) out.push_back(rfu::AngleBetween(a.at(i), b.at(i)));
        return Doubles(out, a.single && b.single);
      },
      py::arg("q1"), py::arg("q2"),
      "Angle of q1* q2 in [0, pi] [rad], sign-aware (q and -q are the same rotation).");
  m.def(
      "rotation_angle",
      [](const py::handle& q_in) {
        const Series<rfu::Quat> q = ToQuatSeries(q_in, "q");
        std::vector<double> out;
        for (const rfu::Quat& x : q.values) out.push_back(rfu::RotationAngle(x));
        return Doubles(out, q.single);
      },
      py::arg("q"), "Rotation angle of q in [0, pi] [rad]: 2 atan2(|v|, |w|).");
  m.def(
      "quat_from_axis_angle",
      [](const py::handle& axis, double angle_rad) {
        return FromQuat(rfu::QuatFromAxisAngle(ToVec3(axis, "axis"), angle_rad));
      },
      py::arg("axis"), py::arg("angle_rad"),
      "Rotation by angle_rad [rad] about axis (normalised; zero axis: identity), [w, x, y, z].");
  m.def(
      "quat_from_rotation_vector",
      [](const py::handle& rotvec) {
        const Series<rfu::Vec3> v = ToVec3Series(rotvec, "rotvec");
        std::vector<rfu::Quat> out;
        for (const rfu::Vec3& x : v.values) out.push_back(rfu::QuatFromRotationVector(x));
        return v.single ? py::object(FromQuat(out.front())) : py::object(FromQuats(out));
      },
      py::arg("rotvec"), "Exponential map: rotation vector axis * angle [rad] -> [w, x, y, z].");
  m.def(
      "rotation_vector",
      [](const py::handle& q_in) {
        const Series<rfu::Quat> q = ToQuatSeries(q_in, "q");
        std::vector<rfu::Vec3> out;
        for (const rfu::Quat& x : q.values) out.push_back(rfu::RotationVector(x));
        return Vecs(out, q.single);
      },
      py::arg("q"), "Logarithm: [w, x, y, z] -> rotation vector [rad], angle in [0, pi].");
  m.def(
      "cardan",
      [](const py::handle& q_in, const std::string& sequence) {
        const rfu::CardanSequence s = Sequence(sequence);
        const Series<rfu::Quat> q = ToQuatSeries(q_in, "q");
        std::vector<rfu::Vec3> out;
        for (const rfu::Quat& x : q.values) {
          const rfu::Cardan c = rfu::CardanDecompose(s, x);
          out.emplace_back(c.a1_rad, c.a2_rad, c.a3_rad);
        }
        return Vecs(out, q.single);
      },
      py::arg("q"), py::arg("sequence") = "ZXY",
      "Intrinsic Cardan angles [a1, a2, a3] [rad] of q in `sequence` (\"ZXY\": R = Rz(a1) Rx(a2) "
      "Ry(a3)); at gimbal lock the first angle takes the whole rotation (docs/conventions.md).");
  m.def(
      "quat_from_cardan",
      [](const py::handle& angles, const std::string& sequence) {
        const rfu::CardanSequence s = Sequence(sequence);
        const Series<rfu::Vec3> a = ToVec3Series(angles, "angles_rad");
        std::vector<rfu::Quat> out;
        for (const rfu::Vec3& x : a.values) out.push_back(rfu::QuatFromCardan(s, x(0), x(1), x(2)));
        return a.single ? py::object(FromQuat(out.front())) : py::object(FromQuats(out));
      },
      py::arg("angles_rad"), py::arg("sequence") = "ZXY",
      "The inverse of cardan(): [a1, a2, a3] [rad] -> [w, x, y, z].");
  m.def(
      "convert_world_orientation",
      [](const py::handle& q_in, const std::string& from_frame, const std::string& to_frame) {
        const rfu::WorldFrame f = rfu::WorldFrameFromName(from_frame),
                              t = rfu::WorldFrameFromName(to_frame);
        return MapQuat(q_in, "q_FromS",
                       [&](const rfu::Quat& x) { return rfu::ConvertWorldOrientation(x, f, t); });
      },
      py::arg("q_FromS"), py::arg("from_frame"), py::arg("to_frame"),
      "q_ToS = q_ToFrom q_FromS between world frames \"enu\" (rfulab's) and \"ned\", canonical.");
  m.def(
      "quat_to_order",
      [](const py::handle& q_in, const std::string& order) {
        const rfu::QuatOrder o = rfu::QuatOrderFromName(order);
        const Series<rfu::Quat> q = ToQuatSeries(q_in, "q");
        std::vector<double> flat;
        for (const rfu::Quat& x : q.values) {
          const auto c = rfu::QuatToOrder(x, o);
          flat.insert(flat.end(), c.begin(), c.end());
        }
        if (q.single) return FromDoubles(flat);
        Array a({static_cast<py::ssize_t>(q.size()), py::ssize_t{4}});
        std::copy(flat.begin(), flat.end(), a.mutable_data());
        return a;
      },
      py::arg("q"), py::arg("order"),
      "The components of [w, x, y, z] quaternions in `order`: \"wxyz\" or \"xyzw\" (SciPy, ROS).");
  m.def(
      "quat_from_order",
      [](const py::handle& c_in, const std::string& order) {
        const rfu::QuatOrder o = rfu::QuatOrderFromName(order);
        // Read as raw rows of four (no normalisation), then reorder.
        const Series<rfu::Quat> raw = ToQuatSeries(c_in, "components");
        (void)raw;
        const Array a = Array::ensure(c_in);
        const auto n = static_cast<std::size_t>(a.size() / 4);
        std::vector<rfu::Quat> out;
        for (std::size_t i = 0; i < n; ++i) {
          const double* p = a.data() + 4 * i;
          out.push_back(rfu::QuatFromOrder({p[0], p[1], p[2], p[3]}, o));
        }
        return raw.single ? py::object(FromQuat(out.front())) : py::object(FromQuats(out));
      },
      py::arg("components"), py::arg("order"),
      "[w, x, y, z] quaternions from components in `order` (\"wxyz\" or \"xyzw\"), not "
      "normalised.");
}

}  // namespace rfupy
