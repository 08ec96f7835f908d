#include "rfu/joint_axis.h"

#include <ceres/ceres.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace rfu {
namespace {

template <typename T>
void AxisFromAngles(const T& phi, const T& theta, T* j) {
  j[0] = cos(phi) * cos(theta);
  j[1] = cos(phi) * sin(theta);
  j[2] = sin(phi);
}

// Residual of one sample: |g1 x j1| - |g2 x j2|. Parameters: (phi1, theta1, phi2, theta2).
struct HingeResidual {
  HingeResidual(const Vec3& g1, const Vec3& g2) : g1_(g1), g2_(g2) {}
  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    T j1[3], j2[3];
    AxisFromAngles(p[0], p[1], j1);
    AxisFromAngles(p[2], p[3], j2);
    const T c1[3] = {T(g1_.y()) * j1[2] - T(g1_.z()) * j1[1],
                     T(g1_.z()) * j1[0] - T(g1_.x()) * j1[2],
                     T(g1_.x()) * j1[1] - T(g1_.y()) * j1[0]};
    const T c2[3] = {T(g2_.y()) * j2[2] - T(g2_.z()) * j2[1],
                     T(g2_.z()) * j2[0] - T(g2_.x()) * j2[2],
                     T(g2_.x()) * j2[1] - T(g2_.y()) * j2[0]};
    // sqrt has an infinite derivative at 0: a tiny floor keeps the Jacobian finite for a rate along
    // the axis.
    const T n1 = sqrt(c1[0] * c1[0] + c1[1] * c1[1] + c1[2] * c1[2] + T(1e-12));
    const T n2 = sqrt(c2[0] * c2[0] + c2[1] * c2[1] + c2[2] * c2[2] + T(1e-12));
    residual[0] = n1 - n2;
    return true;
  }
  Vec3 g1_, g2_;
};

Vec3 Axis(double phi, double theta) {
  return {std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi)};
}

}  // namespace

void JointAxisParams::Validate() const {
  if (!(min_rate_rad_s >= 0.0) || !std::isfinite(min_rate_rad_s)) {
    throw std::invalid_argument(
        "JointAxisParams.min_rate_rad_s = " + std::to_string(min_rate_rad_s) + ": must be >= 0");
  }
  if (max_samples < 20)
    throw std::invalid_argument("JointAxisParams.max_samples = " + std::to_string(max_samples) +
                                ": must be >= 20");
  if (starts < 1)
    throw std::invalid_argument("JointAxisParams.starts = " + std::to_string(starts) +
                                ": must be >= 1");
  if (max_iterations < 1) {
    throw std::invalid_argument(
        "JointAxisParams.max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  }
}

JointAxisResult IdentifyJointAxis(const std::vector<Vec3>& g1, const std::vector<Vec3>& g2,
                                  const JointAxisParams& p, const std::optional<Vec3>& hint1,
                                  const std::optional<Vec3>& hint2) {
  p.Validate();
  if (g1.size() != g2.size()) {
    throw std::invalid_argument("IdentifyJointAxis: " + std::to_string(g1.size()) + " and " +
                                std::to_string(g2.size()) +
                                " samples: the two rate series must be sampled together");
  }
  std::vector<std::size_t> moving;
  for (std::size_t i = 0; i < g1.size(); ++i) {
    if (g1[i].allFinite() && g2[i].allFinite() && g1[i].norm() >= p.min_rate_rad_s &&
        g2[i].norm() >= p.min_rate_rad_s) {
      moving.push_back(i);
    }
  }
  JointAxisResult out;
  if (hint1 && hint1->norm() > 0) out.j1_S1 = hint1->normalized();
  if (hint2 && hint2->norm() > 0) out.j2_S2 = hint2->normalized();
  if (moving.size() < 20) return out;
  std::vector<std::size_t> used;
  const std::size_t n =
      std::min<std::size_t>(moving.size(), static_cast<std::size_t>(p.max_samples));
  for (std::size_t k = 0; k < n; ++k) used.push_back(moving[k * moving.size() / n]);
  out.samples_used = static_cast<int>(used.size());

  double best_cost = HUGE_VAL;
  std::array<double, 4> best{};
  bool any_converged = false;
  for (int s = 0; s < p.starts; ++s) {
    // Deterministic starts: a golden-angle spiral over the sphere for j1, the same for j2 shifted.
    const double golden = 2.399963229728653;
    const double z1 = 1.0 - 2.0 * (s + 0.5) / p.starts;
    const double z2 = 1.0 - 2.0 * ((s + p.starts / 2) % p.starts + 0.5) / p.starts;
    std::array<double, 4> x = {std::asin(z1), golden * s, std::asin(z2), golden * s + 1.0};
    ceres::Problem problem;
    for (const std::size_t i : used) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<HingeResidual, 1, 4>(new HingeResidual(g1[i], g2[i])),
          nullptr, x.data());
    }
    ceres::Solver::Options opts;
    opts.linear_solver_type = ceres::DENSE_QR;
    opts.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    opts.max_num_iterations = p.max_iterations;
    opts.logging_type = ceres::SILENT;
    opts.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(opts, &problem, &summary);
    any_converged |= summary.termination_type == ceres::CONVERGENCE;
    if (summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      best = x;
    }
  }
  Vec3 j1 = Axis(best[0], best[1]), j2 = Axis(best[2], best[3]);
  // Relative sign: the axis components of the two rates correlate positively.
  double corr = 0.0, sum_g1sq = 0.0;
  for (const std::size_t i : used) {
    corr += g1[i].dot(j1) * g2[i].dot(j2);
    sum_g1sq += g1[i].squaredNorm();
  }
  const bool has1 = hint1 && hint1->norm() > 0, has2 = hint2 && hint2->norm() > 0;
  if (has1 && has2) {
    // Both placements known: each axis takes its own hint's sign (the rate correlation is
    // unreliable when one segment barely rotates about the axis, e.g. the pelvis at the hip).
    out.j1_S1 = j1.dot(*hint1) < 0 ? -j1 : j1;
    out.j2_S2 = j2.dot(*hint2) < 0 ? -j2 : j2;
  } else {
    if (corr < 0.0) j2 = -j2;  // relative sign from the rates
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
  out.rms_residual_rad_s = std::sqrt(2.0 * best_cost / static_cast<double>(used.size()));
  const double rms_g1 = std::sqrt(sum_g1sq / static_cast<double>(used.size()));
  out.relative_residual = rms_g1 > 1e-12 ? out.rms_residual_rad_s / rms_g1 : 0.0;
  out.status = any_converged ? JointAxisStatus::kOk : JointAxisStatus::kNoConvergence;
  return out;
}

}  // namespace rfu
