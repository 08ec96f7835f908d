#pragma once
// OpenSim .mot import: the table as read, and its columns as natural cubic splines.

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "simgen/motion/motion.h"
#include "simgen/motion/sampled_motion.h"

namespace simgen {

// An OpenSim .mot file as read: the columns (time first, strictly increasing, at least 4 rows) and
// values in the file's units; `in_degrees` from its header's inDegrees line (rotational coordinates
// in degrees; absent: no such line). The header's nRows and nColumns (or datarows, datacolumns),
// where given, must be what the file holds. Throws ScenarioError naming the file, line and column.
struct MotTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[column][row]
  std::optional<bool> in_degrees;
};
MotTable ReadMotTable(const std::filesystem::path& path);

// A .mot column that holds a translation (OpenSim's <name>_tx, _ty, _tz), in metres whatever
// inDegrees says.
bool IsMotTranslation(const std::string& column);

// How a .mot file's numbers are to be read (docs/walking.md, "Your own motion file"): its
// rotational columns in degrees or radians (unset: as its inDegrees line says; a file without one
// is then refused), and per column a sign (+1 or -1) the values are multiplied by.
struct MotConventions {
  std::optional<bool> in_degrees;
  std::map<std::string, double> signs;
};
// Whether the rotational columns are in degrees, and who said so ("header" or "scenario"), for
// `path` read as `table` with `conventions`; ScenarioError where neither says (naming `field`, the
// scenario key that would).
struct MotUnits {
  bool in_degrees = true;
  std::string from;  // "header" or "scenario"
};
MotUnits ResolveMotUnits(const std::filesystem::path& path, const MotTable& table,
                         const MotConventions& conventions, const std::string& field);

// An OpenSim .mot joint-angle file, interpolated by natural cubic splines (continuous
// accelerations).
class MotFile {
 public:
  // Throws ScenarioError naming the file, line and column for malformed input; `field` is the
  // scenario key that sets the units where the header does not (walking.motion_in_degrees).
  MotFile(const std::filesystem::path& path, const MotConventions& conventions,
          const std::string& field);
  double duration_s() const;
  const std::filesystem::path& path() const { return path_; }
  const MotUnits& units() const { return units_; }
  const std::vector<std::string>& columns() const { return columns_; }
  // The column's values at the file's rows, SI (rad, m) and signed, as the splines hold them.
  const std::vector<double>& Values(const std::string& column) const;
  bool Has(const std::string& column) const;
  // Value and derivatives at t (seconds from the file's first row); SI (rad, m) whatever the file's
  // unit.
  Kin1 Eval(const std::string& column, double t) const;

 private:
  std::filesystem::path path_;
  MotUnits units_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> values_;  // per column, SI and signed
  std::shared_ptr<const SampledMotion>
      splines_;  // one column per file column (time included), in file order
};

}  // namespace simgen
