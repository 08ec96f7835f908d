#include "eval/plotting.h"

#include <fmt/format.h>

#include <cstdlib>

#include "rfulab/resources.h"

namespace eval {
namespace fs = std::filesystem;

namespace {
std::string PythonInterpreter() {
  if (fs::exists("/usr/bin/python3"))
    return "/usr/bin/python3";  // Debian's, where python3-matplotlib lives
  return "python3";
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}
}  // namespace

std::string RunPlotScript(const std::string& script, const std::vector<std::string>& args,
                          const fs::path& log) {
  std::string cmd = PythonInterpreter() + " " + ShellQuote((rfulab::PlotsDir() / script).string());
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  cmd += " > " + ShellQuote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    return fmt::format("Figures were not produced ({} exited with status {}; see {}).", script, rc,
                       log.filename().string());
  }
  fs::remove(log);
  return {};
}

}  // namespace eval
