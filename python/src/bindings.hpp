// Internal to the Python extension `_supertwist`: one function per bound area.
#pragma once

#include <pybind11/pybind11.h>

namespace supertwist::python {

/// ThrustLossObserver, PositionController, FaultTolerantController, stepped from Python.
void bind_control(pybind11::module_& m);
/// Scenarios (parse, load, merge overrides), runs, summaries and result files.
void bind_experiment(pybind11::module_& m);

}  // namespace supertwist::python
