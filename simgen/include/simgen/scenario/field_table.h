#pragma once
// Field tables: one row per scenario key of a parameter struct (key, member, range, unit, doc).
// The same table drives the YAML reader (simgen/src/scenario/yaml_fields.h), the scenario's ToJson,
// the sweep's key check and the field tables of docs/scenarios.md (scenario_field_docs), so a
// default is written once: in the struct's in-class initialiser.

#include <fmt/format.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace simgen {

template <class T>
struct FieldDef {
  using Member = std::variant<double T::*, int T::*, std::uint64_t T::*, std::string T::*>;
  std::string key;  // the YAML (and manifest) key within its block
  Member member;
  double lo = 0.0, hi = 0.0;         // numbers: the accepted range, inclusive
  std::vector<std::string> choices;  // strings: the accepted values (empty: any text)
  std::string unit;                  // shown in the docs, e.g. "m/s", "%", "deg"; empty: none
  std::string doc;                   // one line for the docs
};

template <class T>
using FieldTable = std::vector<FieldDef<T>>;

// The member's value as JSON (numbers as numbers, strings as strings).
template <class T>
nlohmann::json FieldJson(const FieldDef<T>& f, const T& obj) {
  return std::visit([&](auto m) { return nlohmann::json(obj.*m); }, f.member);
}

// Every row of the table as a JSON object {key: value}.
template <class T>
nlohmann::json TableJson(const FieldTable<T>& table, const T& obj) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : table) j[f.key] = FieldJson(f, obj);
  return j;
}

// The member's value as the docs show it: `1.3`, `treadmill`.
template <class T>
std::string FieldText(const FieldDef<T>& f, const T& obj) {
  return std::visit([&](auto m) { return fmt::format("{}", obj.*m); }, f.member);
}

// The accepted values as the docs show them: "[0.3, 3]" or "treadmill, overground".
template <class T>
std::string FieldRangeText(const FieldDef<T>& f) {
  if (std::holds_alternative<std::string T::*>(f.member)) {
    std::string out;
    for (const auto& c : f.choices) out += (out.empty() ? "`" : ", `") + c + "`";
    return out.empty() ? "text" : out;
  }
  if (std::holds_alternative<double T::*>(f.member)) return fmt::format("[{}, {}]", f.lo, f.hi);
  return fmt::format("[{}, {}]", static_cast<long long>(f.lo), static_cast<long long>(f.hi));
}

}  // namespace simgen
