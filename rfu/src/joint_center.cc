#include "rfu/joint_center.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "rfu/zero_lag_filter.h"

namespace rfu {
namespace {

// Every sample's residual in one block, with its analytic Jacobian: f_k = a_k + K_k r_k is
// linear in r_k (K = [dw]x + [w]x[w]x), so d|f_k|/dr_k = (f_k / |f_k|)^T K_k. One block rather
// than one per sample: a block's overhead per sample was most of the fit's fixed cost
// (docs/performance.md, "RFU methods").
//
// With a loss scale c > 0 each residual r is replaced by sign(r) sqrt(rho(r^2)), rho(s) = c^2
// log(1 + s / c^2) the Cauchy loss, so that the squares sum to the robust cost; its derivative is
// rho'(r^2) r / sqrt(rho(r^2)) times r's (Gauss-Newton on the robustified residuals, Ceres'
// first-order correction; per residual, which a Ceres loss on the block cannot do).
class CentreResiduals final : public ceres::CostFunction {
 public:
  CentreResiduals(const std::vector<std::size_t>& used, const std::vector<Vec3>& a1,
                  const std::vector<Vec3>& w1, const std::vector<Vec3>& dw1,
                  const std::vector<Vec3>& a2, const std::vector<Vec3>& w2,
                  const std::vector<Vec3>& dw2, double loss_scale)
      : c_(loss_scale) {
    a1_.reserve(used.size());
    a2_.reserve(used.size());
    k1_.reserve(used.size());
    k2_.reserve(used.size());
    for (const std::size_t i : used) {
      a1_.push_back(a1[i]);
      a2_.push_back(a2[i]);
      k1_.push_back(K(w1[i], dw1[i]));
      k2_.push_back(K(w2[i], dw2[i]));
    }
    set_num_residuals(static_cast<int>(used.size()));
    mutable_parameter_block_sizes()->assign({3, 3});
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Vec3> r1(parameters[0]), r2(parameters[1]);
    for (std::size_t k = 0; k < a1_.size(); ++k) {
      const Vec3 f1 = a1_[k] + k1_[k] * r1, f2 = a2_[k] + k2_[k] * r2;
      // sqrt has an infinite derivative at 0: a tiny floor keeps the Jacobian finite (free fall).
      const double n1 = std::sqrt(f1.squaredNorm() + 1e-12),
                   n2 = std::sqrt(f2.squaredNorm() + 1e-12);
      const double r = n1 - n2;
      double scale = 1.0;  // d(robust residual) / dr
      // (Below 1e-12 c the loss is the square to rounding, and u^2 could underflow.)
      if (c_ > 0.0 && std::abs(r) > 1e-12 * c_) {
        const double u = r / c_;
        const double robust = std::copysign(c_ * std::sqrt(std::log1p(u * u)), r);
        scale = r / (robust * (1.0 + u * u));
        residuals[k] = robust;
      } else {
        residuals[k] = r;
      }
      if (jacobians != nullptr) {
        if (jacobians[0] != nullptr) {
          Eigen::Map<Eigen::RowVector3d>(jacobians[0] + 3 * k) =
              scale * (f1 / n1).transpose() * k1_[k];
        }
        if (jacobians[1] != nullptr) {
          Eigen::Map<Eigen::RowVector3d>(jacobians[1] + 3 * k) =
              -scale * (f2 / n2).transpose() * k2_[k];
        }
      }
    }
    return true;
  }

 private:
  // K r = dw x r + w x (w x r): [dw]x + w w^T - |w|^2 I.
  static Eigen::Matrix3d K(const Vec3& w, const Vec3& dw) {
    Eigen::Matrix3d m = w * w.transpose();
    m.diagonal().array() -= w.squaredNorm();
    m(0, 1) -= dw.z();
    m(0, 2) += dw.y();
    m(1, 0) += dw.z();
    m(1, 2) -= dw.x();
    m(2, 0) -= dw.y();
    m(2, 1) += dw.x();
    return m;
  }
  double c_;  // Cauchy loss scale [m/s^2]; 0: plain residuals
  std::vector<Vec3> a1_, a2_;
  std::vector<Eigen::Matrix3d> k1_, k2_;
};

}  // namespace

void JointCenterParams::Validate() const {
  if (max_samples < 20) {
    throw std::invalid_argument("JointCenterParams.max_samples = " + std::to_string(max_samples) +
                                ": must be >= 20");
  }
  if (max_iterations < 1) {
    throw std::invalid_argument(
        "JointCenterParams.max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  }
  if (!(min_rate_rad_s >= 0.0) || !std::isfinite(min_rate_rad_s)) {
    throw std::invalid_argument(
        "JointCenterParams.min_rate_rad_s = " + std::to_string(min_rate_rad_s) + ": must be >= 0");
  }
  if (!(hinge_ratio >= 0.0 && hinge_ratio < 1.0)) {
    throw std::invalid_argument("JointCenterParams.hinge_ratio = " + std::to_string(hinge_ratio) +
                                ": must be in [0, 1)");
  }
  if (!(lowpass_hz >= 0.0) || !std::isfinite(lowpass_hz)) {
    throw std::invalid_argument("JointCenterParams.lowpass_hz = " + std::to_string(lowpass_hz) +
                                ": must be >= 0");
  }
  if (!(loss_scale_m_s2 >= 0.0) || !std::isfinite(loss_scale_m_s2)) {
    throw std::invalid_argument("JointCenterParams.loss_scale_m_s2 = " +
                                std::to_string(loss_scale_m_s2) + ": must be >= 0");
  }
}

const char* ToString(JointCenterStatus status) {
  switch (status) {
    case JointCenterStatus::kOk:
      return "ok";
    case JointCenterStatus::kHingeLike:
      return "hinge_like";
    case JointCenterStatus::kTooFewSamples:
      return "too_few_samples";
    case JointCenterStatus::kNoConvergence:
      return "no_convergence";
  }
  return "?";
}

Vec3 SpecificForceAt(const Vec3& acc_S, const Vec3& gyr_S, const Vec3& dgyr_S, const Vec3& r_S) {
  return acc_S + dgyr_S.cross(r_S) + gyr_S.cross(gyr_S.cross(r_S));
}

std::vector<Vec3> AngularAcceleration(const std::vector<Vec3>& w, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("AngularAcceleration: dt_s = " + std::to_string(dt_s) +
                                ": must be > 0");
  }
  const std::size_t n = w.size();
  std::vector<Vec3> dw(n, Vec3::Zero());
  if (n < 3) return dw;
  for (std::size_t k = 0; k < n; ++k) {
    if (k >= 2 && k + 2 < n) {
      dw[k] = (-2.0 * w[k - 2] - w[k - 1] + w[k + 1] + 2.0 * w[k + 2]) / (10.0 * dt_s);
    } else if (k == 0) {
      dw[k] = (-3.0 * w[0] + 4.0 * w[1] - w[2]) / (2.0 * dt_s);
    } else if (k == n - 1) {
      dw[k] = (3.0 * w[n - 1] - 4.0 * w[n - 2] + w[n - 3]) / (2.0 * dt_s);
    } else {
      dw[k] = (w[k + 1] - w[k - 1]) / (2.0 * dt_s);
    }
  }
  return dw;
}

JointCenterResult EstimateJointCenter(const std::vector<Vec3>& a1, const std::vector<Vec3>& w1,
                                      const std::vector<Vec3>& dw1, const std::vector<Vec3>& a2,
                                      const std::vector<Vec3>& w2, const std::vector<Vec3>& dw2,
                                      const JointCenterParams& p) {
  p.Validate();
  const std::size_t n = a1.size();
  for (const auto* v : {&w1, &dw1, &a2, &w2, &dw2}) {
    if (v->size() != n) {
      throw std::invalid_argument("EstimateJointCenter: series of " + std::to_string(n) + " and " +
                                  std::to_string(v->size()) +
                                  " samples: both sensors' series must be sampled together");
    }
  }
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < n; ++i) {
    const bool finite = a1[i].allFinite() && w1[i].allFinite() && dw1[i].allFinite() &&
                        a2[i].allFinite() && w2[i].allFinite() && dw2[i].allFinite();
    const bool moving = w1[i].norm() >= p.min_rate_rad_s || w2[i].norm() >= p.min_rate_rad_s;
    if (finite && moving) usable.push_back(i);
  }
  JointCenterResult out;
  if (usable.size() < 20) return out;
  // At most max_samples, evenly spread.
  std::vector<std::size_t> used;
  const std::size_t m = std::min(usable.size(), static_cast<std::size_t>(p.max_samples));
  for (std::size_t k = 0; k < m; ++k) used.push_back(usable[k * usable.size() / m]);

  double r1[3] = {0, 0, 0}, r2[3] = {0, 0, 0};
  // Every sample's residual in one block: plain least squares from zero first, then (with a loss
  // scale) the robust cost from there. The robust cost alone from zero could settle in another
  // minimum (measured: a knee 28 cm off on ideal signals). `plain` also gives the Jacobian at the
  // solution below.
  CentreResiduals plain(used, a1, w1, dw1, a2, w2, dw2, 0.0);
  CentreResiduals robust(used, a1, w1, dw1, a2, w2, dw2, p.loss_scale_m_s2);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = p.max_iterations;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  for (CentreResiduals* cost : {&plain, &robust}) {
    if (cost == &robust && !(p.loss_scale_m_s2 > 0.0)) break;
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(cost, nullptr, r1, r2);
    ceres::Solve(options, &problem, &summary);
  }

  // The Jacobian at the solution (plain residuals, as the RMS residual below): J^T J's eigenvalues
  // are the squared singular values.
  Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
  double sum_res2 = 0.0, sum_a2 = 0.0;
  {
    std::vector<double> res(used.size()), j1(3 * used.size()), j2(3 * used.size());
    const double* params[2] = {r1, r2};
    double* jac[2] = {j1.data(), j2.data()};
    plain.Evaluate(params, res.data(), jac);
    for (std::size_t k = 0; k < used.size(); ++k) {
      Eigen::Matrix<double, 6, 1> row;
      row << j1[3 * k], j1[3 * k + 1], j1[3 * k + 2], j2[3 * k], j2[3 * k + 1], j2[3 * k + 2];
      jtj += row * row.transpose();
      sum_res2 += res[k] * res[k];
      sum_a2 += a1[used[k]].squaredNorm();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(jtj);
  const double s_min = std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
  const double s_max = std::sqrt(std::max(eig.eigenvalues()(5), 0.0));
  out.observability = s_max > 0.0 ? s_min / s_max : 0.0;
  Eigen::Matrix<double, 6, 1> x;
  x << r1[0], r1[1], r1[2], r2[0], r2[1], r2[2];
  out.status = summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE
                   ? JointCenterStatus::kOk
                   : JointCenterStatus::kNoConvergence;
  if (out.observability < p.hinge_ratio) {
    // Along the unobservable direction v every point fits: take the one nearest both sensors.
    const Eigen::Matrix<double, 6, 1> v = eig.eigenvectors().col(0);
    x -= x.dot(v) * v;
    if (out.status == JointCenterStatus::kOk) out.status = JointCenterStatus::kHingeLike;
  }
  out.r1_S1 = x.head<3>();
  out.r2_S2 = x.tail<3>();
  out.samples_used = static_cast<int>(used.size());
  out.rms_residual_m_s2 = std::sqrt(sum_res2 / static_cast<double>(used.size()));
  out.relative_residual =
      sum_a2 > 0.0 ? out.rms_residual_m_s2 / std::sqrt(sum_a2 / static_cast<double>(used.size()))
                   : 0.0;
  return out;
}

JointCenterResult FitJointCenter(const std::vector<Vec3>& a1, const std::vector<Vec3>& w1,
                                 const std::vector<Vec3>& a2, const std::vector<Vec3>& w2,
                                 double dt_s, const JointCenterParams& p) {
  p.Validate();
  const std::size_t n = a1.size();
  for (const auto* v : {&w1, &a2, &w2}) {
    if (v->size() != n) {
      throw std::invalid_argument("FitJointCenter: series of " + std::to_string(n) + " and " +
                                  std::to_string(v->size()) +
                                  " samples: both sensors' series must be sampled together");
    }
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("FitJointCenter: dt_s = " + std::to_string(dt_s) + ": must be > 0");
  }
  std::vector<Vec3> f1 = a1, g1 = w1, f2 = a2, g2 = w2;
  const double rate_hz = 1.0 / dt_s;
  if (p.lowpass_hz > 0.0 && p.lowpass_hz < 0.45 * rate_hz && n >= 2) {
    // A sample where any series is non-finite (a dropped packet): bridged by a straight line for
    // the filter, then left unusable with the samples within one cutoff period of it, where the
    // bridge's error rings through the filter.
    std::vector<bool> bad(n, false);
    for (std::size_t i = 0; i < n; ++i)
      bad[i] = !(a1[i].allFinite() && w1[i].allFinite() && a2[i].allFinite() && w2[i].allFinite());
    const auto margin = static_cast<std::size_t>(std::ceil(rate_hz / p.lowpass_hz));
    std::vector<bool> drop(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (!bad[i]) continue;
      for (std::size_t k = i >= margin ? i - margin : 0; k < std::min(n, i + margin + 1); ++k)
        drop[k] = true;
    }
    std::vector<double> x(n);
    for (std::vector<Vec3>* v : {&f1, &g1, &f2, &g2}) {
      for (int c = 0; c < 3; ++c) {
        std::size_t last = n;  // the last finite sample so far (n: none yet)
        for (std::size_t i = 0; i < n; ++i) {
          const double value = (*v)[i](c);
          if (!std::isfinite(value)) continue;
          x[i] = value;
          // Bridge the gap since `last` (or fill the leading one with this value).
          for (std::size_t k = last == n ? 0 : last + 1; k < i; ++k) {
            x[k] = last == n ? value
                             : x[last] + (value - x[last]) * static_cast<double>(k - last) /
                                             static_cast<double>(i - last);
          }
          last = i;
        }
        if (last == n) continue;  // no finite value at all: left as it is (unusable)
        for (std::size_t k = last + 1; k < n; ++k) x[k] = x[last];  // the trailing gap
        ZeroLagButterworth(&x, rate_hz, p.lowpass_hz);
        for (std::size_t i = 0; i < n; ++i)
          (*v)[i](c) = drop[i] ? std::numeric_limits<double>::quiet_NaN() : x[i];
      }
    }
  }
  return EstimateJointCenter(f1, g1, AngularAcceleration(g1, dt_s), f2, g2,
                             AngularAcceleration(g2, dt_s), p);
}

}  // namespace rfu
