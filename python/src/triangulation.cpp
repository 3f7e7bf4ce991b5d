// globalopt.triangulatePoints: numpy in, numpy out, cv2 argument order. The GIL is released while
// points are solved; the progress callback takes it back for each call.
#include "bindings.hpp"
#include "mat_convert.hpp"

#include "opencv2/globalopt/triangulation.hpp"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace globalopt_py {

void bindTriangulation(py::module_& m) {
    m.def(
        "_triangulate_two_view",
        [](const py::handle& P1, const py::handle& P2, const py::handle& x1, const py::handle& x2) {
            const cv::Mat p1 = toMat(P1, "projMatr1"), p2 = toMat(P2, "projMatr2");
            const cv::Mat a = toMat(x1, "projPoints1"), b = toMat(x2, "projPoints2");
            cv::Mat out;
            {
                py::gil_scoped_release release;
                cv::globalopt::triangulatePoints(p1, p2, a, b, out);
            }
            return matToNumpy(out);
        },
        py::arg("projMatr1"), py::arg("projMatr2"), py::arg("projPoints1"), py::arg("projPoints2"));
    m.def(
        "_triangulate_batch",
        [](const py::handle& points2d, const py::handle& Ps, const cv::globalopt::Params& params,
           const py::object& progress) {
            const std::vector<cv::Mat> x = toMats(points2d, "points2d");
            const std::vector<cv::Mat> P = toMats(Ps, "projectionMatrices");
            cv::globalopt::ProgressCallback cb;
            if (!progress.is_none()) {
                if (!PyCallable_Check(progress.ptr()))
                    CV_Error(cv::Error::StsBadArg, "progress must be callable (done, total) -> bool, or None");
                cb = [progress](int done, int total) {
                    py::gil_scoped_acquire gil;
                    py::object r = progress(done, total);
                    return r.is_none() || py::cast<bool>(py::bool_(r));
                };
            }
            cv::Mat out;
            cv::globalopt::Report report;
            {
                py::gil_scoped_release release;
                cv::globalopt::triangulatePoints(x, P, out, params, report, cb);
            }
            if (out.empty())  // no points: a 3×0 array, as numpy would shape it
                return py::make_tuple(py::array(py::array_t<double>(std::vector<py::ssize_t>{3, 0})), report);
            return py::make_tuple(matToNumpy(out), report);
        },
        py::arg("points2d"), py::arg("projectionMatrices"), py::arg("params"), py::arg("progress") = py::none());
}

}  // namespace globalopt_py
