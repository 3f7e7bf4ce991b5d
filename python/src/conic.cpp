// The conic solver (modules/globalopt/src/conic/solver.hpp) for tests and experiments. This is
// the raw layer: matrices arrive as CSC tuples, built by python/globalopt/conic.py, which gives
// the friendly signatures (scipy.sparse or dense in, numpy out).
#include "bindings.hpp"
#include "convert.hpp"

#include "conic/solver.hpp"

#include <opencv2/core.hpp>
#include <pybind11/stl.h>

#include <memory>

namespace py = pybind11;
namespace conic = cv::globalopt::conic;

namespace globalopt_py {

namespace {

conic::Problem makeProblem(const py::handle& c, const py::handle& A, const py::handle& b, const py::handle& G,
                           const py::handle& h, int l, const std::vector<int>& q, const std::vector<int>& r,
                           const py::handle& xlo, const py::handle& xhi) {
    conic::Problem p;
    p.c = toVector(c, "c");
    p.A = toSparse(A, "A");
    p.b = toVector(b, "b", true);
    p.G = toSparse(G, "G");
    p.h = toVector(h, "h");
    p.cones.nonneg = l;
    p.cones.soc = q;
    p.cones.rsoc = r;
    p.xlo = toVector(xlo, "xlo", true);
    p.xhi = toVector(xhi, "xhi", true);
    p.validate();  // cv::Exception naming the argument → globalopt.error
    return p;
}

void checkSettings(const conic::Settings& s) {
    std::string why;
    if (!s.isValid(&why))
        CV_Error(cv::Error::StsBadArg, "invalid solver settings: " + why);
}

py::dict resultDict(const conic::Solution& sol, const conic::Info& info) {
    py::dict d;
    d["x"] = toNumpy(sol.x);
    d["y"] = toNumpy(sol.y);
    d["z"] = toNumpy(sol.z);
    d["s"] = toNumpy(sol.s);
    d["status"] = conic::statusName(info.status);
    d["iterations"] = info.iterations;
    d["primal_objective"] = info.primalObjective;
    d["dual_objective"] = info.dualObjective;
    d["primal_residual"] = info.primalResidual;
    d["dual_residual"] = info.dualResidual;
    d["gap"] = info.gap;
    d["lower_bound"] = info.lowerBound;
    d["infeasibility_certified"] = info.infeasibilityCertified;
    d["time_setup"] = info.timeSetup;
    d["time_init"] = info.timeInit;
    d["time_kkt"] = info.timeKkt;
    d["time_scaling"] = info.timeScaling;
    d["time_total"] = info.timeTotal;
    d["kkt_dimension"] = info.kktDimension;
    d["factor_nonzeros"] = info.factorNonzeros;
    d["factorizations"] = info.factorizations;
    d["triangular_solves"] = info.triangularSolves;
    d["regularisation_bumps"] = info.regularisationBumps;
    return d;
}

void bindProblem(py::module_& m) {
    py::class_<conic::Problem>(m, "Problem", "A validated conic program (build it with globalopt.conic)")
        .def(py::init(&makeProblem), py::arg("c"), py::arg("A"), py::arg("b"), py::arg("G"), py::arg("h"),
             py::arg("l"), py::arg("q"), py::arg("r"), py::arg("xlo"), py::arg("xhi"))
        .def_property_readonly("c", [](const conic::Problem& p) { return toNumpy(p.c); })
        .def_property_readonly("A", [](const conic::Problem& p) { return toCscTuple(p.A); })
        .def_property_readonly("b", [](const conic::Problem& p) { return toNumpy(p.b); })
        .def_property_readonly("G", [](const conic::Problem& p) { return toCscTuple(p.G); })
        .def_property_readonly("h", [](const conic::Problem& p) { return toNumpy(p.h); })
        .def_property_readonly("l", [](const conic::Problem& p) { return p.cones.nonneg; })
        .def_property_readonly("q", [](const conic::Problem& p) { return p.cones.soc; })
        .def_property_readonly("r", [](const conic::Problem& p) { return p.cones.rsoc; })
        .def_property_readonly("xlo", [](const conic::Problem& p) { return toNumpy(p.xlo); })
        .def_property_readonly("xhi", [](const conic::Problem& p) { return toNumpy(p.xhi); });
}

void bindSettings(py::module_& m) {
    py::class_<conic::Settings>(m, "Settings", "conic::Settings with snake_case names")
        .def(py::init<>())
        .def_readwrite("max_iterations", &conic::Settings::maxIterations)
        .def_readwrite("time_limit", &conic::Settings::timeLimit)
        .def_readwrite("feas_tol", &conic::Settings::feasTol)
        .def_readwrite("gap_abs_tol", &conic::Settings::gapAbsTol)
        .def_readwrite("gap_rel_tol", &conic::Settings::gapRelTol)
        .def_readwrite("inf_tol", &conic::Settings::infTol)
        .def_readwrite("static_reg", &conic::Settings::staticReg)
        .def_readwrite("dynamic_reg_eps", &conic::Settings::dynamicRegEps)
        .def_readwrite("dynamic_reg_delta", &conic::Settings::dynamicRegDelta)
        .def_readwrite("refine_steps", &conic::Settings::refineSteps)
        .def_readwrite("step_fraction", &conic::Settings::stepFraction)
        .def_readwrite("warm_start", &conic::Settings::warmStart)
        .def_readwrite("equilibrate", &conic::Settings::equilibrate)
        .def_readwrite("early_exit_bound", &conic::Settings::earlyExitBound)
        .def_readwrite("verbose", &conic::Settings::verbose)
        .def_readwrite("time_phases", &conic::Settings::timePhases)
        .def("_why_invalid", [](const conic::Settings& s) {
            std::string why;
            s.isValid(&why);
            return why;
        });
}

void bindSolver(py::module_& m) {
    py::class_<conic::Solver>(m, "Solver", "Solver for one problem shape; update the numbers and re-solve")
        .def(py::init([](const conic::Problem& p, const conic::Settings& s) {
                 checkSettings(s);
                 py::gil_scoped_release release;  // setup: ordering and symbolic factorisation
                 return std::make_unique<conic::Solver>(p, s);
             }),
             py::arg("problem"), py::arg("settings"))
        .def("solve",
             [](conic::Solver& solver) {
                 {
                     py::gil_scoped_release release;
                     solver.solve();
                 }
                 return resultDict(solver.solution(), solver.info());
             })
        .def("update_c", [](conic::Solver& s, const py::handle& v) { s.updateC(toVector(v, "c")); })
        .def("update_b", [](conic::Solver& s, const py::handle& v) { s.updateB(toVector(v, "b", true)); })
        .def("update_h", [](conic::Solver& s, const py::handle& v) { s.updateH(toVector(v, "h")); })
        .def("update_g_values",
             [](conic::Solver& s, const py::handle& v) { s.updateGValues(toVector(v, "values")); })
        .def("update_bounds",
             [](conic::Solver& s, const py::handle& lo, const py::handle& hi) {
                 s.updateBounds(toVector(lo, "xlo", true), toVector(hi, "xhi", true));
             })
        .def("set_settings",
             [](conic::Solver& s, const conic::Settings& settings) {
                 checkSettings(settings);
                 s.setSettings(settings);
             })
        .def_property_readonly("settings", [](const conic::Solver& s) { return s.settings(); });
}

}  // namespace

void bindConic(py::module_& m) {
    bindProblem(m);
    bindSettings(m);
    bindSolver(m);
    m.def(
        "solve",
        [](const conic::Problem& p, const conic::Settings& s) {
            checkSettings(s);
            conic::Solution sol;
            conic::Info info;
            {
                py::gil_scoped_release release;
                conic::solve(p, sol, info, s);
            }
            return resultDict(sol, info);
        },
        py::arg("problem"), py::arg("settings"));
    m.def(
        "certified_lower_bound",
        [](const conic::Problem& p, const py::handle& y, const py::handle& z) {
            return conic::certifiedLowerBound(p, toVector(y, "y", true), toVector(z, "z"));
        },
        py::arg("problem"), py::arg("y"), py::arg("z"));
    m.def(
        "check_infeasibility_certificate",
        [](const conic::Problem& p, const py::handle& y, const py::handle& z) {
            return conic::checkInfeasibilityCertificate(p, toVector(y, "y", true), toVector(z, "z"));
        },
        py::arg("problem"), py::arg("y"), py::arg("z"));
    m.def("status_name", [](int s) { return conic::statusName(static_cast<conic::Status>(s)); });
}

}  // namespace globalopt_py
