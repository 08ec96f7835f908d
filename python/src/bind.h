#pragma once
// The parts of the rfulab Python module (docs/python.md), each added to the module by one function.

#include <pybind11/pybind11.h>

namespace rfupy {

void BindErrors(pybind11::module_& m);    // FormatError, IoError, ScenarioError, ModelError
void BindQuat(pybind11::module_& m);      // quaternion conventions, Cardan angles, world frames
void BindFilters(pybind11::module_& m);   // orientation filters: streaming and batch
void BindJoint(pybind11::module_& m);     // joint axis, joint centre, alignment, joint angles
void BindRfu(pybind11::module_& m);       // the RFU methods: registry, streaming and batch
void BindDataset(pybind11::module_& m);   // load_dataset, load_estimates
void BindPipeline(pybind11::module_& m);  // generate, estimate, score (the CLI's commands)

}  // namespace rfupy
