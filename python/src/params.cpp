// Params and Report as typed Python classes with the C++ (camelCase) attribute names, as cv2
// does for cv::UsacParams; the enums as plain integer constants, as cv2 does.
#include "bindings.hpp"

#include "opencv2/globalopt/params.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace py = pybind11;
using cv::globalopt::Params;
using cv::globalopt::Report;

namespace globalopt_py {

namespace {

// Sets attributes from keyword arguments; an unknown name raises TypeError naming it.
template <class T> T fromKwargs(const py::kwargs& kwargs) {
    py::object obj = py::cast(T());
    for (auto item : kwargs) {
        const std::string key = py::cast<std::string>(item.first);
        if (key.empty() || key[0] == '_' || !py::hasattr(obj, key.c_str()) ||
            PyCallable_Check(obj.attr(key.c_str()).ptr()))
            throw py::type_error(std::string(py::str(py::type::of(obj).attr("__name__"))) +
                                 "() got an unexpected keyword argument '" + key + "'");
        obj.attr(key.c_str()) = item.second;
    }
    return py::cast<T>(obj);
}

py::array_t<int> intArray(const std::vector<int>& v) {
    return py::array_t<int>(static_cast<py::ssize_t>(v.size()), v.data());
}
py::array_t<double> doubleArray(const std::vector<double>& v) {
    return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

void bindConstants(py::module_& m) {
    using namespace cv::globalopt;
    m.attr("NORM_L2_L2") = static_cast<int>(NORM_L2_L2);
    m.attr("NORM_L2_L1") = static_cast<int>(NORM_L2_L1);
    m.attr("NORM_L1_L1") = static_cast<int>(NORM_L1_L1);
    m.attr("STATUS_OPTIMAL") = static_cast<int>(STATUS_OPTIMAL);
    m.attr("STATUS_ITERATION_LIMIT") = static_cast<int>(STATUS_ITERATION_LIMIT);
    m.attr("STATUS_TIME_LIMIT") = static_cast<int>(STATUS_TIME_LIMIT);
    m.attr("STATUS_INFEASIBLE") = static_cast<int>(STATUS_INFEASIBLE);
    m.attr("STATUS_NUMERICAL_ERROR") = static_cast<int>(STATUS_NUMERICAL_ERROR);
    m.attr("STATUS_INVALID_INPUT") = static_cast<int>(STATUS_INVALID_INPUT);
    m.attr("LOCAL_AUTO") = static_cast<int>(LOCAL_AUTO);
    m.attr("LOCAL_IPOPT") = static_cast<int>(LOCAL_IPOPT);
    m.attr("LOCAL_NATIVE") = static_cast<int>(LOCAL_NATIVE);
}

void bindParamsClass(py::module_& m) {
    py::class_<Params>(m, "Params", "Options of every global solve (see opencv2/globalopt/params.hpp)")
        .def(py::init(&fromKwargs<Params>), "Params(**options): defaults, then the given attributes")
        .def_property(
            "norm", [](const Params& p) { return static_cast<int>(p.norm); },
            [](Params& p, int v) { p.norm = static_cast<cv::globalopt::ErrorNorm>(v); },
            "NORM_L2_L2, NORM_L2_L1 or NORM_L1_L1")
        .def_readwrite("relTol", &Params::relTol)
        .def_readwrite("absTol", &Params::absTol)
        .def_readwrite("maxIterations", &Params::maxIterations)
        .def_readwrite("timeLimit", &Params::timeLimit)
        .def_readwrite("maxReprojError", &Params::maxReprojError)
        .def_readwrite("polish", &Params::polish)
        .def_readwrite("localSolver", &Params::localSolver, "LOCAL_AUTO, LOCAL_IPOPT or LOCAL_NATIVE")
        .def_readwrite("numThreads", &Params::numThreads)
        .def(
            "isValid", [](const Params& p) { return p.isValid(); }, "True if every option is in range")
        .def(
            "invalidReason",
            [](const Params& p) {
                std::string why;
                p.isValid(&why);
                return why;
            },
            "'' if valid, else which option is out of range and why")
        .def("__repr__", [](const Params& p) {
            return cv::format("Params(norm=%d, relTol=%g, absTol=%g, maxIterations=%d, timeLimit=%g, "
                              "maxReprojError=%g, polish=%s, localSolver=%d, numThreads=%d)",
                              static_cast<int>(p.norm), p.relTol, p.absTol, p.maxIterations, p.timeLimit,
                              p.maxReprojError, p.polish ? "True" : "False", p.localSolver, p.numThreads);
        });
}

void bindReportClass(py::module_& m) {
    py::class_<Report>(m, "Report", "What a global solve did (see opencv2/globalopt/params.hpp)")
        .def(py::init(&fromKwargs<Report>))
        .def_property(
            "status", [](const Report& r) { return static_cast<int>(r.status); },
            [](Report& r, int v) { r.status = static_cast<cv::globalopt::Status>(v); }, "a STATUS_* constant")
        .def_readwrite("cost", &Report::cost)
        .def_readwrite("lowerBound", &Report::lowerBound)
        .def_readwrite("gap", &Report::gap)
        .def_readwrite("iterations", &Report::iterations)
        .def_readwrite("nodes", &Report::nodes)
        .def_readwrite("socpSolves", &Report::socpSolves)
        .def_readwrite("socpIterations", &Report::socpIterations)
        .def_readwrite("timeTotal", &Report::timeTotal)
        .def_readwrite("timeSocp", &Report::timeSocp)
        .def_readwrite("timePolish", &Report::timePolish)
        .def_readwrite("timeInit", &Report::timeInit)
        .def_readwrite("message", &Report::message)
        .def_property_readonly("itemStatus", [](const Report& r) { return intArray(r.itemStatus); },
                               "per item (batch): status, a STATUS_* value")
        .def_property_readonly("itemCost", [](const Report& r) { return doubleArray(r.itemCost); })
        .def_property_readonly("itemLowerBound", [](const Report& r) { return doubleArray(r.itemLowerBound); })
        .def_property_readonly("itemGap", [](const Report& r) { return doubleArray(r.itemGap); })
        .def_property_readonly("itemTime", [](const Report& r) { return doubleArray(r.itemTime); },
                               "per item: seconds")
        .def_property_readonly("itemIterations", [](const Report& r) { return intArray(r.itemIterations); })
        .def_property_readonly("itemNodes", [](const Report& r) { return intArray(r.itemNodes); })
        .def_property_readonly("itemSocpSolves", [](const Report& r) { return intArray(r.itemSocpSolves); })
        .def_property_readonly("itemSocpIterations",
                               [](const Report& r) { return intArray(r.itemSocpIterations); })
        .def_readonly("itemMessage", &Report::itemMessage)
        .def("brief", &Report::brief, "One line for logs")
        .def("__repr__", [](const Report& r) { return "<Report " + r.brief() + ">"; });
}

}  // namespace

void bindParams(py::module_& m) {
    bindConstants(m);
    bindParamsClass(m);
    bindReportClass(m);
}

}  // namespace globalopt_py
