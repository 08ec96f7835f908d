#include "eval/gimbal_deviation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dataset/dataset.h"
#include "dataset/error.h"
#include "rfu/euler.h"
#include "rfu/units.h"

namespace eval {

GimbalGeometry GimbalGeometry::FromManifest(const dataset::Manifest& manifest) {
  const std::string file = manifest.file().string();
  if (!manifest.gimbal) {
    throw dataset::FormatError(
        fmt::format("{}: field 'gimbal': missing (not a gimbal dataset)", file));
  }
  const dataset::GimbalInfo& g = *manifest.gimbal;
  GimbalGeometry geo;
  geo.q_S3S2_null = g.q_S3S2_null;
  geo.j2_S3 = g.j2_S3;
  if (!(geo.j2_S3.norm() > 0.5)) {
    throw dataset::FormatError(fmt::format("{}: field 'gimbal.j2_S3': is not a unit vector", file));
  }
  geo.j2_S3.normalize();
  geo.proximal_imu = g.proximal_imu;
  geo.distal_imu = g.distal_imu;
  geo.joint = g.joint;
  return geo;
}

rfu::Quat GimbalGeometry::q_S2S3(double theta_rad) const {
  return q_S3S2_null.conjugate() * rfu::QuatFromAxisAngle(j2_S3, theta_rad);
}

DeviationSeries GimbalDeviation(const std::vector<double>& t_s,
                                const std::vector<rfu::Quat>& q_E2S2,
                                const std::vector<rfu::Quat>& q_E3S3,
                                const std::vector<double>& theta_rad,
                                const GimbalGeometry& geometry) {
  const std::size_t n = t_s.size();
  if (q_E2S2.size() != n || q_E3S3.size() != n || theta_rad.size() != n) {
    throw std::invalid_argument(
        fmt::format("GimbalDeviation: lengths differ (t {}, q_E2S2 {}, q_E3S3 {}, theta {})", n,
                    q_E2S2.size(), q_E3S3.size(), theta_rad.size()));
  }
  DeviationSeries s;
  s.t_s = t_s;
  for (auto& d : s.delta_rad) d.reserve(n);
  s.angle_rad.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const rfu::Quat q_E2S3 =
        q_E2S2[i] * geometry.q_S2S3(theta_rad[i]);  // IMU3's frame via IMU2 and j2
    const rfu::Cardan via2 = rfu::CardanXYZ(q_E2S3);
    const rfu::Cardan own3 = rfu::CardanXYZ(q_E3S3[i]);
    s.delta_rad[0].push_back(rfu::WrapPi(via2.a1_rad - own3.a1_rad));
    s.delta_rad[1].push_back(rfu::WrapPi(via2.a2_rad - own3.a2_rad));
    s.delta_rad[2].push_back(rfu::WrapPi(via2.a3_rad - own3.a3_rad));
    s.angle_rad.push_back(rfu::AngleBetween(q_E3S3[i], q_E2S3));
  }
  return s;
}

TrialDeviation SummariseDeviation(const std::string& trial, const DeviationSeries& s,
                                  double subset_s, double duration_s) {
  TrialDeviation out;
  out.trial = trial;
  const int subsets = std::max(1, static_cast<int>(std::floor(duration_s / subset_s + 1e-9)));
  const double end = subsets * subset_s;
  std::array<std::vector<std::vector<double>>, 3> per_subset;
  for (auto& p : per_subset) p.assign(static_cast<std::size_t>(subsets), {});
  std::vector<std::vector<double>> angle(static_cast<std::size_t>(subsets));
  for (int a = 0; a < 3; ++a) {
    const auto& d = s.delta_rad[static_cast<std::size_t>(a)];
    if (!d.empty()) {
      const auto [mn, mx] = std::minmax_element(d.begin(), d.end());
      out.range_rad[static_cast<std::size_t>(a)] = *mx - *mn;
    }
  }
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    const double t = s.t_s[i];
    if (t > end + 1e-9) continue;
    const auto k =
        static_cast<std::size_t>(std::min(subsets - 1, static_cast<int>(std::floor(t / subset_s))));
    for (std::size_t a = 0; a < 3; ++a) per_subset[a][k].push_back(s.delta_rad[a][i]);
    angle[k].push_back(s.angle_rad[i]);
    out.angle_max_rad = std::max(out.angle_max_rad, s.angle_rad[i]);
  }
  for (std::size_t a = 0; a < 3; ++a) {
    for (const auto& v : per_subset[a]) out.subset_rmse_rad[a].push_back(Rms(v));
  }
  for (const auto& v : angle) out.subset_angle_rmse_rad.push_back(Rms(v));
  return out;
}

DeviationStudy AnalyseSubsets(std::vector<TrialDeviation> trials) {
  DeviationStudy study;
  study.trials = std::move(trials);
  if (study.trials.empty()) return study;
  study.subsets = static_cast<int>(study.trials.front().subset_angle_rmse_rad.size());
  for (std::size_t a = 0; a < 3; ++a) {
    std::vector<std::vector<double>> groups(static_cast<std::size_t>(study.subsets));
    for (const auto& t : study.trials) {
      for (std::size_t k = 0; k < groups.size() && k < t.subset_rmse_rad[a].size(); ++k) {
        groups[k].push_back(rfu::RadToDeg(t.subset_rmse_rad[a][k]));
      }
    }
    study.anova[a] = OneWayAnova(groups);
    study.posthoc[a] = BonferroniPairwise(groups, study.anova[a]);
  }
  return study;
}

}  // namespace eval
