#pragma once
// The simulator's error for bad input (scenarios, motion files, rig models): its own header, so
// that every layer of simgen can throw it without depending on the scenario reader.

#include <stdexcept>
#include <string>

#include "dataset/error.h"

namespace simgen {

// Bad scenario input; the message is one line naming the file, field and value (control characters
// that the input put into it are escaped, dataset::OneLine).
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(const std::string& what) : std::runtime_error(dataset::OneLine(what)) {}
  explicit ScenarioError(const char* what) : ScenarioError(std::string(what)) {}
};

// A model that cannot be loaded or lacks what a scenario needs; the message names the file and
// element.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace simgen
