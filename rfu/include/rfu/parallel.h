#pragma once
// Independent tasks on worker threads (trials of a dataset, jobs of a sweep).

#include <functional>

namespace rfu {

// Runs task(i) for i in [0, n) on `jobs` threads (0 = hardware concurrency). If tasks throw, the
// exception of the lowest failing index is rethrown after all threads finish, so the error does not
// depend on `jobs`.
void ParallelFor(int n, int jobs, const std::function<void(int)>& task);

}  // namespace rfu
