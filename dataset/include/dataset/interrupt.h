#pragma once
// Interrupted runs. Outputs are built under `<out>.partial` (dataset::StagedDir) and renamed into
// place when complete, so a run killed at any point never leaves a directory that looks complete,
// and the next run clears the leftover `.partial`. InstallInterruptCleanup() also removes the
// staging directories on SIGINT, SIGTERM and SIGHUP, then ends the process by that same signal (the
// shell sees an interrupted command).

namespace dataset {

// Installs the handlers (once; later calls do nothing). A signal whose disposition is "ignore" when
// this is called (nohup, background jobs) stays ignored. The handler only writes one byte to a
// pipe; a thread of its own does the removal, holding the lock that StagedDir::Commit() takes, so a
// commit is either done before the cleanup starts or never happens. Throws IoError if the pipe or
// the thread cannot be made.
void InstallInterruptCleanup();

}  // namespace dataset
