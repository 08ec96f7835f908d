#include "simgen/sensors/soft_tissue.h"

#include <algorithm>
#include <cmath>

#include "rfu/units.h"

namespace simgen {
using rfu::Mat3;
using rfu::Vec3;

namespace {

Mat3 Skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

Mat3 RightJacobianSO3(const Vec3& r) {
  const double th2 = r.squaredNorm(), th = std::sqrt(th2);
  // (1 - cos th) / th^2 and (th - sin th) / th^3, by their series where they cancel.
  double c1, c2;
  if (th < 1e-4) {
    c1 = 0.5 - th2 / 24.0;
    c2 = 1.0 / 6.0 - th2 / 120.0;
  } else {
    c1 = (1 - std::cos(th)) / th2;
    c2 = (th - std::sin(th)) / (th2 * th);
  }
  const Mat3 K = Skew(r);
  return Mat3::Identity() - c1 * K + c2 * K * K;
}

SiteState AttachedSignals(const SiteState& s, const Vec3& alpha_WS_S, const AttachmentMotion& m) {
  const rfu::Quat q_SA = rfu::QuatFromRotationVector(m.r_SA);
  const Mat3 R_AS = q_SA.toRotationMatrix().transpose();
  const Vec3& w = s.gyr;
  const Vec3& p = m.p_SA_S;
  // `a` is the sensor A's state: its q_WS field holds q_WA, its p_WS_W field p_WA_W.
  SiteState a;
  const rfu::Quat& q_WS = s.q_WS;
  // No rotation: S's orientation itself, bit for bit (a tissue at rest is a rigid mounting).
  a.q_WS = m.r_SA.isZero(0.0) ? q_WS : rfu::Quat((q_WS * q_SA).normalized());  // q_WA
  a.p_WS_W = s.p_WS_W + q_WS * p;                                              // p_WA_W
  a.gyr = R_AS * w + RightJacobianSO3(m.r_SA) * m.dr_SA;
  a.acc =
      R_AS * (s.acc + alpha_WS_S.cross(p) + w.cross(w.cross(p)) + 2 * w.cross(m.v_SA_S) + m.a_SA_S);
  return a;
}

Vec3 UniformDirection(Rng& rng) {
  const double z = rng.Uniform(-1.0, 1.0);
  const double phi = rng.Uniform(0.0, 2 * rfu::kPi);
  const double rho = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
}

SoftTissueArtefact::SoftTissueArtefact(const std::vector<AdjacentDof>& dofs,
                                       const Amplitudes& amplitudes,
                                       const DampedOscillation& wobble,
                                       const DampedOscillation& impact, const Vec3& up_S, Rng& rng)
    : dofs_(dofs),
      wobble_(wobble),
      impact_(impact),
      impact_S_(-amplitudes.impact_m_s2 * up_S.normalized()),
      support_s_(std::max(wobble.support_s(), impact.support_s())) {
  std::vector<double> w_rot, w_pos;
  std::vector<Vec3> u_rot, u_pos;
  for (std::size_t j = 0; j < dofs.size(); ++j) {
    w_rot.push_back(rng.Uniform(0.5, 1.0));
    u_rot.push_back(UniformDirection(rng));
    w_pos.push_back(rng.Uniform(0.5, 1.0));
    u_pos.push_back(UniformDirection(rng));
  }
  double sum_rot = 0, sum_pos = 0;
  for (std::size_t j = 0; j < dofs.size(); ++j) sum_rot += w_rot[j], sum_pos += w_pos[j];
  for (std::size_t j = 0; j < dofs.size(); ++j) {
    a_.push_back(amplitudes.sta_rad * w_rot[j] / sum_rot / dofs[j].range_rad * u_rot[j]);
    b_.push_back(amplitudes.sta_m * w_pos[j] / sum_pos / dofs[j].range_rad * u_pos[j]);
  }
  u_r_ = amplitudes.wobble_rad * UniformDirection(rng);
  u_p_ = amplitudes.wobble_m * UniformDirection(rng);
}

void SoftTissueArtefact::SetHeelStrikes(std::vector<double> t_s, std::vector<double> weight) {
  strikes_ = std::move(t_s);
  weights_ = std::move(weight);
}

AttachmentMotion SoftTissueArtefact::Eval(double t, const double* qpos, const double* qvel,
                                          const double* qacc) const {
  AttachmentMotion m;
  for (std::size_t j = 0; j < dofs_.size(); ++j) {
    const std::size_t i = dofs_[j].index;
    m.r_SA += a_[j] * qpos[i];
    m.dr_SA += a_[j] * qvel[i];
    m.p_SA_S += b_[j] * qpos[i];
    m.v_SA_S += b_[j] * qvel[i];
    m.a_SA_S += b_[j] * qacc[i];
  }
  if (strikes_.empty()) return m;
  // The strikes whose response has not died out: t - support < t_k <= t.
  auto first = std::upper_bound(strikes_.begin(), strikes_.end(), t - support_s_);
  for (auto it = first; it != strikes_.end() && *it <= t; ++it) {
    const double e = weights_[static_cast<std::size_t>(it - strikes_.begin())];
    const DampedOscillation::Value h = wobble_.Eval(t - *it);
    m.r_SA += e * h.h * u_r_;
    m.dr_SA += e * h.dh * u_r_;
    m.p_SA_S += e * h.h * u_p_;
    m.v_SA_S += e * h.dh * u_p_;
    m.a_SA_S += e * h.ddh * u_p_;
    const DampedOscillation::Value g = impact_.Eval(t - *it);
    m.p_SA_S += e * g.h * impact_S_;
    m.v_SA_S += e * g.dh * impact_S_;
    m.a_SA_S += e * g.ddh * impact_S_;
  }
  return m;
}

}  // namespace simgen
