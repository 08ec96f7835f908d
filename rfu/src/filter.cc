#include "rfu/filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rfu/filter_registry.h"
#include "rfu/magnetometer_free_filter.h"

namespace rfu {

bool StartFromTriad(const Vec3& acc, const Vec3& mag_uT, Quat* q_ES) {
  TriadStatus triad = TriadStatus::kOk;
  *q_ES = TriadInit(acc, mag_uT, &triad);
  return triad != TriadStatus::kNoGravity;
}

void RequireFiniteNonNegative(const char* params, const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(params) + "." + field + " = " + std::to_string(value) +
                                ": must be finite and >= 0");
  }
}

Quat TriadInit(const Vec3& acc, const Vec3& mag_uT, TriadStatus* status) {
  constexpr double kTiny = 1e-9;
  const double na = acc.norm();
  if (!(na > kTiny) || !std::isfinite(na)) {
    if (status) *status = TriadStatus::kNoGravity;
    return Quat::Identity();
  }
  const Vec3 up_S = acc / na;
  const Vec3 east_raw = mag_uT.cross(up_S);
  const double ne = east_raw.norm();
  if (!(ne > kTiny * std::max(1.0, mag_uT.norm())) || !std::isfinite(ne)) {
    if (status) *status = TriadStatus::kNoHeading;
    return ShortestArc(up_S, Vec3::UnitZ());  // q_ES * up_S = z_E; heading arbitrary
  }
  const Vec3 east_S = east_raw / ne;
  const Vec3 north_S = up_S.cross(east_S);
  Mat3 R_SE;  // columns: E's axes expressed in S
  R_SE.col(0) = east_S;
  R_SE.col(1) = north_S;
  R_SE.col(2) = up_S;
  if (status) *status = TriadStatus::kOk;
  return QuatFromMatrix(R_SE.transpose());
}

std::vector<Quat> EstimateBatch(OrientationFilter& filter, const ImuSeries& imu) {
  filter.Reset();
  std::vector<Quat> out;
  out.reserve(imu.size());
  for (std::size_t i = 0; i < imu.size(); ++i) {
    const double dt = i == 0 ? 0.0 : imu.t_s[i] - imu.t_s[i - 1];
    filter.Update(imu.gyr[i], imu.acc[i], imu.mag_uT[i], dt);
    out.push_back(filter.q_ES());
  }
  return out;
}

std::vector<std::string> FilterNames() {
  std::vector<std::string> names;
  for (const FilterInfo& f : Filters()) names.push_back(f.name);
  const std::size_t nine_d = names.size();
  for (std::size_t i = 0; i < nine_d; ++i) names.push_back(names[i] + std::string(kSixDSuffix));
  return names;
}

std::vector<std::string> AnalysisFilterNames() {
  std::vector<std::string> names = FilterNames();
  names.emplace_back(kTruthFilterName);
  return names;
}

std::unique_ptr<OrientationFilter> MakeFilter(std::string_view name) {
  return MakeFilter(name, FilterParams{});
}

}  // namespace rfu
