#pragma once
// OpenSim .mot import: the table as read, and its columns as natural cubic splines.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "simgen/motion/motion.h"
#include "simgen/motion/sampled_motion.h"

namespace simgen {

// An OpenSim .mot file as read: the columns (time first, strictly increasing, at least 4 rows) and
// values in the file's units; `in_degrees` from its header (rotational coordinates in degrees).
// Throws ScenarioError naming the file, line and column.
struct MotTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[column][row]
  bool in_degrees = true;
};
MotTable ReadMotTable(const std::filesystem::path& path);

// An OpenSim .mot joint-angle file, interpolated by natural cubic splines (continuous
// accelerations).
class MotFile {
 public:
  // Throws ScenarioError naming the file, line and column for malformed input.
  explicit MotFile(const std::filesystem::path& path);
  double duration_s() const;
  bool Has(const std::string& column) const;
  // Value and derivatives at t (seconds from the file's first row); SI (rad, m) whatever the file's
  // unit.
  Kin1 Eval(const std::string& column, double t) const;

 private:
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::shared_ptr<const SampledMotion>
      splines_;  // one column per file column (time included), in file order
};

}  // namespace simgen
