// Reference frame unification (rfu/rfu_methods.h, docs/rfu.md): the correction q_E1E2(t) between
// the reference frames of two IMUs' own orientation estimates, a1_E1 = q_E1E2 a2_E2 (identity = no
// correction); q_S1S2 = q_E1S1* q_E1E2 q_E2S2. Methods by name from the registry, streaming
// (rfulab.RfuStream) and batch (rfulab.estimate_correction), with default parameters.

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "bind.h"
#include "convert.h"
#include "rfu/rfu_method.h"
#include "rfu/rfu_methods.h"

namespace rfupy {

namespace {

std::vector<rfu::Interval> Intervals(const py::handle& together) {
  std::vector<rfu::Interval> out;
  for (const py::handle& item : together) {
    const auto pair = item.cast<std::vector<double>>();
    if (pair.size() != 2) {
      throw std::invalid_argument(
          fmt::format("together: item of {} numbers, expected (t_start_s, t_end_s)", pair.size()));
    }
    out.push_back({pair[0], pair[1]});
  }
  return out;
}

rfu::RfuParams Params(bool use_magnetometer) {
  rfu::RfuParams p;
  p.use_magnetometer = use_magnetometer;
  return p;
}

// The streaming form, one instance per pair and trial.
class PyRfuStream {
 public:
  PyRfuStream(const std::string& method, const py::handle& j1_S1, const py::handle& j2_S2,
              const py::handle& together, bool use_magnetometer)
      : method_(method),
        stream_(method, ToVec3(j1_S1, "j1_S1"), ToVec3(j2_S2, "j2_S2"), Params(use_magnetometer),
                Intervals(together)) {}
  Array Update(double t_s, const py::handle& q_E1S1, const py::handle& q_E2S2,
               const py::handle& gyr1, const py::handle& gyr2, const py::handle& acc1,
               const py::handle& acc2, const py::handle& mag1_uT, const py::handle& mag2_uT) {
    rfu::PairSample s;
    s.t_s = t_s;
    s.q_E1S1 = ToQuat(q_E1S1, "q_E1S1");
    s.q_E2S2 = ToQuat(q_E2S2, "q_E2S2");
    s.gyr1 = ToVec3(gyr1, "gyr1");
    s.gyr2 = ToVec3(gyr2, "gyr2");
    s.acc1 = ToVec3(acc1, "acc1");
    s.acc2 = ToVec3(acc2, "acc2");
    const rfu::Vec3 no_field = rfu::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    s.mag1_uT = mag1_uT.is_none() ? no_field : ToVec3(mag1_uT, "mag1_uT");
    s.mag2_uT = mag2_uT.is_none() ? no_field : ToVec3(mag2_uT, "mag2_uT");
    return FromQuat(stream_.Update(s));
  }
  std::string status() const { return std::string(rfu::ToString(stream_.status())); }
  double weight() const { return stream_.weight(); }
  const std::string& method() const { return method_; }

 private:
  std::string method_;
  rfu::RfuStream stream_;
};

}  // namespace

void BindRfu(py::module_& m) {
  m.def("rfu_method_names", &rfu::RfuMethodNames,
        "The RFU methods' names, in the order `rfulab estimate` runs them.");
  m.def(
      "rfu_methods",
      []() {
        py::list out;
        for (const rfu::RfuMethodInfo& info : rfu::RfuMethods()) {
          py::dict d;
          d["name"] = info.name;
          d["summary"] = info.summary;
          d["causal"] = info.causal;
          d["needs_hinge"] = info.needs_hinge;
          d["param_keys"] = info.param_keys;
          out.append(d);
        }
        return out;
      },
      "The registry: per method a dict with name, summary (one line with its source), causal "
      "(the batch equals the stream), needs_hinge and param_keys.");

  py::class_<PyRfuStream>(
      m, "RfuStream",
      "Streaming RFU method `method` (rfulab.rfu_method_names()) for one pair and trial, default "
      "parameters. j1_S1, j2_S2: the joint axis in each sensor (3,); together: the calibration "
      "movements in which both segments rotate together, [(t_start_s, t_end_s), ...] in time "
      "order; use_magnetometer False for 6D orientations.")
      .def(py::init<const std::string&, const py::handle&, const py::handle&, const py::handle&,
                    bool>(),
           py::arg("method"), py::arg("j1_S1") = FromVec3(rfu::Vec3::UnitZ()),
           py::arg("j2_S2") = FromVec3(rfu::Vec3::UnitZ()), py::arg("together") = py::list(),
           py::arg("use_magnetometer") = true)
      .def("update", &PyRfuStream::Update, py::arg("t_s"), py::arg("q_E1S1"), py::arg("q_E2S2"),
           py::arg("gyr1"), py::arg("gyr2"), py::arg("acc1"), py::arg("acc2"),
           py::arg("mag1_uT") = py::none(), py::arg("mag2_uT") = py::none(),
           "One sample: t_s [s]; both orientation estimates [w, x, y, z]; gyr [rad/s], acc "
           "[m/s^2] (at the joint centre for the joint-centre methods), mag [uT] (None: no new "
           "field sample) in each sensor frame. Returns q_E1E2 [w, x, y, z].")
      .def_property_readonly("status", &PyRfuStream::status,
                             "\"ok\", \"no_calibration\", \"one_calibration\", \"degenerate\" "
                             "or \"no_magnetometer\".")
      .def_property_readonly("weight", &PyRfuStream::weight,
                             "yi2021's fusion weight lambda in effect; NaN for other methods.")
      .def_property_readonly("method", &PyRfuStream::method);

  m.def(
      "estimate_correction",
      [](const std::string& method, const py::handle& t_s, const py::handle& q_E1S1,
         const py::handle& q_E2S2, const py::handle& gyr1, const py::handle& gyr2,
         const py::handle& acc1, const py::handle& acc2, const py::handle& mag1_uT,
         const py::handle& mag2_uT, const py::handle& j1_S1, const py::handle& j2_S2,
         const py::handle& together, const py::handle& r1_S1, const py::handle& r2_S2, bool hinge,
         bool use_magnetometer) {
        rfu::PairData d;
        d.t_s = ToDoubles(t_s, "t_s");
        d.q_E1S1 = ToQuats(q_E1S1, "q_E1S1");
        d.q_E2S2 = ToQuats(q_E2S2, "q_E2S2");
        d.gyr1 = ToVec3s(gyr1, "gyr1");
        d.gyr2 = ToVec3s(gyr2, "gyr2");
        d.acc1 = ToVec3s(acc1, "acc1");
        d.acc2 = ToVec3s(acc2, "acc2");
        d.mag1_uT = ToVec3s(mag1_uT, "mag1_uT");
        d.mag2_uT = ToVec3s(mag2_uT, "mag2_uT");
        d.j1_S1 = ToVec3(j1_S1, "j1_S1");
        d.j2_S2 = ToVec3(j2_S2, "j2_S2");
        d.together = Intervals(together);
        d.r1_S1 = ToOptionalVec3(r1_S1, "r1_S1");
        d.r2_S2 = ToOptionalVec3(r2_S2, "r2_S2");
        d.hinge = hinge;
        rfu::RfuResult r;
        {
          py::gil_scoped_release release;
          r = rfu::EstimateCorrection(method, d, Params(use_magnetometer));
        }
        py::dict out;
        out["q_E1E2"] = FromQuats(r.q_E1E2);
        out["status"] = std::string(rfu::ToString(r.status));
        out["weight"] = FromDoubles(r.weight);
        return out;
      },
      py::arg("method"), py::arg("t_s"), py::arg("q_E1S1"), py::arg("q_E2S2"), py::arg("gyr1"),
      py::arg("gyr2"), py::arg("acc1"), py::arg("acc2"), py::arg("mag1_uT"), py::arg("mag2_uT"),
      py::arg("j1_S1") = FromVec3(rfu::Vec3::UnitZ()),
      py::arg("j2_S2") = FromVec3(rfu::Vec3::UnitZ()), py::arg("together") = py::list(),
      py::arg("r1_S1") = py::none(), py::arg("r2_S2") = py::none(), py::arg("hinge") = false,
      py::arg("use_magnetometer") = true,
      "Batch: method `method` over a pair's whole series, default parameters. t_s (N,) [s]; "
      "q_E1S1, q_E2S2 (N, 4) [w, x, y, z]; gyr (N, 3) [rad/s], acc (N, 3) [m/s^2] (raw: the "
      "joint-centre methods move them to r1_S1, r2_S2 [m], estimated when None), mag (N, 3) [uT] "
      "(NaN rows: no new field sample) in each sensor frame; j1_S1, j2_S2 the joint axis; "
      "together the calibration movements [(t_start_s, t_end_s), ...]; hinge: the joint is a "
      "hinge. Returns a dict: q_E1E2 (N, 4), status, weight (yi2021's lambda per sample, else "
      "empty).");
  m.def(
      "ideal_correction",
      [](const py::handle& q_E1S1, const py::handle& q_WS1, const py::handle& q_WS2,
         const py::handle& q_E2S2) {
        const auto a = ToQuatSeries(q_E1S1, "q_E1S1"), b = ToQuatSeries(q_WS1, "q_WS1"),
                   c = ToQuatSeries(q_WS2, "q_WS2"), d = ToQuatSeries(q_E2S2, "q_E2S2");
        const std::size_t n = CommonLength({{"q_E1S1", a.size(), a.single},
                                            {"q_WS1", b.size(), b.single},
                                            {"q_WS2", c.size(), c.single},
                                            {"q_E2S2", d.size(), d.single}});
        std::vector<rfu::Quat> out;
        for (std::size_t i = 0; i < n; ++i) {
          out.push_back(rfu::IdealCorrection(a.at(i), b.at(i), c.at(i), d.at(i)));
        }
        if (a.single && b.single && c.single && d.single) return py::object(FromQuat(out[0]));
        return py::object(FromQuats(out));
      },
      py::arg("q_E1S1"), py::arg("q_WS1"), py::arg("q_WS2"), py::arg("q_E2S2"),
      "The ideal correction of a simulation: q_E1E2 = q_E1S1 q_WS1* q_WS2 q_E2S2*.");
}

}  // namespace rfupy
