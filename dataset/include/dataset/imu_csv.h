#pragma once
// IMU sample files (docs/dataset_format.md): the column names of docs/conventions.md, the same as
// the BROAD benchmark's CSVs, so the reader takes a real device's recording as it takes a simulated
// one.

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dataset/csv.h"
#include "rfu/imu.h"

namespace dataset {

inline constexpr std::array<const char*, 10> kImuColumns = {
    "t_s",        "gyr_x_rad_s", "gyr_y_rad_s", "gyr_z_rad_s", "acc_x_m_s2",
    "acc_y_m_s2", "acc_z_m_s2",  "mag_x_uT",    "mag_y_uT",    "mag_z_uT"};

// Column names of a quaternion named by its frames: QuatColumns("q_WS") = q_WS_qw, q_WS_qx, ...
std::array<std::string, 4> QuatColumns(const std::string& name);
// Column names of a 3-vector: VecColumns("gyr", "rad_s") = gyr_x_rad_s, gyr_y_rad_s, gyr_z_rad_s.
std::array<std::string, 3> VecColumns(const std::string& stem, const std::string& unit);

struct ImuRecording {
  rfu::ImuSeries imu;
  // Every other numeric column, by name (e.g. BROAD's ref_qw..ref_qz and movement). NaN is allowed
  // here.
  std::map<std::string, std::vector<double>> extra;
};

// Reads and validates an IMU CSV: the ten columns must be present with these units, finite (but for
// rows whose three magnetometer columns are all nan: no new field sample from a magnetometer slower
// than the gyroscope), and t_s strictly increasing. Throws FormatError naming file, line, column
// and value.
ImuRecording ReadImuCsv(const std::filesystem::path& path);

// The rules ReadImuCsv reads with, and the recording of a table read with them (from CSV, where
// row i is on line i + 2, or from HDF5, csv_lines false: row i + 1).
TableRules ImuTableRules();
ImuRecording ImuFromTable(const Table& table, bool csv_lines);

// Writes the ten columns of docs/conventions.md.
void WriteImuCsv(const std::filesystem::path& path, const rfu::ImuSeries& imu);

}  // namespace dataset
