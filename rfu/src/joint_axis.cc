#include "rfu/joint_axis.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace rfu {
namespace {

template <typename T>
void AxisFromAngles(const T& phi, const T& theta, T* j) {
  j[0] = cos(phi) * cos(theta);
  j[1] = cos(phi) * sin(theta);
  j[2] = sin(phi);
}

// Residual of one sample, |g1 x j1| - |g2 x j2|, for the axes j1, j2.
template <typename T>
T HingeResidual(const Vec3& g1, const Vec3& g2, const T* j1, const T* j2) {
  const T c1[3] = {T(g1.y()) * j1[2] - T(g1.z()) * j1[1], T(g1.z()) * j1[0] - T(g1.x()) * j1[2],
                   T(g1.x()) * j1[1] - T(g1.y()) * j1[0]};
  const T c2[3] = {T(g2.y()) * j2[2] - T(g2.z()) * j2[1], T(g2.z()) * j2[0] - T(g2.x()) * j2[2],
                   T(g2.x()) * j2[1] - T(g2.y()) * j2[0]};
  // sqrt has an infinite derivative at 0: a tiny floor keeps the Jacobian finite for a rate along
  // the axis.
  const T n1 = sqrt(c1[0] * c1[0] + c1[1] * c1[1] + c1[2] * c1[2] + T(1e-12));
  const T n2 = sqrt(c2[0] * c2[0] + c2[1] * c2[1] + c2[2] * c2[2] + T(1e-12));
  return n1 - n2;
}

// Accelerometer residual of one sample (Olsson et al. 2020 on joint-centre accelerations),
// (a1.j1 - a2.j2) / scale.
template <typename T>
T AccResidual(const Vec3& a1, const Vec3& a2, double scale, const T* j1, const T* j2) {
  const T d1 = T(a1.x()) * j1[0] + T(a1.y()) * j1[1] + T(a1.z()) * j1[2];
  const T d2 = T(a2.x()) * j2[0] + T(a2.y()) * j2[1] + T(a2.z()) * j2[2];
  return (d1 - d2) / T(scale);
}

// The residuals of all the fit's samples as one block. Parameters: (phi1, theta1, phi2, theta2).
// The axes and their derivatives are computed once per evaluation rather than once per sample (as
// one block per sample would): the residuals and the Jacobian are the expressions of per-sample
// automatic differentiation, equal to them up to rounding (the compiler may fuse multiply-adds
// differently); the tight stopping rules make the fit insensitive to that rounding.
class AxisFitCost final : public ceres::CostFunction {
 public:
  AxisFitCost(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2,
              const std::vector<std::size_t>& used, const std::vector<Vec3>* a1,
              const std::vector<Vec3>* a2, const std::vector<std::size_t>& used_acc, double scale)
      : g1_(g1), g2_(g2), used_(used), a1_(a1), a2_(a2), used_acc_(used_acc), scale_(scale) {
    set_num_residuals(static_cast<int>(used.size() + (a1 ? used_acc.size() : 0)));
    mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* p = parameters[0];
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      Residuals(p, residuals);
      return true;
    }
    using J = ceres::Jet<double, 4>;
    const J x[4] = {J(p[0], 0), J(p[1], 1), J(p[2], 2), J(p[3], 3)};
    double* jac = jacobians[0];
    std::size_t row = 0;
    const auto put = [&](const J& r) {
      residuals[row] = r.a;
      for (int k = 0; k < 4; ++k) jac[row * 4 + static_cast<std::size_t>(k)] = r.v[k];
      ++row;
    };
    J j1[3], j2[3];
    AxisFromAngles(x[0], x[1], j1);
    AxisFromAngles(x[2], x[3], j2);
    for (const std::size_t i : used_) put(HingeResidual(g1_[i], g2_[i], j1, j2));
    if (a1_) {
      for (const std::size_t i : used_acc_) put(AccResidual((*a1_)[i], (*a2_)[i], scale_, j1, j2));
    }
    return true;
  }

 private:
  void Residuals(const double* p, double* residuals) const {
    double j1[3], j2[3];
    AxisFromAngles(p[0], p[1], j1);
    AxisFromAngles(p[2], p[3], j2);
    std::size_t row = 0;
    for (const std::size_t i : used_) residuals[row++] = HingeResidual(g1_[i], g2_[i], j1, j2);
    if (a1_) {
      for (const std::size_t i : used_acc_)
        residuals[row++] = AccResidual((*a1_)[i], (*a2_)[i], scale_, j1, j2);
    }
  }

  const std::vector<Vec3>& g1_;
  const std::vector<Vec3>& g2_;
  const std::vector<std::size_t>& used_;
  const std::vector<Vec3>* a1_;
  const std::vector<Vec3>* a2_;
  const std::vector<std::size_t>& used_acc_;
  double scale_;
};

// At most n of `idx`, evenly spread.
std::vector<std::size_t> Thin(const std::vector<std::size_t>& idx, std::size_t n) {
  std::vector<std::size_t> out;
  const std::size_t m = std::min(idx.size(), n);
  for (std::size_t k = 0; k < m; ++k) out.push_back(idx[k * idx.size() / m]);
  return out;
}

// The angles (phi, theta) of the unit vector v.
std::array<double, 2> Angles(const Vec3& v) {
  const Vec3 u = v.normalized();
  return {std::asin(std::clamp(u.z(), -1.0, 1.0)), std::atan2(u.y(), u.x())};
}

Vec3 Axis(double phi, double theta) {
  return {std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi)};
}

}  // namespace

void JointAxisParams::Validate() const {
  if (!(min_rate_rad_s >= 0.0) || !std::isfinite(min_rate_rad_s)) {
    throw std::invalid_argument(
        "JointAxisParams.min_rate_rad_s = " + std::to_string(min_rate_rad_s) + ": must be >= 0");
  }
  if (!(acc_scale_m_s2 > 0.0) || !std::isfinite(acc_scale_m_s2)) {
    throw std::invalid_argument(
        "JointAxisParams.acc_scale_m_s2 = " + std::to_string(acc_scale_m_s2) + ": must be > 0");
  }
  if (residual != JointAxisResidual::kGyr && residual != JointAxisResidual::kGyrAcc) {
    throw std::invalid_argument(
        "JointAxisParams.residual = " + std::to_string(static_cast<int>(residual)) +
        ": must be kGyr or kGyrAcc");
  }
  if (!(max_gyr_residual_ratio >= 1.0)) {
    throw std::invalid_argument("JointAxisParams.max_gyr_residual_ratio = " +
                                std::to_string(max_gyr_residual_ratio) + ": must be >= 1");
  }
  if (max_samples < 20)
    throw std::invalid_argument("JointAxisParams.max_samples = " + std::to_string(max_samples) +
                                ": must be >= 20");
  if (starts < 1)
    throw std::invalid_argument("JointAxisParams.starts = " + std::to_string(starts) +
                                ": must be >= 1");
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"function_tolerance", function_tolerance},
        {"gradient_tolerance", gradient_tolerance},
        {"parameter_tolerance", parameter_tolerance}}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      std::ostringstream text;  // std::to_string would print 1e-14 as 0.000000
      text << "JointAxisParams." << name << " = " << value << ": must be > 0";
      throw std::invalid_argument(text.str());
    }
  }
  if (!(min_identifiability >= 0.0) || !std::isfinite(min_identifiability)) {
    std::ostringstream text;
    text << "JointAxisParams.min_identifiability = " << min_identifiability << ": must be >= 0";
    throw std::invalid_argument(text.str());
  }
  if (max_iterations < 1) {
    throw std::invalid_argument(
        "JointAxisParams.max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  }
}

const char* ToString(JointAxisStatus status) {
  switch (status) {
    case JointAxisStatus::kOk:
      return "ok";
    case JointAxisStatus::kTooFewSamples:
      return "too_few_samples";
    case JointAxisStatus::kNoConvergence:
      return "no_convergence";
    case JointAxisStatus::kNotIdentifiable:
      return "not_identifiable";
  }
  return "unknown";
}

const char* ToString(JointAxisResidual residual) {
  return residual == JointAxisResidual::kGyrAcc ? "gyr_acc" : "gyr";
}

JointAxisResidual JointAxisResidualFromString(const std::string& name) {
  if (name == "gyr") return JointAxisResidual::kGyr;
  if (name == "gyr_acc") return JointAxisResidual::kGyrAcc;
  throw std::invalid_argument("joint axis residual '" + name + "': expected gyr or gyr_acc");
}

namespace {

// A unit vector perpendicular to j.
Vec3 Perpendicular(const Vec3& j) {
  const Vec3 a = std::abs(j.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return j.cross(a).normalized();
}

// JointAxisResult::identifiability of the axes (j1, j2) on the fit's rows, signed by the least
// eigenvalue (negative: not a minimum).
double Identifiability(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2,
                       const std::vector<std::size_t>& used, const std::vector<Vec3>* a1,
                       const std::vector<Vec3>* a2, const std::vector<std::size_t>& used_acc,
                       double scale, const Vec3& j1, const Vec3& j2, double rms_g1) {
  if (used.empty() || !(rms_g1 > 1e-12)) return 0.0;
  const Vec3 t[4] = {Perpendicular(j1), j1.cross(Perpendicular(j1)), Perpendicular(j2),
                     j2.cross(Perpendicular(j2))};
  // The mean squared residual at the axes turned by x (radians along the four tangents).
  const auto cost = [&](const std::array<double, 4>& x) {
    const Vec3 k1 = (j1 + x[0] * t[0] + x[1] * t[1]).normalized();
    const Vec3 k2 = (j2 + x[2] * t[2] + x[3] * t[3]).normalized();
    double ss = 0.0;
    for (const std::size_t i : used) {
      const double e = g1[i].cross(k1).norm() - g2[i].cross(k2).norm();
      ss += e * e;
    }
    std::size_t n = used.size();
    if (a1) {
      for (const std::size_t i : used_acc) {
        const double e = ((*a1)[i].dot(k1) - (*a2)[i].dot(k2)) / scale;
        ss += e * e;
      }
      n += used_acc.size();
    }
    return ss / static_cast<double>(n);
  };
  constexpr double d = 2.0 * 3.14159265358979323846 / 180.0;  // 2 deg
  const double c0 = cost({0, 0, 0, 0});
  Eigen::Matrix4d H;
  for (int i = 0; i < 4; ++i) {
    std::array<double, 4> p{}, m{};
    p[static_cast<std::size_t>(i)] = d, m[static_cast<std::size_t>(i)] = -d;
    H(i, i) = (cost(p) - 2.0 * c0 + cost(m)) / (d * d);
    for (int k = 0; k < i; ++k) {
      std::array<double, 4> pp{}, pm{}, mp{}, mm{};
      const auto ui = static_cast<std::size_t>(i), uk = static_cast<std::size_t>(k);
      pp[ui] = d, pp[uk] = d, pm[ui] = d, pm[uk] = -d, mp[ui] = -d, mp[uk] = d, mm[ui] = -d,
      mm[uk] = -d;
      H(i, k) = H(k, i) = (cost(pp) - cost(pm) - cost(mp) + cost(mm)) / (4.0 * d * d);
    }
  }
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(H).eigenvalues()(0);
  // Signed: negative where the point is no minimum (negative curvature), for the caller.
  return (lambda < 0.0 ? -1.0 : 1.0) * std::sqrt(std::abs(lambda) / 2.0) / rms_g1;
}

// The fit on both overloads' behalf: a1, a2 null for the gyroscope residual alone.
JointAxisResult Identify(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2,
                         const std::vector<Vec3>* a1, const std::vector<Vec3>* a2,
                         const JointAxisParams& p, const std::optional<Vec3>& hint1,
                         const std::optional<Vec3>& hint2) {
  p.Validate();
  if (g1.size() != g2.size() || (a1 && (a1->size() != g1.size() || a2->size() != g1.size()))) {
    throw std::invalid_argument("IdentifyJointAxis: " + std::to_string(g1.size()) + " and " +
                                std::to_string(g2.size()) + " rate samples" +
                                (a1 ? ", " + std::to_string(a1->size()) + " and " +
                                          std::to_string(a2->size()) + " acceleration samples"
                                    : std::string()) +
                                ": the series must be sampled together");
  }
  const bool with_acc = a1 != nullptr;
  std::vector<std::size_t> moving, finite_acc;
  for (std::size_t i = 0; i < g1.size(); ++i) {
    if (g1[i].allFinite() && g2[i].allFinite() && g1[i].norm() >= p.min_rate_rad_s &&
        g2[i].norm() >= p.min_rate_rad_s) {
      moving.push_back(i);
    }
    if (with_acc && (*a1)[i].allFinite() && (*a2)[i].allFinite()) finite_acc.push_back(i);
  }
  JointAxisResult out;
  out.residual = with_acc ? JointAxisResidual::kGyrAcc : JointAxisResidual::kGyr;
  if (hint1 && hint1->norm() > 0) out.j1_S1 = hint1->normalized();
  if (hint2 && hint2->norm() > 0) out.j2_S2 = hint2->normalized();
  if (moving.size() < 20) return out;
  const std::size_t cap = static_cast<std::size_t>(p.max_samples);
  const std::vector<std::size_t> used = Thin(moving, cap);
  const std::vector<std::size_t> used_acc = Thin(finite_acc, cap);
  out.samples_used = static_cast<int>(used.size());

  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opts.max_num_iterations = p.max_iterations;
  opts.logging_type = ceres::SILENT;
  opts.num_threads = 1;
  opts.function_tolerance = p.function_tolerance;
  opts.gradient_tolerance = p.gradient_tolerance;
  opts.parameter_tolerance = p.parameter_tolerance;
  // One solve from x; returns whether it converged, with the final cost.
  const auto solve = [&](std::array<double, 4>& x, double* cost) {
    ceres::Problem problem;
    problem.AddResidualBlock(new AxisFitCost(g1, g2, used, a1, a2, used_acc, p.acc_scale_m_s2),
                             nullptr, x.data());
    ceres::Solver::Summary summary;
    ceres::Solve(opts, &problem, &summary);
    *cost = summary.final_cost;
    return summary.termination_type == ceres::CONVERGENCE;
  };

  double best_cost = HUGE_VAL;
  std::array<double, 4> best{};
  bool any_converged = false;
  for (int s = 0; s < p.starts; ++s) {
    // Deterministic starts: a golden-angle spiral over the sphere for j1, the same for j2 shifted.
    const double golden = 2.399963229728653;
    const double z1 = 1.0 - 2.0 * (s + 0.5) / p.starts;
    const double z2 = 1.0 - 2.0 * ((s + p.starts / 2) % p.starts + 0.5) / p.starts;
    std::array<double, 4> x = {std::asin(z1), golden * s, std::asin(z2), golden * s + 1.0};
    double cost = HUGE_VAL;
    any_converged |= solve(x, &cost);
    if (cost < best_cost) {
      best_cost = cost;
      best = x;
    }
  }
  if (with_acc) {
    // The other relative sign, refined from the best solution with j2 flipped (Olsson et al.):
    // the accelerometer residual tells the two apart.
    const std::array<double, 2> flipped = Angles(-Axis(best[2], best[3]));
    std::array<double, 4> x = {best[0], best[1], flipped[0], flipped[1]};
    double cost = HUGE_VAL;
    any_converged |= solve(x, &cost);
    if (cost < best_cost) {
      best_cost = cost;
      best = x;
    }
  }
  Vec3 j1 = Axis(best[0], best[1]), j2 = Axis(best[2], best[3]);
  // Relative sign from the rates (gyroscope only): the axis components of the two rates correlate
  // positively.
  double corr = 0.0, sum_g1sq = 0.0, gyr_sq = 0.0, acc_sq = 0.0;
  for (const std::size_t i : used) {
    corr += g1[i].dot(j1) * g2[i].dot(j2);
    sum_g1sq += g1[i].squaredNorm();
    const double e = (g1[i].cross(j1)).norm() - (g2[i].cross(j2)).norm();
    gyr_sq += e * e;
  }
  if (with_acc) {
    for (const std::size_t i : used_acc) {
      const double e = (*a1)[i].dot(j1) - (*a2)[i].dot(j2);
      acc_sq += e * e;
    }
    out.rms_acc_residual_m_s2 =
        used_acc.empty() ? 0.0 : std::sqrt(acc_sq / static_cast<double>(used_acc.size()));
  }
  const bool has1 = hint1 && hint1->norm() > 0, has2 = hint2 && hint2->norm() > 0;
  if (has1 && has2) {
    // Both placements known: each axis takes its own hint's sign (the rate correlation is
    // unreliable when one segment barely rotates about the axis, e.g. the pelvis at the hip).
    out.j1_S1 = j1.dot(*hint1) < 0 ? -j1 : j1;
    out.j2_S2 = j2.dot(*hint2) < 0 ? -j2 : j2;
  } else {
    if (!with_acc && corr < 0.0) j2 = -j2;  // relative sign from the rates
    // Global sign: the hint (j1's, else j2's), else j1's largest component positive.
    double flip = 1.0;
    if (has1) {
      flip = j1.dot(*hint1) < 0 ? -1.0 : 1.0;
    } else if (has2) {
      flip = j2.dot(*hint2) < 0 ? -1.0 : 1.0;
    } else {
      Eigen::Index k;
      j1.cwiseAbs().maxCoeff(&k);
      flip = j1[k] < 0 ? -1.0 : 1.0;
    }
    out.j1_S1 = flip * j1;
    out.j2_S2 = flip * j2;
  }
  out.rms_residual_rad_s = std::sqrt(gyr_sq / static_cast<double>(used.size()));
  const double rms_g1 = std::sqrt(sum_g1sq / static_cast<double>(used.size()));
  out.relative_residual = rms_g1 > 1e-12 ? out.rms_residual_rad_s / rms_g1 : 0.0;
  const double signed_id =
      Identifiability(g1, g2, used, a1, a2, used_acc, p.acc_scale_m_s2, j1, j2, rms_g1);
  out.identifiability = std::max(signed_id, 0.0);
  // A flat cost first: the solver's wandering in it is what it is, not a failure to converge. But
  // where no start converged and the point is clearly no minimum (negative curvature at least as
  // large as the threshold), the failure to converge is what it is.
  const bool not_a_minimum = !any_converged && signed_id < -p.min_identifiability;
  out.status = not_a_minimum                                 ? JointAxisStatus::kNoConvergence
               : out.identifiability < p.min_identifiability ? JointAxisStatus::kNotIdentifiable
               : !any_converged                              ? JointAxisStatus::kNoConvergence
                                                             : JointAxisStatus::kOk;
  return out;
}

}  // namespace

JointAxisResult IdentifyJointAxis(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2,
                                  const JointAxisParams& p, const std::optional<Vec3>& hint1,
                                  const std::optional<Vec3>& hint2) {
  return Identify(g1, g2, nullptr, nullptr, p, hint1, hint2);
}

JointAxisResult IdentifyJointAxis(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2,
                                  const std::vector<Vec3>& a1, const std::vector<Vec3>& a2,
                                  const JointAxisParams& p, const std::optional<Vec3>& hint1,
                                  const std::optional<Vec3>& hint2) {
  p.Validate();
  if (a1.size() != g1.size() || a2.size() != g1.size()) {
    throw std::invalid_argument("IdentifyJointAxis: " + std::to_string(a1.size()) + " and " +
                                std::to_string(a2.size()) + " acceleration samples for " +
                                std::to_string(g1.size()) +
                                " rate samples: the series must be sampled together");
  }
  JointAxisResult gyr = Identify(g1, g2, nullptr, nullptr, p, hint1, hint2);
  if (p.residual == JointAxisResidual::kGyr) return gyr;
  JointAxisResult both = Identify(g1, g2, &a1, &a2, p, hint1, hint2);
  if (both.samples_used == 0) return gyr;
  // Relative residuals, each floored at 1 % of the rate: a near-perfect hinge keeps either fit.
  constexpr double kFloor = 0.01;
  const double ratio =
      std::max(both.relative_residual, kFloor) / std::max(gyr.relative_residual, kFloor);
  both.gyr_residual_ratio = ratio;
  if (ratio <= p.max_gyr_residual_ratio) return both;
  gyr.rms_acc_residual_m_s2 = both.rms_acc_residual_m_s2;
  gyr.gyr_residual_ratio = ratio;
  return gyr;
}

}  // namespace rfu
