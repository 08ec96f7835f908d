#include "dataset/imu_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace dataset {

std::array<std::string, 4> QuatColumns(const std::string& name) {
  return {name + "_qw", name + "_qx", name + "_qy", name + "_qz"};
}

std::array<std::string, 3> VecColumns(const std::string& stem, const std::string& unit) {
  return {stem + "_x_" + unit, stem + "_y_" + unit, stem + "_z_" + unit};
}

TableRules ImuTableRules() {
  TableRules rules;
  rules.required.assign(kImuColumns.begin(), kImuColumns.end());
  rules.allow_nan_everywhere_else =
      true;  // extra columns (e.g. lost optical references) may be NaN
  // A magnetometer slower than the gyroscope: its three columns are NaN in the rows without a new
  // sample.
  rules.nan_allowed = {"mag_x_uT", "mag_y_uT", "mag_z_uT"};
  return rules;
}

ImuRecording ImuFromTable(const Table& t, bool csv_lines) {
  ImuRecording rec;
  const std::size_t n = t.rows();
  rec.imu.reserve(n);
  const auto& ts = t.Col("t_s");
  const std::array<const std::vector<double>*, 9> cols = {
      &t.Col("gyr_x_rad_s"), &t.Col("gyr_y_rad_s"), &t.Col("gyr_z_rad_s"),
      &t.Col("acc_x_m_s2"),  &t.Col("acc_y_m_s2"),  &t.Col("acc_z_m_s2"),
      &t.Col("mag_x_uT"),    &t.Col("mag_y_uT"),    &t.Col("mag_z_uT")};
  for (std::size_t i = 0; i < n; ++i) {
    const double mx = (*cols[6])[i], my = (*cols[7])[i], mz = (*cols[8])[i];
    const bool none = std::isnan(mx) && std::isnan(my) && std::isnan(mz);
    if (!none && !(std::isfinite(mx) && std::isfinite(my) && std::isfinite(mz))) {
      const int c = !std::isfinite(mx) ? 6 : !std::isfinite(my) ? 7 : 8;
      const std::string where = csv_lines ? fmt::format("{}:{}", t.path.string(), i + 2)
                                          : fmt::format("{}: row {}", t.path.string(), i + 1);
      throw FormatError(
          fmt::format("{}: column '{}': value '{}' is not finite: the magnetometer columns of a "
                      "row must be three finite numbers or all three nan (no new field sample)",
                      where, kImuColumns[static_cast<std::size_t>(c) + 1],
                      FormatNumber((*cols[static_cast<std::size_t>(c)])[i])));
    }
    rec.imu.t_s.push_back(ts[i]);
    rec.imu.gyr.emplace_back((*cols[0])[i], (*cols[1])[i], (*cols[2])[i]);
    rec.imu.acc.emplace_back((*cols[3])[i], (*cols[4])[i], (*cols[5])[i]);
    rec.imu.mag_uT.emplace_back((*cols[6])[i], (*cols[7])[i], (*cols[8])[i]);
  }
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const auto& name = t.columns[c];
    if (std::find(kImuColumns.begin(), kImuColumns.end(), name) == kImuColumns.end()) {
      rec.extra[name] = t.values[c];
    }
  }
  return rec;
}

ImuRecording ReadImuCsv(const std::filesystem::path& path) {
  return ImuFromTable(ReadTable(path, ImuTableRules()), true);
}

void WriteImuCsv(const std::filesystem::path& path, const rfu::ImuSeries& imu) {
  CsvWriter w(path, std::vector<std::string>(kImuColumns.begin(), kImuColumns.end()));
  for (std::size_t i = 0; i < imu.size(); ++i) {
    const auto& g = imu.gyr[i];
    const auto& a = imu.acc[i];
    const auto& m = imu.mag_uT[i];
    w.Row({imu.t_s[i], g.x(), g.y(), g.z(), a.x(), a.y(), a.z(), m.x(), m.y(), m.z()});
  }
  w.Close();
}

}  // namespace dataset
