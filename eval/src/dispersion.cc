// The dispersion of correction quaternions (eval/score.h, DispersionOf) and their Markley mean.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "eval/score.h"
#include "rfu/units.h"

namespace eval {
using rfu::Quat;

rfu::Quat MarkleyMean(const std::vector<Quat>& q) {
  if (q.empty()) return Quat::Identity();
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (const Quat& qi : q) {
    const Eigen::Vector4d v(qi.w(), qi.x(), qi.y(), qi.z());
    M += v * v.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d v = es.eigenvectors().col(3);  // eigenvalues ascending
  return rfu::Canonical(Quat(v(0), v(1), v(2), v(3)).normalized());
}

const char* ToString(DispersionStatus status) {
  switch (status) {
    case DispersionStatus::kOk:
      return "ok";
    case DispersionStatus::kFewerThanTwoCorrections:
      return "fewer_than_two_corrections";
  }
  return "unknown";
}

Dispersion DispersionOf(const std::vector<std::vector<Quat>>& corrections) {
  double sum = 0.0;
  int n = 0;
  for (const auto& subject : corrections) {
    if (subject.empty()) continue;
    const Quat q_S = MarkleyMean(subject);
    for (const Quat& q_ST : subject) {
      const double d = rfu::RadToDeg(rfu::AngleBetween(q_S, q_ST));
      sum += d * d;
      ++n;
    }
  }
  Dispersion d;
  d.corrections = n;
  if (n < 2) return d;
  d.deg = std::sqrt(sum / (n - 1));
  d.status = DispersionStatus::kOk;
  return d;
}

}  // namespace eval
