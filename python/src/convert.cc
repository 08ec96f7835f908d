#include "convert.h"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>

namespace rfupy {

namespace {

std::string ShapeText(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += (i ? ", " : "") + std::to_string(a.shape(i));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

Array AsArray(const py::handle& h, const char* name) {
  Array a = Array::ensure(h);
  if (!a) {
    PyErr_Clear();
    throw std::invalid_argument(
        fmt::format("{}: value of type {} is not an array of numbers", name,
                    py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>()));
  }
  return a;
}

// Rows of `width` numbers: (width,) gives one row (single), (N, width) N rows.
std::vector<double> Rows(const py::handle& h, const char* name, py::ssize_t width,
                         bool allow_single, bool* single) {
  const Array a = AsArray(h, name);
  const bool one = allow_single && a.ndim() == 1 && a.shape(0) == width;
  if (!one && !(a.ndim() == 2 && a.shape(1) == width)) {
    throw std::invalid_argument(fmt::format("{}: shape {}, expected {}(N, {})", name, ShapeText(a),
                                            allow_single ? fmt::format("({},) or ", width) : "",
                                            width));
  }
  if (single) *single = one;
  const auto n = static_cast<std::size_t>(a.size());
  std::vector<double> v(n);
  if (n) std::memcpy(v.data(), a.data(), n * sizeof(double));
  return v;
}

Series<rfu::Vec3> Vec3Rows(const py::handle& h, const char* name, bool allow_single) {
  Series<rfu::Vec3> s;
  const std::vector<double> v = Rows(h, name, 3, allow_single, &s.single);
  s.values.reserve(v.size() / 3);
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) s.values.emplace_back(v[i], v[i + 1], v[i + 2]);
  return s;
}

Series<rfu::Quat> QuatRows(const py::handle& h, const char* name, bool allow_single) {
  Series<rfu::Quat> s;
  const std::vector<double> v = Rows(h, name, 4, allow_single, &s.single);
  s.values.reserve(v.size() / 4);
  for (std::size_t i = 0; i + 3 < v.size(); i += 4) {
    s.values.push_back(rfu::QuatFromWxyz(v[i], v[i + 1], v[i + 2], v[i + 3]));
  }
  return s;
}

Array Matrix(std::size_t rows, std::size_t cols) {
  return Array({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
}

}  // namespace

rfu::Vec3 ToVec3(const py::handle& a, const char* name) {
  bool single = false;
  const std::vector<double> v = Rows(a, name, 3, true, &single);
  if (!single)
    throw std::invalid_argument(fmt::format("{}: expected one vector of shape (3,)", name));
  return {v[0], v[1], v[2]};
}

rfu::Quat ToQuat(const py::handle& a, const char* name) {
  bool single = false;
  const std::vector<double> v = Rows(a, name, 4, true, &single);
  if (!single) {
    throw std::invalid_argument(fmt::format("{}: expected one quaternion of shape (4,)", name));
  }
  return rfu::QuatFromWxyz(v[0], v[1], v[2], v[3]);
}

Series<rfu::Vec3> ToVec3Series(const py::handle& a, const char* name) {
  return Vec3Rows(a, name, true);
}
Series<rfu::Quat> ToQuatSeries(const py::handle& a, const char* name) {
  return QuatRows(a, name, true);
}
std::vector<rfu::Vec3> ToVec3s(const py::handle& a, const char* name) {
  return Vec3Rows(a, name, false).values;
}
std::vector<rfu::Quat> ToQuats(const py::handle& a, const char* name) {
  return QuatRows(a, name, false).values;
}

std::vector<double> ToDoubles(const py::handle& h, const char* name) {
  const Array a = AsArray(h, name);
  if (a.ndim() != 1) {
    throw std::invalid_argument(fmt::format("{}: shape {}, expected (N,)", name, ShapeText(a)));
  }
  std::vector<double> v(static_cast<std::size_t>(a.size()));
  if (!v.empty()) std::memcpy(v.data(), a.data(), v.size() * sizeof(double));
  return v;
}

std::optional<rfu::Vec3> ToOptionalVec3(const py::handle& a, const char* name) {
  if (a.is_none()) return std::nullopt;
  return ToVec3(a, name);
}

std::size_t CommonLength(std::initializer_list<Length> lengths) {
  const Length* first = nullptr;
  for (const Length& l : lengths) {
    if (l.single) continue;
    if (!first) {
      first = &l;
    } else if (l.n != first->n) {
      throw std::invalid_argument(
          fmt::format("{}: {} samples, but {} has {}", l.name, l.n, first->name, first->n));
    }
  }
  return first ? first->n : 1;
}

Array FromVec3(const rfu::Vec3& v) {
  Array a(3);
  auto m = a.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < 3; ++i) m(i) = v(i);
  return a;
}

Array FromQuat(const rfu::Quat& q) {
  Array a(4);
  auto m = a.mutable_unchecked<1>();
  const auto c = rfu::QuatToWxyz(q);
  for (py::ssize_t i = 0; i < 4; ++i) m(i) = c[static_cast<std::size_t>(i)];
  return a;
}

Array FromVec3s(const std::vector<rfu::Vec3>& v) {
  Array a = Matrix(v.size(), 3);
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (py::ssize_t k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = v[i](k);
  }
  return a;
}

Array FromQuats(const std::vector<rfu::Quat>& q) {
  Array a = Matrix(q.size(), 4);
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto c = rfu::QuatToWxyz(q[i]);
    for (std::size_t k = 0; k < 4; ++k) {
      m(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k)) = c[k];
    }
  }
  return a;
}

Array FromDoubles(const std::vector<double>& v) {
  Array a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(double));
  return a;
}

Array FromRows3(const std::vector<std::array<double, 3>>& rows) {
  Array a = Matrix(rows.size(), 3);
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      m(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(k)) = rows[i][k];
    }
  }
  return a;
}

py::object FromJson(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace rfupy
