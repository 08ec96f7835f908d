#pragma once
// The live staging directories of this process (dataset::StagedDir), for the interrupt cleanup.

#include <filesystem>
#include <mutex>
#include <set>

namespace dataset::detail {

// Held by StagedDir::Commit() around the rename and by the interrupt cleanup around the removal.
std::mutex& StagingMutex();
// The staging paths; access only with StagingMutex() held.
std::set<std::filesystem::path>& StagingDirs();

}  // namespace dataset::detail
