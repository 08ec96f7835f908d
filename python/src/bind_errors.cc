// The project's error types as Python exceptions, with the same one-line message (docs/python.md,
// "Errors"). std::invalid_argument (a bad option or argument) is pybind11's ValueError.

#include "bind.h"
#include "dataset/error.h"
#include "simgen/core/mujoco_model.h"
#include "simgen/scenario/scenario.h"

namespace rfupy {

namespace py = pybind11;

void BindErrors(py::module_& m) {
  // Input that does not follow the dataset format (the file, field and value named).
  py::register_exception<dataset::FormatError>(m, "FormatError", PyExc_ValueError);
  // The file system failed (cannot create, write, rename; an output that exists).
  py::register_exception<dataset::IoError>(m, "IoError", PyExc_OSError);
  // A scenario file with a bad field (file, field, value).
  py::register_exception<simgen::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  // A model that cannot be loaded or lacks what the scenario needs.
  py::register_exception<simgen::ModelError>(m, "ModelError", PyExc_ValueError);
}

}  // namespace rfupy
