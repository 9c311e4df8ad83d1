// The Python module `manipcd`. Every function validates its inputs at this boundary and raises
// manipcd.Error (a ValueError) with the library's one-line message, as the CLI prints it.
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "manipcd/core/error.h"

namespace py = pybind11;

PYBIND11_MODULE(manipcd, m) {
  m.doc() =
      "manipcd: collision detection for robot manipulators (points-in-polyhedra, LP, GPU), with "
      "configuration batches as numpy arrays. Units: radians and metres, world frame W.";
  m.attr("__version__") = MANIPCD_VERSION;
  py::register_exception<manipcd::Error>(m, "Error", PyExc_ValueError);
  manipcd::python::bindModel(m);
  manipcd::python::bindChecker(m);
  manipcd::python::bindQueries(m);
  manipcd::python::bindRender(m);
}
