// globalopt.triangulatePoints: numpy in, numpy out, cv2 argument order. The GIL is released while
// points are solved; the progress callback takes it back for each call.
#include "bindings.hpp"

#include "opencv2/globalopt/triangulation.hpp"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace globalopt_py {

namespace {

// A numpy array (or anything numpy converts) as a cv::Mat copy: float32 stays float32, everything
// else becomes float64. 2-D → rows×cols, 3-D (N, 1, 2) or (1, N, 2) → a 2-channel N×1 / 1×N Mat.
cv::Mat toMat(const py::handle& obj, const std::string& name) {
    py::array any = py::array::ensure(obj);
    if (!any) {
        PyErr_Clear();
        CV_Error(cv::Error::StsBadArg, cv::format("%s must be an array of numbers, got %s", name.c_str(),
                                                  std::string(py::str(py::type::of(obj).attr("__name__"))).c_str()));
    }
    const bool f32 = any.dtype().is(py::dtype::of<float>());
    py::array a = f32 ? py::array(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(any))
                      : py::array(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any));
    if (!a) {
        PyErr_Clear();
        CV_Error(cv::Error::StsBadArg, cv::format("%s must be an array of numbers", name.c_str()));
    }
    const int depth = f32 ? CV_32F : CV_64F;
    cv::Mat m;
    if (a.ndim() == 2) {
        m = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_MAKETYPE(depth, 1),
                    const_cast<void*>(a.data()));
    } else if (a.ndim() == 3 && a.shape(2) == 2 && (a.shape(1) == 1 || a.shape(0) == 1)) {
        m = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_MAKETYPE(depth, 2),
                    const_cast<void*>(a.data()));
    } else {
        std::string shape;
        for (py::ssize_t k = 0; k < a.ndim(); ++k)
            shape += (k ? "x" : "") + std::to_string(a.shape(k));
        CV_Error(cv::Error::StsBadArg, cv::format("%s has shape (%s); expected 2-D, or Nx1x2", name.c_str(),
                                                  shape.empty() ? "scalar" : shape.c_str()));
    }
    return m.clone();
}

py::array toNumpy(const cv::Mat& m) {
    CV_Assert(m.isContinuous() && m.channels() == 1 && (m.depth() == CV_32F || m.depth() == CV_64F));
    if (m.depth() == CV_32F)
        return py::array_t<float>({m.rows, m.cols}, reinterpret_cast<const float*>(m.data));
    return py::array_t<double>({m.rows, m.cols}, reinterpret_cast<const double*>(m.data));
}

std::vector<cv::Mat> toMats(const py::handle& seq, const char* name) {
    if (!py::isinstance<py::sequence>(seq) || py::isinstance<py::str>(seq))
        CV_Error(cv::Error::StsBadArg, cv::format("%s must be a list of arrays", name));
    std::vector<cv::Mat> out;
    py::sequence s = py::reinterpret_borrow<py::sequence>(seq);
    for (size_t k = 0; k < s.size(); ++k)
        out.push_back(toMat(s[k], cv::format("%s[%d]", name, int(k))));
    return out;
}

}  // namespace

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
            return toNumpy(out);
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
            return py::make_tuple(toNumpy(out), report);
        },
        py::arg("points2d"), py::arg("projectionMatrices"), py::arg("params"), py::arg("progress") = py::none());
}

}  // namespace globalopt_py
