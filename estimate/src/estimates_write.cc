// The sink of the estimates (estimate/estimate.h): their files, named by eval/estimates_files.h.
#include "estimates_write.h"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <nlohmann/json.hpp>

#include "dataset/csv.h"
#include "dataset/dataset.h"
#include "dataset/json_values.h"
#include "estimate/estimate.h"
#include "eval/estimates_files.h"
#include "rfu/quat.h"
#include "rfulab/version.h"

namespace eval {
namespace fs = std::filesystem;
using dataset::QuatJson;
using dataset::Vec3Json;
using nlohmann::json;

namespace {

json SummaryJson(const TrialEstimates& t) {
  json summary = {{"trial", t.trial},
                  {"filter", t.filter},
                  {"pairs", json::object()},
                  {"alignments", json::object()}};
  if (!t.calibration_pre.empty())
    summary["calibration"] = {{"pre", t.calibration_pre}, {"post", t.calibration_post}};
  for (const AlignmentEstimate& a : t.alignments) {
    json aj = {{"q_SB", QuatJson(a.q_SB)}, {"method", a.method}, {"ok", a.ok}};
    if (a.axis_share) aj["axis_share"] = *a.axis_share;
    if (a.heading_deg) aj["heading_deg"] = *a.heading_deg;
    if (a.error_deg) aj["error_deg"] = *a.error_deg;
    summary["alignments"][a.imu] = aj;
  }
  for (const PairEstimates& p : t.pairs) {
    json pj = {{"proximal", p.proximal},
               {"distal", p.distal},
               {"joint_axis",
                {{"j1_S1", Vec3Json(p.axis.j1_S1)},
                 {"j2_S2", Vec3Json(p.axis.j2_S2)},
                 {"ok", p.axis.ok},
                 {"status", p.axis.status},
                 {"identifiability", p.axis.identifiability},
                 {"relative_residual", p.axis.relative_residual},
                 {"samples", p.axis.samples},
                 {"residual", p.axis.residual},
                 {"rms_acc_residual_m_s2", p.axis.rms_acc_residual_m_s2},
                 {"gyr_residual_ratio", p.axis.gyr_residual_ratio}}},
               {"methods", json::object()}};
    if (p.centre) {
      pj["joint_centre"] = {{"r1_S1_m", Vec3Json(p.centre->r1_S1)},
                            {"r2_S2_m", Vec3Json(p.centre->r2_S2)},
                            {"status", p.centre->status},
                            {"relative_residual", p.centre->relative_residual},
                            {"observability", p.centre->observability}};
    }
    for (const MethodEstimate& me : p.methods)
      pj["methods"][me.method] = {{"status", me.StatusName()}};
    summary["pairs"][p.joint] = pj;
  }
  return summary;
}

}  // namespace

namespace estimate_detail {

// The estimates manifest of `d` with these trials (each in the folder named as its id).
json EstimatesManifest(const DatasetEstimates& d, const std::vector<std::string>& trial_ids) {
  json pj = json::array();
  for (const EstimatesPair& p : d.pairs) {
    json e = {{"joint", p.pair.joint}, {"proximal", p.pair.proximal}, {"distal", p.pair.distal}};
    if (p.own_sequence) e["axis_names"] = p.pair.axis_names;
    // A rig's pair always says what it skipped; any other pair where it skipped something.
    if (p.own_sequence || !p.skipped.empty()) {
      json skipped = json::object();
      for (const auto& k : p.skipped) skipped[k.method] = k.status;
      e["skipped"] = skipped;
    }
    pj.push_back(e);
  }
  json trials = json::array();
  for (const auto& id : trial_ids) trials.push_back({{"id", id}, {"dir", id}});
  return {{"format", kEstimatesFormat},
          {"format_version", kEstimatesFormatVersion},
          {"complete", true},
          {"software", {{"name", "rfulab"}, {"version", rfulab::kVersion}}},
          {"dataset", d.dataset.lexically_normal().string()},
          {"filter", d.filter},
          {"alignment", d.alignment},
          {"methods", d.methods},
          {"pairs", pj},
          {"trials", trials}};
}

// The estimates' HDF5 file in the staging directory where `storage` asks for one, else null.
std::unique_ptr<dataset::Hdf5Writer> EstimatesHdf5(const fs::path& staging,
                                                   const dataset::StorageOptions& storage) {
  if (storage.format != dataset::StorageFormat::kHdf5) return nullptr;
  return std::make_unique<dataset::Hdf5Writer>(staging / dataset::kEstimatesHdf5File, storage);
}

// The manifest, with the storage block (and the HDF5 file closed) where there is one.
void WriteEstimatesManifest(const fs::path& staging, json manifest,
                            const dataset::StorageOptions& storage, dataset::Hdf5Writer* hdf5) {
  if (hdf5) {
    hdf5->Close();
    manifest["storage"] = storage.ToJson(dataset::kEstimatesHdf5File);
  }
  dataset::WriteJsonFile(staging / "manifest.json", manifest);
}

}  // namespace estimate_detail

void WriteTrialEstimates(const TrialEstimates& t, const fs::path& dir, dataset::Hdf5Writer* hdf5,
                         const std::string& group) {
  fs::create_directories(dir);
  // One table: a CSV file in `dir`, or the dataset <group>/<name> of the HDF5 file.
  const auto write = [&](const std::string& name, const std::vector<std::string>& cols,
                         std::size_t rows, const std::function<void(std::size_t, double*)>& row) {
    std::vector<double> values(cols.size());
    if (hdf5) {
      const auto w = hdf5->OpenTable(group + "/" + name, cols);
      for (std::size_t i = 0; i < rows; ++i) {
        row(i, values.data());
        w->Row(values);
      }
      w->Close();
      return;
    }
    dataset::CsvWriter w(dir / (name + ".csv"), cols);
    for (std::size_t i = 0; i < rows; ++i) {
      row(i, values.data());
      w.Row(values);
    }
    w.Close();
  };
  for (const OrientationEstimate& o : t.orientations) {
    std::vector<std::string> cols = {"t_s"};
    for (const auto& c : QuatColumns(kOrientationStem)) cols.push_back(c);
    write(OrientationTableName(o.imu), cols, o.t_s.size(), [&](std::size_t i, double* row) {
      const auto c = rfu::QuatToWxyz(rfu::Canonical(o.q_ES[i]));
      row[0] = o.t_s[i];
      std::copy(c.begin(), c.end(), row + 1);
    });
  }
  for (const PairEstimates& p : t.pairs) {
    for (const MethodEstimate& me : p.methods) {
      if (!me.run()) continue;  // no file (summary.json says not_hinge)
      std::vector<std::string> cols = {"t_s"};
      for (const auto& c : QuatColumns(kCorrectionStem)) cols.push_back(c);
      if (p.angles) {
        for (const auto& a : p.axis_names) cols.push_back(AngleColumn(p.joint, a));
      }
      const bool weight = !me.fusion_weight.empty();
      if (weight) cols.push_back(kFusionWeightColumn);
      write(MethodTableName(p.joint, me.method), cols, p.t_s.size(),
            [&](std::size_t i, double* row) {
              const auto c = rfu::QuatToWxyz(rfu::Canonical(me.q_E1E2[i]));
              std::size_t k = 0;
              row[k++] = p.t_s[i];
              for (const double v : c) row[k++] = v;
              if (p.angles) {
                for (const double v : me.angles_deg[i]) row[k++] = v;
              }
              if (weight) row[k++] = me.fusion_weight[i];
            });
    }
  }
  dataset::WriteJsonFile(dir / "summary.json", SummaryJson(t));
}

void WriteEstimates(const DatasetEstimates& estimates, const fs::path& out_dir, bool overwrite,
                    const dataset::StorageOptions& storage) {
  storage.Validate();
  dataset::StagedDir staged(out_dir, overwrite);
  const auto hdf5 = estimate_detail::EstimatesHdf5(staged.path(), storage);
  std::vector<std::string> ids;
  for (const TrialEstimates& t : estimates.trials) {
    WriteTrialEstimates(t, staged.path() / t.trial, hdf5.get(), t.trial);
    ids.push_back(t.trial);
  }
  estimate_detail::WriteEstimatesManifest(
      staged.path(), estimate_detail::EstimatesManifest(estimates, ids), storage, hdf5.get());
  staged.Commit();
}

}  // namespace eval
