// The compiled half of the `supertwist` Python package. Users import `supertwist`, whose
// pure-Python layer (python/supertwist/__init__.py) wraps these bindings; nothing here does I/O
// beyond what the C++ experiment layer does (reading a scenario, writing a run's results).
#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_supertwist, m) {
  m.doc() =
      "Compiled core of the supertwist package: the super-twisting thrust-loss observer (STO,\n"
      "eq. (7)-(8)), the super-twisting position controller (STC, eq. (10)-(14)), the full 200 Hz\n"
      "fault-tolerant step, and the experiment runner (scenarios, simulated flights, summaries).\n"
      "Use it through `import supertwist`; this module's names are re-exported there.";
  m.attr("__version__") = SUPERTWIST_VERSION;
  supertwist::python::bind_control(m);
  supertwist::python::bind_experiment(m);
}
