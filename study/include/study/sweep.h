#pragma once
// `rfulab sweep`: ablations and stress tests (docs/sweeps.md). A sweep file names a base walking
// scenario and axes to vary; the grid (the product of the axes) times `seeds` replicates expands
// into independent, deterministic jobs (generate -> estimate -> score). Each job's result is
// written atomically to <out>/jobs/<id>.csv, after its record <id>.csv.json (its rows and
// checksum), so an interrupted sweep resumes where it stopped, a crashed job leaves nothing that
// looks complete, a cut or altered result file is told from a complete one, and `--shard I/N` runs
// one share of the jobs (Slurm job arrays, GNU parallel). The merge writes results.csv (one tidy
// table of every job), summary.csv, report.md and the figures; it gives the same bytes however the
// jobs were split.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dataset/storage.h"

namespace study {

struct SweepAxis {
  std::string key;   // "rfu.<param>", "filter", or a scenario path such as "field.dipoles[0].p_m"
  std::string name;  // its column in results.csv
  std::vector<std::string> values;  // each value as YAML (flow style)
  std::vector<std::string> labels;  // what results.csv and the figures show for each value
};

struct SweepJob {
  int index = 0;
  std::string id;                  // "job0007"
  std::vector<std::size_t> value;  // index into each axis's values
  int replicate = 0;
  std::uint64_t seed = 0;
};

struct SweepSpec {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path base;  // the base scenario, resolved
  int seeds = 1;               // replicates per grid point
  std::string seed_mode =
      "common";  // "common": a replicate's seed is the same at every grid point (only the swept
                 // cause changes); "per_job": derived from every parameter of the job
  std::string filter;  // orientation filter (empty: the base scenario's analysis.filter)
  std::vector<std::string> methods;  // RFU methods (all if empty)
  std::vector<SweepAxis> axes;
  std::string
      fingerprint;  // hash of everything above that changes results (sweep.json; guards resume)
  std::vector<SweepJob> jobs;
};

// The RFU parameters an axis can set as `rfu.<key>`, in table order (the union of the registry's
// rfu::RfuMethodInfo::param_keys).
std::vector<std::string> RfuSweepKeys();

// Reads and validates a sweep file, expands the jobs and checks every job's scenario (so a bad axis
// value fails before any work). Throws simgen::ScenarioError naming the file, field and value.
SweepSpec LoadSweep(const std::filesystem::path& file);

struct SweepOptions {
  int shard = 1, shards = 1;  // run the jobs with index % shards == shard - 1
  int jobs = 0;               // sweep jobs in parallel (0 = all cores); results do not depend on it
  bool figures = true;
  // How each job's scratch dataset is stored (CSV or HDF5); the results do not depend on it.
  dataset::StorageOptions storage;
  bool merge_only = false;  // run nothing: merge what is there (and what merge_from brings)
  std::vector<std::filesystem::path>
      merge_from;  // other sweep directories (shards) whose job results to bring in
  std::function<void(int done, int total)> progress;  // jobs of this invocation; may be empty
};

struct SweepOutcome {
  int total = 0;        // jobs in the sweep
  int ran = 0;          // run by this invocation
  int redone = 0;       // of `ran`: jobs whose result file had no record or disagreed with it
  int skipped = 0;      // already done (resumed) or copied from merge_from
  int missing = 0;      // not done yet (other shards)
  bool merged = false;  // results.csv and the rest were written
};

// Runs this invocation's share of the jobs into `out_dir` (created if needed) and, when every job
// of the sweep is done (and this is not one shard of several), merges. A job is done when its
// result file and its record agree; one that does not is run again (or, with merge_only, refused).
// Throws simgen::ScenarioError if `out_dir` holds a different sweep, dataset::FormatError for bad
// shard results (a job file cut, altered or without its record, named with the counts or the
// checksums) before anything is merged.
SweepOutcome RunSweep(const SweepSpec& spec, const std::filesystem::path& out_dir,
                      const SweepOptions& options);

}  // namespace study
