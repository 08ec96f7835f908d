#pragma once
// Figures are drawn by the matplotlib scripts in eval/plots/ (Debian's python3-matplotlib), from
// the tidy CSVs.

#include <filesystem>
#include <string>
#include <vector>

namespace eval {

// Runs `python3 eval/plots/<script> <args...>` with output to `log`. Returns an empty string on
// success (and removes the log), else a one-line note for the report naming the exit status and the
// log.
std::string RunPlotScript(const std::string& script, const std::vector<std::string>& args,
                          const std::filesystem::path& log);

}  // namespace eval
