#pragma once
// Private to the sweep sources (study/sweep.h): what the schema (sweep_schema.cc), the path
// language (sweep_path.cc), running the jobs (sweep_run.cc), the merge (sweep_merge.cc) and the
// report (sweep_report.cc) share.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "eval/tidy_csv.h"
#include "rfu/rfu_methods.h"
#include "simgen/field_table.h"
#include "simgen/scenario.h"
#include "study/sweep.h"

namespace study::sweep_internal {

// Columns of a job's result file besides the axes; an axis may not take one of these names.
extern const std::vector<std::string> kResultColumns;

// The result file's header: job, the axes' columns, then the rest of kResultColumns.
std::vector<std::string> ResultHeader(const SweepSpec& spec);

inline std::string Join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

struct Fail {
  std::filesystem::path file;
  [[noreturn]] void operator()(const std::string& field, const std::string& value,
                               const std::string& what) const {
    throw simgen::ScenarioError(fmt::format("{}: field '{}'{}: {}", file.string(), field,
                                            value.empty() ? "" : fmt::format(": value '{}'", value),
                                            what));
  }
};

// The path language of axis keys: "field.dipoles[0].p_m" as tokens, set in a YAML tree; an axis's
// default column name.
struct Token {
  bool is_index = false;
  std::string key;
  std::size_t index = 0;
};
std::vector<Token> ParsePath(const std::string& path, const std::string& field, const Fail& fail);
void SetPath(YAML::Node node, const std::vector<Token>& t, std::size_t i, const YAML::Node& value,
             const std::string& field, const std::string& path, const Fail& fail);
std::string AxisColumn(const std::string& key);

// One RFU parameter an axis can set as `rfu.<key>`: the key (flat, as the registry's
// rfu::RfuMethodInfo::param_keys name it) and the member of the nested rfu::RfuParams it sets
// (ranges as its Validate()).
struct RfuField {
  using Member = std::variant<double& (*)(rfu::RfuParams&), int& (*)(rfu::RfuParams&),
                              std::string& (*)(rfu::RfuParams&)>;
  std::string key;
  Member member;
  std::vector<std::string> choices;  // strings: the accepted values
  std::string unit;                  // empty: none
};
// Every sweepable RFU parameter; the keys are the union of the registry's param_keys (tested).
const std::vector<RfuField>& RfuFields();

// What one job runs with.
struct JobSetup {
  simgen::Scenario scenario;
  std::string filter;
  rfu::RfuParams rfu;
};

// "key=value; ...; replicate=r": the job's parameters (per_job seeds, error messages).
std::string JobParams(const SweepSpec& spec, const SweepJob& job);
// The job's scenario (the base with the axes' values set), filter and RFU parameters; creates
// `dir`. Throws simgen::ScenarioError naming the sweep file, field and value.
JobSetup Setup(const SweepSpec& spec, const SweepJob& job, const std::filesystem::path& dir);

// sweep.json: the sweep and its expanded jobs.
nlohmann::json SpecJson(const SweepSpec& spec, bool complete);

// Writes results.csv and summary.csv from the job results, then the report.
void Merge(const SweepSpec& spec, const std::filesystem::path& out, bool figures);
// report.md (and with `figures` the plots): `all` is results.csv's table, `keys` summary.csv's
// groups in first-appearance order.
void WriteReport(const SweepSpec& spec, const std::filesystem::path& out, const eval::TidyCsv& all,
                 const std::vector<std::vector<std::string>>& keys, bool figures);

}  // namespace study::sweep_internal
