// Entry points of the pieces of the _globalopt extension, called from module.cpp.
#pragma once

#include <pybind11/pybind11.h>

namespace globalopt_py {

void bindErrors(pybind11::module_& m);    // globalopt.error and cv::Exception translation
void bindParams(pybind11::module_& m);    // Params, Report, NORM_*, STATUS_*
void bindConic(pybind11::module_& m);     // globalopt._globalopt.conic: Problem, Settings, Solver, ...
void bindConicCbf(pybind11::module_& m);
void bindTriangulation(pybind11::module_& m);
void bindProjection(pybind11::module_& m);     // estimateProjectionGlobal, _find_homography_global  // _triangulate_two_view / _triangulate_batch  // read_cbf / write_cbf into the same submodule

}  // namespace globalopt_py
