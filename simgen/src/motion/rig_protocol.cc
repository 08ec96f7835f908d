#include "simgen/motion/rig_protocol.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rfu/quat.h"
#include "rfu/units.h"
#include "simgen/core/rng.h"

namespace simgen {
namespace {

using rfu::Quat;
using rfu::Vec3;

constexpr double kPi = 3.14159265358979323846;

// Quintic smootherstep of x in [0, 1] (0 below, 1 above): value, first and second derivatives
// vanish at both ends.
double Smoother(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

// 0 outside [a, b], 1 inside [a + ramp, b - ramp], quintic ramps between.
double Bump(double t, double a, double b, double ramp) {
  if (t <= a || t >= b) return 0.0;
  if (ramp <= 0.0) return 1.0;
  return std::min(Smoother((t - a) / ramp), Smoother((b - t) / ramp));
}

Quat ExpMap(const Vec3& v) {
  const double n = v.norm();
  if (n < 1e-300) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(n, v / n));
}

Vec3 LogMap(const Quat& q) {
  Eigen::AngleAxisd aa(q.w() < 0 ? Quat(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}

Quat QposQuat(const double* q) { return Quat(q[0], q[1], q[2], q[3]).normalized(); }
void SetQposQuat(const Quat& q, double* out) {
  out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
}

// The circumduction's rotation vector of amplitude a at phase wt.
Vec3 Circumduction(double a, double wt) {
  return 0.5 * a *
         Vec3(std::sin(wt), std::sin(wt + 2.0 * kPi / 3.0), std::sin(wt + 4.0 * kPi / 3.0));
}

bool Rotational(const mjModel* m, int j) {
  return m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_BALL;
}

}  // namespace

void RigCalibrationParams::Validate() const {
  const auto fail = [](const std::string& field, const std::string& value, const char* why) {
    throw std::invalid_argument(fmt::format("calibration.{} = {}: {}", field, value, why));
  };
  if (protocol != "none" && protocol != "standard")
    fail("protocol", protocol, "must be none or standard");
  if (where != "before" && where != "after" && where != "both")
    fail("where", where, "must be before, after or both");
  for (const auto& [name, v, lo, hi] :
       {std::tuple<const char*, double, double, double>{"static_s", static_s, 0.5, 600.0},
        {"functional_s", functional_s, 2.0, 600.0},
        {"together_s", together_s, 2.0, 600.0},
        {"transition_s", transition_s, 0.5, 600.0},
        {"frequency_hz", frequency_hz, 0.05, 5.0},
        {"amplitude_deg", amplitude_deg, 1.0, 90.0}}) {
    if (!(v >= lo && v <= hi)) fail(name, fmt::format("{}", v), "out of range");
  }
  for (const auto* map : {&functional, &together}) {
    for (const auto& [joint, peak] : *map) {
      if (!std::isfinite(peak) || std::abs(peak) > 180.0 || peak == 0.0) {
        fail(fmt::format("{}.{}", map == &functional ? "functional" : "together", joint),
             fmt::format("{}", peak), "must be a peak in [-180, 180] deg, not 0");
      }
    }
  }
}

RigProtocolJoints ResolveProtocolJoints(const RigCalibrationParams& p, const mjModel* m,
                                        const std::vector<std::vector<int>>& pair_chains,
                                        const std::vector<int>& imu_bodies) {
  RigProtocolJoints out;
  for (const auto& chain : pair_chains) {
    for (const int j : chain) {
      if (Rotational(m, j) &&
          std::find(out.chains.begin(), out.chains.end(), j) == out.chains.end())
        out.chains.push_back(j);
    }
  }
  std::sort(out.chains.begin(), out.chains.end());
  const auto named = [&](const std::map<std::string, double>& map) {
    std::vector<RigProtocolJoints::Move> moves;
    for (const auto& [name, peak] : map) {
      const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      if (j >= 0) moves.push_back({j, rfu::DegToRad(peak)});
    }
    std::sort(moves.begin(), moves.end(),
              [](const auto& a, const auto& b) { return a.joint < b.joint; });
    return moves;
  };
  const double amp = rfu::DegToRad(p.amplitude_deg);
  if (!p.functional.empty()) {
    out.functional = named(p.functional);
  } else {
    for (const auto& chain : pair_chains) {
      if (chain.size() != 1) continue;
      const int j = chain.front();
      double peak = amp;
      if (m->jnt_type[j] == mjJNT_HINGE) {
        if (m->jnt_limited[j]) {
          // Towards the larger side of the range from the posture (qpos0), at most 90 % of it.
          const double q0 = m->qpos0[m->jnt_qposadr[j]];
          const double up = m->jnt_range[2 * j + 1] - q0, down = q0 - m->jnt_range[2 * j];
          peak = up >= down ? std::min(amp, 0.9 * up) : -std::min(amp, 0.9 * down);
        }
      } else if (m->jnt_type[j] != mjJNT_BALL) {
        continue;
      }
      if (std::none_of(out.functional.begin(), out.functional.end(),
                       [&](const auto& mv) { return mv.joint == j; }))
        out.functional.push_back({j, peak});
    }
  }
  if (!p.together.empty()) {
    out.together = named(p.together);
  } else if (!imu_bodies.empty()) {
    // The root: the body below the world every IMU's body hangs from, with a free joint.
    int root = -1;
    bool one = true;
    for (const int b0 : imu_bodies) {
      int b = b0;
      while (b > 0 && m->body_parentid[b] != 0) b = m->body_parentid[b];
      if (root < 0) root = b;
      one = one && b == root;
    }
    if (one && root > 0) {
      for (int j = m->body_jntadr[root]; j >= 0 && j < m->body_jntadr[root] + m->body_jntnum[root];
           ++j) {
        if (m->jnt_type[j] == mjJNT_FREE) out.together.push_back({j, amp});
      }
    }
  }
  return out;
}

RigProtocol::RigProtocol(const RigCalibrationParams& params, const RigProtocolJoints& joints,
                         const RealismParams& realism, std::uint64_t seed, const mjModel* m,
                         const RigMotion& motion, double motion_s)
    : p_(params), joints_(joints), m_(m), motion_(motion), motion_s_(motion_s) {
  p_.Validate();
  for (int rep = 0; rep < 2; ++rep) {
    std::vector<double>& q = posture_q_[rep];
    q.assign(m->qpos0, m->qpos0 + m->nq);
    std::vector<double> qm(q.size()), vm(static_cast<std::size_t>(m->nv)), am(vm.size());
    motion.Eval(rep == 0 ? 0.0 : motion_s, qm.data(), vm.data(), am.data());
    for (int j = 0; j < m->njnt; ++j) {
      const int adr = m->jnt_qposadr[j];
      const int n = m->jnt_type[j] == mjJNT_FREE ? 7 : m->jnt_type[j] == mjJNT_SLIDE ? 1 : 0;
      for (int k = 0; k < n; ++k)
        q[static_cast<std::size_t>(adr + k)] = qm[static_cast<std::size_t>(adr + k)];
    }
  }
  const double T = p_.transition_s;
  double t = 0.0;
  const auto calibration = [&](int rep) {
    const char* labels[2][3] = {
        {dataset::kPhaseStaticPre, dataset::kPhaseFunctionalPre, dataset::kPhaseTogetherPre},
        {dataset::kPhaseStaticPost, dataset::kPhaseFunctionalPost, dataset::kPhaseTogetherPost}};
    const double len[3] = {p_.static_s, p_.functional_s, p_.together_s};
    bool first = true;  // (the posture between phases; to_motion, from_motion border the others)
    for (int k = 0; k < 3; ++k) {
      if (k == 1 && joints_.functional.empty()) continue;
      if (k == 2 && joints_.together.empty()) continue;
      if (!first) t += T;
      first = false;
      phases_.push_back({labels[rep][k], t, t + len[k]});
      spans_.push_back({t, t + len[k], k, rep});
      t += len[k];
    }
  };
  if (p_.before()) calibration(0);
  if (t > 0.0) {
    phases_.push_back({dataset::kPhaseToMotion, t, t + T});
    t += T;
  }
  motion_start_s_ = t;
  phases_.push_back({dataset::kPhaseMotion, t, t + motion_s_});
  t += motion_s_;
  if (p_.after()) {
    phases_.push_back({dataset::kPhaseFromMotion, t, t + T});
    t += T;
    calibration(1);
  }
  duration_s_ = t;
  blend_w_s_ = std::min(T / 3.0, 0.25);

  // Realism's imperfections, per repetition.
  posture_.resize(2), out_of_plane_.resize(2), unlock_.resize(2);
  Rng rng(seed);
  for (int rep = 0; rep < 2; ++rep) {
    for (const int j : joints_.chains) {
      const int adr = m->jnt_qposadr[j];
      const std::size_t n = m->jnt_type[j] == mjJNT_BALL ? 3 : 1;
      std::vector<double> off(n), oop(n), un(n, 0.0);
      for (auto& v : off) v = rfu::DegToRad(realism.posture_sd_deg) * rng.BoxMullerNormal();
      for (auto& v : oop) {
        v = rfu::DegToRad(
            rng.Uniform(-realism.functional_out_of_plane_deg, realism.functional_out_of_plane_deg));
      }
      if (n == 1) {
        un[0] = rfu::DegToRad(rng.Uniform(0.0, realism.knee_unlock_deg));
        if (m->jnt_limited[j]) {
          // Into the range: towards its larger side from the posture; the posture's offset folded
          // back where it would leave it.
          const double q0 = m->qpos0[adr], lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
          if (hi - q0 < q0 - lo) un[0] = -un[0];
          if (q0 + off[0] > hi || q0 + off[0] < lo) off[0] = -off[0];
        }
      }
      if (realism.posture_sd_deg > 0) posture_[rep][adr] = off;
      if (realism.functional_out_of_plane_deg > 0) out_of_plane_[rep][adr] = oop;
      if (realism.knee_unlock_deg > 0) unlock_[rep][adr] = un;
    }
  }
}

void RigProtocol::Position(double t, double* q) const {
  const int nq = m_->nq;
  const double T = p_.transition_s;
  const double M = motion_s_;
  if (t >= motion_start_s_ && t <= motion_start_s_ + M) {
    std::vector<double> qd(static_cast<std::size_t>(m_->nv)), qdd(qd.size());
    motion_.Eval(t - motion_start_s_, q, qd.data(), qdd.data());
    return;
  }
  const std::vector<double>& posture = posture_q_[t < motion_start_s_ ? 0 : 1];
  for (int i = 0; i < nq; ++i) q[i] = posture[static_cast<std::size_t>(i)];
  const double w = 2.0 * kPi * p_.frequency_hz;
  const auto add_hinge = [&](int adr, double v) { q[adr] += v; };
  // A ball joint's qpos is q_PC (its child body C in its parent P), a free joint's q_WB: turned by
  // the rotation vector v in C's own rest frame (q_PC Exp(v)) or in the world (Exp(v) q_WB).
  const auto add_rotation = [&](int adr, const Vec3& v, bool world) {
    const Quat q_PC = QposQuat(q + adr);
    SetQposQuat((world ? ExpMap(v) * q_PC : q_PC * ExpMap(v)).normalized(), q + adr);
  };
  for (const Span& s : spans_) {
    const double ramp = s.kind == 0 ? 0.5 * T : std::min(1.0, 0.25 * (s.b - s.a));
    const double a = s.kind == 0 ? s.a - 0.5 * T : s.a, b = s.kind == 0 ? s.b + 0.5 * T : s.b;
    const double e = Bump(t, a, b, ramp);
    if (e == 0.0) continue;
    const double tau = t - s.a;
    const double profile = 0.5 * (1.0 - std::cos(w * tau));
    if (s.kind == 0) {
      for (const auto& [adr, off] : posture_[static_cast<std::size_t>(s.rep)]) {
        if (off.size() == 1)
          add_hinge(adr, e * off[0]);
        else
          add_rotation(adr, e * Vec3(off[0], off[1], off[2]), false);
      }
      continue;
    }
    const std::vector<RigProtocolJoints::Move>& moves =
        s.kind == 1 ? joints_.functional : joints_.together;
    for (const auto& mv : moves) {
      const int type = m_->jnt_type[mv.joint];
      const int adr = m_->jnt_qposadr[mv.joint];
      if (type == mjJNT_BALL) {
        add_rotation(adr, e * Circumduction(mv.peak_rad, w * tau), false);
      } else if (type == mjJNT_FREE) {
        add_rotation(adr + 3, e * Circumduction(mv.peak_rad, w * tau), true);
      } else {
        add_hinge(adr, e * mv.peak_rad * profile);  // a hinge (slides are refused by the reader)
      }
    }
    const auto& extra = s.kind == 1 ? out_of_plane_[static_cast<std::size_t>(s.rep)]
                                    : unlock_[static_cast<std::size_t>(s.rep)];
    for (const auto& [adr, amp] : extra) {
      const int qadr = adr;  // (clang 14 cannot capture a structured binding)
      const bool moved = std::any_of(moves.begin(), moves.end(), [&](const auto& mv) {
        return m_->jnt_qposadr[mv.joint] == qadr;
      });
      if (moved) continue;
      if (amp.size() == 1)
        add_hinge(adr, e * amp[0] * profile);
      else
        add_rotation(adr, e * profile * Vec3(amp[0], amp[1], amp[2]), false);
    }
  }
  // to_motion, from_motion: the motion's end frame continued, blended from and to the posture.
  const bool to = t < motion_start_s_ && t > motion_start_s_ - T;
  const bool from = t > motion_start_s_ + M && t < motion_start_s_ + M + T;
  if (!to && !from) return;
  const double tb = to ? 0.0 : M;  // the motion's time it leaves from
  const double u = to ? t - motion_start_s_ : t - motion_start_s_ - M;
  const double e =
      to ? Smoother((t - (motion_start_s_ - T)) / T) : Smoother((motion_start_s_ + M + T - t) / T);
  std::vector<double> qb(static_cast<std::size_t>(nq)), vb(static_cast<std::size_t>(m_->nv)),
      ab(vb.size());
  motion_.Eval(tb, qb.data(), vb.data(), ab.data());
  const double x = u / blend_w_s_, ex = std::exp(-x * x);
  for (int j = 0; j < m_->njnt; ++j) {
    const int qa = m_->jnt_qposadr[j], va = m_->jnt_dofadr[j];
    const int type = m_->jnt_type[j];
    const auto scalar = [&](int qi, int vi) {
      const double c =
          qb[static_cast<std::size_t>(qi)] +
          (vb[static_cast<std::size_t>(vi)] * u + 0.5 * ab[static_cast<std::size_t>(vi)] * u * u) *
              ex;
      q[qi] = q[qi] + e * (c - q[qi]);
    };
    const auto rotation = [&](int qi, int vi) {
      const Vec3 om(vb[static_cast<std::size_t>(vi)], vb[static_cast<std::size_t>(vi) + 1],
                    vb[static_cast<std::size_t>(vi) + 2]);
      const Vec3 al(ab[static_cast<std::size_t>(vi)], ab[static_cast<std::size_t>(vi) + 1],
                    ab[static_cast<std::size_t>(vi) + 2]);
      // q_PC (q_WB for a free joint): the motion's end frame continued along its angular velocity
      // and acceleration in C (MuJoCo's qvel of a ball or free joint), and the posture's.
      const Quat q_PC_motion = QposQuat(qb.data() + qi) * ExpMap((om * u + 0.5 * al * u * u) * ex);
      const Quat q_PC_posture = QposQuat(q + qi);
      SetQposQuat(
          (q_PC_posture * ExpMap(e * LogMap(q_PC_posture.conjugate() * q_PC_motion))).normalized(),
          q + qi);
    };
    if (type == mjJNT_FREE) {
      for (int k = 0; k < 3; ++k) scalar(qa + k, va + k);
      rotation(qa + 3, va + 3);
    } else if (type == mjJNT_BALL) {
      rotation(qa, va);
    } else {
      scalar(qa, va);
    }
  }
}

void RigProtocol::Eval(double t, double* q, double* qd, double* qdd) const {
  const double M = motion_s_;
  if (t >= motion_start_s_ && t <= motion_start_s_ + M) {
    motion_.Eval(t - motion_start_s_, q, qd, qdd);
    return;
  }
  // Central differences of the positions (mj_differentiatePos handles every joint type in MuJoCo's
  // velocity conventions).
  constexpr double h = 2e-4;
  const std::size_t nq = static_cast<std::size_t>(m_->nq), nv = static_cast<std::size_t>(m_->nv);
  std::vector<double> qm(nq), qp(nq), v1(nv), v2(nv);
  Position(t - h, qm.data());
  Position(t, q);
  Position(t + h, qp.data());
  mj_differentiatePos(m_, v1.data(), h, qm.data(), q);
  mj_differentiatePos(m_, v2.data(), h, q, qp.data());
  for (std::size_t i = 0; i < nv; ++i) {
    qd[i] = 0.5 * (v1[i] + v2[i]);
    qdd[i] = (v2[i] - v1[i]) / h;
  }
}

}  // namespace simgen
