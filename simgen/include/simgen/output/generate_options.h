#pragma once
// How a dataset is generated (any kind): overwrite, threads, progress, where the tables go.

#include <functional>

#include "dataset/storage.h"
#include "simgen/output/table_sink.h"

namespace simgen {

struct GenerateOptions {
  bool overwrite = false;
  int jobs = 0;  // worker threads; 0 = all cores. The output is byte-identical for any value.
  // Called after each recording (a trial, or per block a calibration recording) with (done, total);
  // may be empty. Called from one thread at a time.
  std::function<void(int, int)> progress;
  // Where the per-sample tables (IMU, truth, angles, encoders) go; null: the dataset's CSV files.
  // The manifest and phases.csv are always written (with other tables, the folder is not a readable
  // dataset: the bench uses this to time the simulation without the writing).
  TableOutput* tables = nullptr;
  // Each trial's CSV files written on a thread of their own (simgen/output/async_tables.h), beside
  // the one that simulates it; the bytes are the same either way. Unused where `tables` is set and
  // for HDF5, whose writing costs less than the hand-over (docs/performance.md, "Writing beside the
  // simulation").
  bool write_thread = true;
  // CSV files (the default) or one HDF5 file, dataset.h5 (docs/dataset_format.md, "HDF5"); unused
  // where `tables` is set.
  dataset::StorageOptions storage;
};

// Whether a generation with these options writes its trials' tables on writer threads.
inline bool UsesWriterThreads(const GenerateOptions& o) {
  return o.write_thread && !o.tables && o.storage.format == dataset::StorageFormat::kCsv;
}

}  // namespace simgen
