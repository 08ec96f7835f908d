// Joint axis (Seel 2014, Olsson 2020; rfu/joint_axis.h), joint centre (Seel 2012;
// rfu/joint_center.h), sensor-to-segment alignment (Palermo 2014; rfu/alignment.h) and joint
// angles (ISB, rfu/euler.h). Sensor frames S1 (proximal), S2 (distal); segment frames ISB (X
// anterior, Y superior, Z right); angles in rad.

#include <fmt/format.h>

#include <stdexcept>

#include "bind.h"
#include "convert.h"
#include "rfu/alignment.h"
#include "rfu/euler.h"
#include "rfu/joint_axis.h"
#include "rfu/joint_center.h"

namespace rfupy {

namespace {

rfu::Joint JointFromName(const std::string& name) {
  if (name == "hip") return rfu::Joint::kHip;
  if (name == "knee") return rfu::Joint::kKnee;
  if (name == "ankle") return rfu::Joint::kAnkle;
  throw std::invalid_argument(fmt::format("joint: value '{}': expected hip, knee or ankle", name));
}

const char* ToString(rfu::AlignmentStatus s) {
  switch (s) {
    case rfu::AlignmentStatus::kOk:
      return "ok";
    case rfu::AlignmentStatus::kNoStatic:
      return "no_static";
    case rfu::AlignmentStatus::kNoMotion:
      return "no_motion";
    case rfu::AlignmentStatus::kDegenerate:
      return "degenerate";
  }
  return "?";
}

py::dict AxisDict(const rfu::JointAxisResult& r) {
  py::dict d;
  d["j1_S1"] = FromVec3(r.j1_S1);
  d["j2_S2"] = FromVec3(r.j2_S2);
  d["status"] = ToString(r.status);
  d["samples_used"] = r.samples_used;
  d["rms_residual_rad_s"] = r.rms_residual_rad_s;
  d["relative_residual"] = r.relative_residual;
  d["identifiability"] = r.identifiability;
  d["residual"] = rfu::ToString(r.residual);
  d["rms_acc_residual_m_s2"] = r.rms_acc_residual_m_s2;
  d["gyr_residual_ratio"] = r.gyr_residual_ratio;
  return d;
}

py::object Angles(const std::vector<rfu::JointAngles>& a, bool single) {
  std::vector<std::array<double, 3>> rows;
  rows.reserve(a.size());
  for (const rfu::JointAngles& x : a)
    rows.push_back({x.flexion_rad, x.adduction_rad, x.rotation_rad});
  if (single) return FromVec3(rfu::Vec3(rows[0][0], rows[0][1], rows[0][2]));
  return FromRows3(rows);
}

}  // namespace

void BindJoint(py::module_& m) {
  m.def(
      "identify_joint_axis",
      [](const py::handle& gyr1, const py::handle& gyr2, const py::handle& acc1_J,
         const py::handle& acc2_J, const py::handle& j1_hint, const py::handle& j2_hint,
         double min_rate_rad_s) {
        rfu::JointAxisParams p;
        p.min_rate_rad_s = min_rate_rad_s;
        const auto g1 = ToVec3s(gyr1, "gyr1_S1"), g2 = ToVec3s(gyr2, "gyr2_S2");
        const auto h1 = ToOptionalVec3(j1_hint, "j1_hint_S1"),
                   h2 = ToOptionalVec3(j2_hint, "j2_hint_S2");
        if (acc1_J.is_none() != acc2_J.is_none()) {
          throw std::invalid_argument("acc1_J_S1, acc2_J_S2: give both or neither");
        }
        p.Validate();
        rfu::JointAxisResult r;
        if (acc1_J.is_none()) {
          p.residual = rfu::JointAxisResidual::kGyr;
          py::gil_scoped_release release;
          r = rfu::IdentifyJointAxis(g1, g2, p, h1, h2);
        } else {
          const auto a1 = ToVec3s(acc1_J, "acc1_J_S1"), a2 = ToVec3s(acc2_J, "acc2_J_S2");
          py::gil_scoped_release release;
          r = rfu::IdentifyJointAxis(g1, g2, a1, a2, p, h1, h2);
        }
        return AxisDict(r);
      },
      py::arg("gyr1_S1"), py::arg("gyr2_S2"), py::arg("acc1_J_S1") = py::none(),
      py::arg("acc2_J_S2") = py::none(), py::arg("j1_hint_S1") = py::none(),
      py::arg("j2_hint_S2") = py::none(), py::arg("min_rate_rad_s") = 0.5,
      "Hinge axis j1_S1, j2_S2 (unit vectors in each sensor frame) from the rates gyr1_S1, "
      "gyr2_S2 (N, 3) [rad/s] at the same instants (Seel 2014). With acc1_J_S1, acc2_J_S2 (N, 3) "
      "[m/s^2], the specific force at the joint centre in each sensor, Olsson 2020's "
      "accelerometer residual is added (gyr_acc). Hints (3,) fix the signs. Returns a dict: "
      "j1_S1, j2_S2, status, samples_used, rms_residual_rad_s, relative_residual, identifiability, "
      "residual, "
      "rms_acc_residual_m_s2, gyr_residual_ratio.");
  m.def(
      "angular_acceleration",
      [](const py::handle& gyr, double dt_s) {
        return FromVec3s(rfu::AngularAcceleration(ToVec3s(gyr, "gyr_S"), dt_s));
      },
      py::arg("gyr_S"), py::arg("dt_s"),
      "d/dt of rates (N, 3) [rad/s] sampled every dt_s [s]: (N, 3) [rad/s^2] (5-point "
      "Savitzky-Golay).");
  m.def(
      "estimate_joint_center",
      [](const py::handle& acc1, const py::handle& gyr1, const py::handle& acc2,
         const py::handle& gyr2, double dt_s) {
        const auto a1 = ToVec3s(acc1, "acc1_S1"), g1 = ToVec3s(gyr1, "gyr1_S1");
        const auto a2 = ToVec3s(acc2, "acc2_S2"), g2 = ToVec3s(gyr2, "gyr2_S2");
        CommonLength({{"acc1_S1", a1.size(), false},
                      {"gyr1_S1", g1.size(), false},
                      {"acc2_S2", a2.size(), false},
                      {"gyr2_S2", g2.size(), false}});
        if (!(dt_s > 0))
          throw std::invalid_argument(fmt::format("dt_s: value {} must be > 0", dt_s));
        rfu::JointCenterResult r;
        {
          py::gil_scoped_release release;
          r = rfu::FitJointCenter(a1, g1, a2, g2, dt_s);
        }
        py::dict d;
        d["r1_S1"] = FromVec3(r.r1_S1);
        d["r2_S2"] = FromVec3(r.r2_S2);
        d["status"] = rfu::ToString(r.status);
        d["samples_used"] = r.samples_used;
        d["rms_residual_m_s2"] = r.rms_residual_m_s2;
        d["relative_residual"] = r.relative_residual;
        d["observability"] = r.observability;
        return d;
      },
      py::arg("acc1_S1"), py::arg("gyr1_S1"), py::arg("acc2_S2"), py::arg("gyr2_S2"),
      py::arg("dt_s"),
      "Joint centre relative to each sensor, r1_S1 and r2_S2 [m], from both sensors' specific "
      "force (N, 3) [m/s^2] and rate (N, 3) [rad/s] sampled every dt_s [s] (Seel 2012, after a "
      "6-Hz zero-lag low-pass and with a Cauchy loss: "
      "rfu::FitJointCenter). Returns a "
      "dict: r1_S1, r2_S2, status (ok, hinge_like, ...), samples_used, rms_residual_m_s2, "
      "relative_residual, observability.");
  m.def(
      "align_segment",
      [](const py::handle& acc_static, const py::handle& gyr_functional, const py::handle& z_hint,
         double min_rms_rate_rad_s) {
        const rfu::AlignmentResult r = rfu::AlignSegment(
            ToVec3s(acc_static, "acc_static_S"), ToVec3s(gyr_functional, "gyr_functional_S"),
            ToVec3(z_hint, "z_hint_S"), min_rms_rate_rad_s);
        py::dict d;
        d["q_SB"] = FromQuat(r.q_SB);
        d["status"] = ToString(r.status);
        d["axis_share"] = r.axis_share;
        d["y_z_angle_rad"] = r.y_z_angle_rad;
        return d;
      },
      py::arg("acc_static_S"), py::arg("gyr_functional_S"), py::arg("z_hint_S"),
      py::arg("min_rms_rate_rad_s") = 0.2,
      "Functional calibration (Palermo 2014): the segment's Y from the mean specific force of a "
      "static upright posture (N, 3) [m/s^2], its Z from the principal rate direction of a "
      "flexion/extension (M, 3) [rad/s], its sign from z_hint_S. Returns a dict: q_SB (the "
      "segment in the sensor frame, [w, x, y, z]), status, axis_share, y_z_angle_rad.");
  m.def(
      "joint_angles",
      [](const std::string& joint, const py::handle& q_EpSp, const py::handle& q_SpBp,
         const py::handle& q_EpEd, const py::handle& q_EdSd, const py::handle& q_SdBd) {
        const rfu::Joint j = JointFromName(joint);
        const auto a = ToQuatSeries(q_EpSp, "q_EpSp"), b = ToQuatSeries(q_SpBp, "q_SpBp"),
                   c = ToQuatSeries(q_EpEd, "q_EpEd"), d = ToQuatSeries(q_EdSd, "q_EdSd"),
                   e = ToQuatSeries(q_SdBd, "q_SdBd");
        const std::size_t n = CommonLength({{"q_EpSp", a.size(), a.single},
                                            {"q_SpBp", b.size(), b.single},
                                            {"q_EpEd", c.size(), c.single},
                                            {"q_EdSd", d.size(), d.single},
                                            {"q_SdBd", e.size(), e.single}});
        std::vector<rfu::JointAngles> out;
        out.reserve(n);
        for (std::size_t i = 0; i < n; ++i) {
          out.push_back(
              rfu::JointAnglesFromEstimates(j, a.at(i), b.at(i), c.at(i), d.at(i), e.at(i)));
        }
        return Angles(out, a.single && b.single && c.single && d.single && e.single);
      },
      py::arg("joint"), py::arg("q_EpSp"), py::arg("q_SpBp"), py::arg("q_EpEd"), py::arg("q_EdSd"),
      py::arg("q_SdBd"),
      "Clinical angles [flexion, adduction, rotation] [rad] of joint \"hip\", \"knee\" or "
      "\"ankle\" from q_BpBd = (q_EpSp q_SpBp)* q_EpEd (q_EdSd q_SdBd): the proximal and distal "
      "orientation estimates, their alignments q_SB and the RFU correction q_EpEd (identity: "
      "none). Each (4,) or (N, 4); returns (3,) or (N, 3). Signs per docs/conventions.md.");
  m.def(
      "joint_angles_from_quat",
      [](const std::string& joint, const py::handle& q_BpBd) {
        const rfu::Joint j = JointFromName(joint);
        const auto q = ToQuatSeries(q_BpBd, "q_BpBd");
        std::vector<rfu::JointAngles> out;
        for (const rfu::Quat& x : q.values) out.push_back(rfu::JointAnglesFromQuat(j, x));
        return Angles(out, q.single);
      },
      py::arg("joint"), py::arg("q_BpBd"),
      "Clinical angles [flexion, adduction, rotation] [rad] of the distal segment's orientation "
      "in the proximal one (ISB: Z, X', Y''; the knee's flexion is the negated Z angle).");
  m.def(
      "quat_from_joint_angles",
      [](const std::string& joint, const py::handle& angles_rad) {
        const rfu::Joint j = JointFromName(joint);
        const auto a = ToVec3Series(angles_rad, "angles_rad");
        std::vector<rfu::Quat> out;
        for (const rfu::Vec3& x : a.values) {
          out.push_back(rfu::QuatFromJointAngles(j, {x(0), x(1), x(2), false}));
        }
        return a.single ? py::object(FromQuat(out.front())) : py::object(FromQuats(out));
      },
      py::arg("joint"), py::arg("angles_rad"),
      "The inverse of joint_angles_from_quat: [flexion, adduction, rotation] [rad] -> q_BpBd.");
}

}  // namespace rfupy
