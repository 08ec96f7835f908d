#pragma once
// numpy <-> rfu values for the bindings (docs/python.md, "Arrays"). Vectors are float64 arrays of
// shape (3,) or (N, 3); quaternions are Hamilton, scalar first [w, x, y, z], shape (4,) or (N, 4)
// (docs/conventions.md). Anything else is a ValueError (std::invalid_argument) naming the argument,
// the shape given and the shape expected.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rfu/quat.h"

namespace rfupy {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A series of N values given as one value per sample, or one value for all samples.
template <typename T>
struct Series {
  std::vector<T> values;
  bool single = false;  // given as one value (shape (3,) / (4,)): the result is one value too
  std::size_t size() const { return values.size(); }
  // Sample i of a series of n (a single value repeats).
  const T& at(std::size_t i) const { return single ? values.front() : values[i]; }
};

rfu::Vec3 ToVec3(const py::handle& a, const char* name);
rfu::Quat ToQuat(const py::handle& a, const char* name);  // normalised (rfu::QuatFromWxyz)
Series<rfu::Vec3> ToVec3Series(const py::handle& a, const char* name);           // (3,) or (N, 3)
Series<rfu::Quat> ToQuatSeries(const py::handle& a, const char* name);           // (4,) or (N, 4)
std::vector<rfu::Vec3> ToVec3s(const py::handle& a, const char* name);           // (N, 3) only
std::vector<rfu::Quat> ToQuats(const py::handle& a, const char* name);           // (N, 4) only
std::vector<double> ToDoubles(const py::handle& a, const char* name);            // (N,) only
std::optional<rfu::Vec3> ToOptionalVec3(const py::handle& a, const char* name);  // None: nullopt

// One series' length for CommonLength: a single value fits any length.
struct Length {
  const char* name;
  std::size_t n;
  bool single;
};
// The common length of several series (1 where all are single values); throws naming the first
// that differs.
std::size_t CommonLength(std::initializer_list<Length> lengths);

Array FromVec3(const rfu::Vec3& v);
Array FromQuat(const rfu::Quat& q);
Array FromVec3s(const std::vector<rfu::Vec3>& v);  // (N, 3)
Array FromQuats(
    const std::vector<rfu::Quat>& q);             // (N, 4), [w, x, y, z] as stored (no sign change)
Array FromDoubles(const std::vector<double>& v);  // (N,)
// Rows of three (N, 3).
Array FromRows3(const std::vector<std::array<double, 3>>& rows);

// JSON -> Python (dict, list, str, float, int, bool, None) through the json module.
py::object FromJson(const nlohmann::json& j);

}  // namespace rfupy
