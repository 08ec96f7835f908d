// The rfulab Python extension `rfulab._rfulab` (docs/python.md); python/rfulab/__init__.py
// re-exports it. Frames and units follow docs/conventions.md: SI (rad, rad/s, m/s^2, m, s), the
// magnetic field in uT, quaternions Hamilton and scalar first [w, x, y, z] named by their frames.

#include <pybind11/pybind11.h>

#include "bind.h"
#include "rfulab/version.h"

PYBIND11_MODULE(_rfulab, m) {
  m.doc() =
      "rfulab: orientation filters, joint axis/centre, alignment, reference frame unification "
      "(RFU) and joint angles, datasets and the generate/estimate/score pipeline (docs/python.md)";
  m.attr("__version__") = rfulab::kVersion;
  rfupy::BindErrors(m);
  rfupy::BindQuat(m);
  rfupy::BindFilters(m);
  rfupy::BindJoint(m);
  rfupy::BindRfu(m);
  rfupy::BindDataset(m);
  rfupy::BindPipeline(m);
}
