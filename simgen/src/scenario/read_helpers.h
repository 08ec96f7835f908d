#pragma once
// Private to the scenario reader (scenario.cc, rig_read.cc, read_helpers.cc): the steps its parts
// share.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "scenario/yaml_fields.h"
#include "simgen/scenario/scenario.h"

namespace simgen::detail {

// A triad's full scale must hold at least one code (TriadErrorParams::range), named by its scenario
// keys in the scenario's units (`*_unit` = SI per user unit).
void RequireRangeOfAnLsb(const Fields& f, const TriadErrorParams& t, const char* range_key,
                         double range_unit, const char* lsb_key, double lsb_unit);
ManualMotionParams ReadMotion(Fields f, const ManualMotionParams& def);
// IMU error overrides in user units (deg, dps, mg, ug, %, ppm, us), converted to SI once, here.
ImuErrorParams ReadImuErrors(Fields& f, ImuErrorParams e);
nlohmann::json NumberOrNull(double v);
nlohmann::json TriadJson(const TriadErrorParams& t, const std::string& unit);
// The names of the shipped models (models/*.xml), comma separated.
std::string ShippedModels();
// Every quoted scalar of `node` closes in `text` (yaml-cpp 0.7 accepts one that never does);
// ScenarioError naming the file, line and column otherwise.
void CheckQuotedScalarsClosed(const YAML::Node& node, std::string_view text,
                              const std::filesystem::path& file);
// A name that becomes part of a file or column name: not empty, no separators, spaces or control
// characters.
bool PlainName(const std::string& n);
std::string PlainString(Fields& f, const std::string& key, const std::string& def, bool required);
std::string Names(const std::vector<std::string>& v);  // "a, b, c"

// kind: rig (rig_read.cc): the blocks of a rig scenario, checked against its model and motion.
void ReadRig(Fields& top, Scenario& s);

}  // namespace simgen::detail
