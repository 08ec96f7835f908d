#pragma once
// Private to the estimation (estimate.cc, estimates_write.cc): the estimates' manifest and the
// HDF5 file RunEstimate and WriteEstimates share.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dataset/hdf5.h"
#include "dataset/storage.h"
#include "eval/estimates.h"

namespace eval::estimate_detail {

// The estimates manifest of `d` with these trials (each in the folder named as its id).
nlohmann::json EstimatesManifest(const DatasetEstimates& d,
                                 const std::vector<std::string>& trial_ids);
// The estimates' HDF5 file in the staging directory where `storage` asks for one, else null.
std::unique_ptr<dataset::Hdf5Writer> EstimatesHdf5(const std::filesystem::path& staging,
                                                   const dataset::StorageOptions& storage);
// The manifest, with the storage block (and the HDF5 file closed) where there is one.
void WriteEstimatesManifest(const std::filesystem::path& staging, nlohmann::json manifest,
                            const dataset::StorageOptions& storage, dataset::Hdf5Writer* hdf5);

}  // namespace eval::estimate_detail
