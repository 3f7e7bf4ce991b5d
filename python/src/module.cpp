// The compiled half of the Python package globalopt; python/globalopt/*.py is the other half.
#include "bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_globalopt, m) {
    m.doc() = "globalopt: certified globally optimal multiview geometry (compiled core)";
    m.attr("__version__") = GLOBALOPT_VERSION;
    globalopt_py::bindErrors(m);
    globalopt_py::bindParams(m);
    globalopt_py::bindTriangulation(m);
    globalopt_py::bindProjection(m);
#ifdef GLOBALOPT_HAVE_CONIC
    py::module_ conic = m.def_submodule("conic", "The project's interior-point SOCP solver (internal layer)");
    globalopt_py::bindConic(conic);
    globalopt_py::bindConicCbf(conic);
#endif
}
