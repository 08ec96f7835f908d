#pragma once
// Reading YAML mappings with checked keys (private to simgen's scenario reader).

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "dataset/csv.h"
#include "rfu/filter_registry.h"
#include "rfu/quat.h"
#include "simgen/scenario/field_table.h"
#include "simgen/scenario/scenario.h"

namespace simgen::detail {
namespace fs = std::filesystem;

// A YAML mapping whose keys are checked: every key read is remembered, Finish() rejects the rest.
class Fields {
 public:
  Fields(YAML::Node node, const fs::path& file, std::string prefix)
      : node_(std::move(node)), file_(file), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      Fail(prefix_.empty() ? "(top level)" : prefix_, "", "must be a mapping");
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& value,
                         const std::string& what) const {
    const std::string v =
        value.empty() ? "" : fmt::format(": value '{}'", dataset::Shown(value, 200));
    throw ScenarioError(fmt::format("{}: field '{}'{}: {}", file_.string(), field, v, what));
  }

  std::string Path(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  YAML::Node Get(const std::string& key) {
    known_.insert(key);
    if (!node_ || !node_.IsMap()) return YAML::Node();
    return node_[key];
  }

  double Number(const std::string& key, double def, double lo, double hi) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    double v = 0.0;
    const std::string text = n.IsScalar() ? n.Scalar() : "";
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v))
      Fail(Path(key), text, "must be a number");
    // +inf is accepted only where the upper bound is +inf itself (e.g. "no saturation").
    if (std::isnan(v) || (std::isinf(v) && !(std::isinf(hi) && v == hi)))
      Fail(Path(key), text, "must be finite");
    if (!(v >= lo && v <= hi))
      Fail(Path(key), text, fmt::format("must be within [{}, {}]", lo, hi));
    return v;
  }

  // The elements of a sequence, each as a Fields (a mapping) named key[i].
  std::vector<Fields> Items(const std::string& key) {
    const YAML::Node n = Get(key);
    std::vector<Fields> out;
    if (!n || n.IsNull()) return out;
    if (!n.IsSequence()) Fail(Path(key), "", "must be a list");
    for (std::size_t i = 0; i < n.size(); ++i)
      out.emplace_back(n[i], file_, fmt::format("{}[{}]", Path(key), i));
    return out;
  }

  // The keys of a mapping whose keys are names (e.g. IMU names).
  std::vector<std::string> Keys() const {
    std::vector<std::string> out;
    if (node_ && node_.IsMap()) {
      for (const auto& kv : node_) out.push_back(KeyText(kv.first));
    }
    return out;
  }

  // A key as text; a list or mapping used as a key (YAML's "? [a, b]") is refused.
  std::string KeyText(const YAML::Node& key) const {
    if (!key.IsScalar()) {
      throw ScenarioError(fmt::format("{}:{}: field '{}': a key must be a plain name, not a {}",
                                      file_.string(), key.Mark().line + 1,
                                      prefix_.empty() ? "(top level)" : prefix_,
                                      key.IsSequence() ? "list"
                                      : key.IsMap()    ? "mapping"
                                                       : "null"));
    }
    if (!dataset::ValidUtf8(key.Scalar())) {
      throw ScenarioError(fmt::format("{}:{}: key '{}' is not valid UTF-8 text", file_.string(),
                                      key.Mark().line + 1, dataset::Shown(key.Scalar(), 60)));
    }
    return key.Scalar();
  }

  bool Has(const std::string& key) const { return node_ && node_.IsMap() && node_[key]; }

  long long Integer(const std::string& key, long long def, long long lo, long long hi) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    long long v = 0;
    const std::string text = n.IsScalar() ? n.Scalar() : "";
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v))
      Fail(Path(key), text, "must be an integer");
    if (v < lo || v > hi) Fail(Path(key), text, fmt::format("must be within [{}, {}]", lo, hi));
    return v;
  }

  std::string String(const std::string& key, const std::string& def,
                     const std::vector<std::string>& allowed = {}) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    if (!n.IsScalar()) Fail(Path(key), "", "must be a string");
    const std::string v = n.Scalar();
    // Strings go into manifest.json, which is UTF-8 (raw bytes or escapes such as "\ud800" can be
    // invalid).
    if (!dataset::ValidUtf8(v)) Fail(Path(key), v, "is not valid UTF-8 text");
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(Path(key), v, "must be one of: " + list);
    }
    return v;
  }

  rfu::Mat3 Matrix(const std::string& key, const rfu::Mat3& def) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    if (!n.IsSequence() || n.size() != 3) Fail(Path(key), "", "must be a 3x3 list of lists");
    rfu::Mat3 out;
    for (std::size_t i = 0; i < 3; ++i) {
      if (!n[i].IsSequence() || n[i].size() != 3)
        Fail(fmt::format("{}[{}]", Path(key), i), "", "must be a list of 3 numbers");
      for (std::size_t j = 0; j < 3; ++j) {
        double v = 0.0;
        const std::string text = n[i][j].IsScalar() ? n[i][j].Scalar() : "";
        if (!n[i][j].IsScalar() || !YAML::convert<double>::decode(n[i][j], v) ||
            !std::isfinite(v)) {
          Fail(fmt::format("{}[{}][{}]", Path(key), i, j), text, "must be a finite number");
        }
        out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v;
      }
    }
    return out;
  }

  rfu::Vec3 Vector(const std::string& key, const rfu::Vec3& def, double lo, double hi) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return def;
    if (n.IsScalar()) {
      const double v = Number(key, 0.0, lo, hi);
      return rfu::Vec3::Constant(v);
    }
    if (!n.IsSequence() || n.size() != 3)
      Fail(Path(key), "", "must be a number or a list of 3 numbers");
    rfu::Vec3 out;
    for (std::size_t i = 0; i < 3; ++i) {
      double v = 0.0;
      const std::string text = n[i].IsScalar() ? n[i].Scalar() : "";
      if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
        Fail(fmt::format("{}[{}]", Path(key), i), text, "must be a finite number");
      }
      if (!(v >= lo && v <= hi))
        Fail(fmt::format("{}[{}]", Path(key), i), text,
             fmt::format("must be within [{}, {}]", lo, hi));
      out[static_cast<Eigen::Index>(i)] = v;
    }
    return out;
  }

  Fields Sub(const std::string& key) { return Fields(Get(key), file_, Path(key)); }

  void Finish() const {
    if (!node_ || !node_.IsMap()) return;
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      const std::string key = KeyText(kv.first);
      if (!seen.insert(key).second) {
        throw ScenarioError(fmt::format("{}:{}: key '{}' appears twice", file_.string(),
                                        kv.first.Mark().line + 1, Path(key)));
      }
      if (known_.count(key)) continue;
      const std::string best = ClosestName(key, {known_.begin(), known_.end()});
      const std::string hint = best.empty() ? "" : fmt::format(" (did you mean '{}'?)", Path(best));
      throw ScenarioError(fmt::format("{}:{}: unknown key '{}'{}", file_.string(),
                                      kv.first.Mark().line + 1, Path(key), hint));
    }
  }

 private:
  YAML::Node node_;
  fs::path file_;
  std::string prefix_;
  std::set<std::string> known_;
};

// Reads every row of `table` into `obj`; the values already in `obj` are the defaults.
template <class T>
void ReadTable(Fields& f, const FieldTable<T>& table, T& obj) {
  for (const auto& d : table) {
    std::visit(
        [&](auto m) {
          using V = std::remove_reference_t<decltype(obj.*m)>;
          if constexpr (std::is_same_v<V, double>) {
            obj.*m = f.Number(d.key, obj.*m, d.lo, d.hi);
          } else if constexpr (std::is_same_v<V, std::string>) {
            obj.*m = f.String(d.key, obj.*m, d.choices);
          } else {
            obj.*m = static_cast<V>(f.Integer(d.key, static_cast<long long>(obj.*m),
                                              static_cast<long long>(d.lo),
                                              static_cast<long long>(d.hi)));
          }
        },
        d.member);
  }
}

// Reads every filter's block analysis.<filter> of the registry (rfu/filter_registry.h) into `p`
// through `analysis`; the values already in `p` are the defaults. Each filter's own Validate()
// then runs: a combination it refuses is reported naming the block and the field.
inline void ReadFilterParams(Fields& analysis, rfu::FilterParams& p) {
  for (const rfu::FilterInfo& info : rfu::Filters()) {
    Fields b = analysis.Sub(info.name);
    for (const rfu::FilterParamDef& d : info.params) {
      if (d.is_number()) {
        d.number(p) = b.Number(d.key, d.number(p), d.lo, d.hi);
      } else {
        d.text(p) = b.String(d.key, d.text(p), d.choices);
      }
    }
    b.Finish();
    try {
      info.make(p);
    } catch (const std::invalid_argument& e) {
      analysis.Fail(analysis.Path(info.name), "", e.what());
    }
  }
}

}  // namespace simgen::detail
