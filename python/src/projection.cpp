// globalopt.estimateProjectionGlobal / findHomographyGlobal, cv2 argument order; the GIL released while
// solving.
#include "bindings.hpp"
#include "mat_convert.hpp"

#include "opencv2/globalopt/pnp.hpp"
#include "opencv2/globalopt/projection.hpp"

#include <pybind11/stl.h>

namespace py = pybind11;

namespace globalopt_py {

void bindProjection(py::module_& m) {
    m.def(
        "estimateProjectionGlobal",
        [](const py::handle& src, const py::handle& dst, const py::object& params) {
            const cv::Mat s = toMat(src, "src"), d = toMat(dst, "dst");
            const cv::globalopt::Params p = params.is_none() ? cv::globalopt::Params() : py::cast<cv::globalopt::Params>(params);
            cv::globalopt::Report report;
            cv::Mat H;
            {
                py::gil_scoped_release release;
                H = cv::globalopt::estimateProjectionGlobal(s, d, p, report);
            }
            return py::make_tuple(H.empty() ? py::object(py::none()) : py::object(matToNumpy(H)), report);
        },
        py::arg("src"), py::arg("dst"), py::arg("params") = py::none(),
        "M, report = estimateProjectionGlobal(src (Nxn), dst (Nxm), params=None): the certified (m+1)x(n+1) map "
        "(None when no estimate could be made; see report)");
    m.def(
        "_find_homography_global",
        [](const py::handle& src, const py::handle& dst, int method, double thr, int maxIters, double confidence,
           const py::object& params) {
            const cv::Mat s = toMat(src, "srcPoints"), d = toMat(dst, "dstPoints");
            const cv::globalopt::Params p = params.is_none() ? cv::globalopt::Params() : py::cast<cv::globalopt::Params>(params);
            cv::globalopt::Report report;
            cv::Mat H, mask;
            {
                py::gil_scoped_release release;
                H = cv::globalopt::findHomographyGlobal(s, d, method, thr, mask, maxIters, confidence, p, report);
            }
            py::object Ho = H.empty() ? py::object(py::none()) : py::object(matToNumpy(H));
            py::object mo = mask.empty() ? py::object(py::none()) : py::object(matToNumpy(mask));
            return py::make_tuple(Ho, mo, report);
        },
        py::arg("srcPoints"), py::arg("dstPoints"), py::arg("method") = 0, py::arg("ransacReprojThreshold") = 3.0,
        py::arg("maxIters") = 2000, py::arg("confidence") = 0.995, py::arg("params") = py::none());
    m.def(
        "_solve_pnp_global",
        [](const py::handle& obj, const py::handle& img, const py::handle& K, const py::object& dist,
           const py::object& params) {
            const cv::Mat o = toMat(obj, "objectPoints"), i = toMat(img, "imagePoints"), k = toMat(K, "cameraMatrix");
            const cv::Mat d = dist.is_none() ? cv::Mat() : toMat(dist, "distCoeffs");
            const cv::globalopt::Params p = params.is_none() ? cv::globalopt::Params() : py::cast<cv::globalopt::Params>(params);
            cv::globalopt::Report report;
            cv::Mat rvec, tvec;
            bool ok = false;
            {
                py::gil_scoped_release release;
                ok = cv::globalopt::solvePnPGlobal(o, i, k, d, rvec, tvec, p, report);
            }
            py::object r = rvec.empty() ? py::object(py::none()) : py::object(matToNumpy(rvec));
            py::object t = tvec.empty() ? py::object(py::none()) : py::object(matToNumpy(tvec));
            return py::make_tuple(ok, r, t, report);
        },
        py::arg("objectPoints"), py::arg("imagePoints"), py::arg("cameraMatrix"), py::arg("distCoeffs") = py::none(),
        py::arg("params") = py::none());
}

}  // namespace globalopt_py
