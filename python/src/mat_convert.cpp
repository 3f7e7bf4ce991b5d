#include "mat_convert.hpp"

#include <cstdint>

namespace py = pybind11;

namespace globalopt_py {

// A numpy array (or anything numpy converts) as a cv::Mat copy: float32 stays float32, everything
// else becomes float64. 2-D → rows×cols, 3-D (N, 1, 2) or (1, N, 2) → a 2-channel N×1 / 1×N Mat.
cv::Mat toMat(const py::handle& obj, const std::string& name) {
    py::array any = py::array::ensure(obj);
    if (!any) {
        PyErr_Clear();
        CV_Error(cv::Error::StsBadArg, cv::format("%s must be an array of numbers, got %s", name.c_str(),
                                                  std::string(py::str(py::type::of(obj).attr("__name__"))).c_str()));
    }
    const char kind = any.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
        CV_Error(cv::Error::StsBadArg, cv::format("%s must hold real numbers, got dtype kind '%c'", name.c_str(), kind));
    const bool f32 = any.dtype().is(py::dtype::of<float>());
    py::array a = f32 ? py::array(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(any))
                      : py::array(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any));
    if (!a) {
        PyErr_Clear();
        CV_Error(cv::Error::StsBadArg, cv::format("%s must be an array of numbers", name.c_str()));
    }
    const int depth = f32 ? CV_32F : CV_64F;
    cv::Mat m;
    if (a.ndim() == 1) {  // a vector (distCoeffs, …): a column, as cv2 reads it
        m = cv::Mat(static_cast<int>(a.shape(0)), 1, CV_MAKETYPE(depth, 1), const_cast<void*>(a.data()));
    } else if (a.ndim() == 2) {
        m = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_MAKETYPE(depth, 1),
                    const_cast<void*>(a.data()));
    } else if (a.ndim() == 3 && (a.shape(1) == 1 || a.shape(0) == 1) && a.shape(2) >= 1 && a.shape(2) <= 4) {
        // (N, 1, k) or (1, N, k): k channels, as cv2 reads std::vector<Point2f> / <Point3f> arrays
        m = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
                    CV_MAKETYPE(depth, static_cast<int>(a.shape(2))), const_cast<void*>(a.data()));
    } else {
        std::string shape;
        for (py::ssize_t k = 0; k < a.ndim(); ++k)
            shape += (k ? "x" : "") + std::to_string(a.shape(k));
        CV_Error(cv::Error::StsBadArg, cv::format("%s has shape (%s); expected 1-D, 2-D, Nx1xk or 1xNxk (k ≤ 4)", name.c_str(),
                                                  shape.empty() ? "scalar" : shape.c_str()));
    }
    return m.clone();
}

py::array matToNumpy(const cv::Mat& m) {
    CV_Assert(m.isContinuous() && m.channels() == 1 && (m.depth() == CV_32F || m.depth() == CV_64F || m.depth() == CV_8U));
    if (m.depth() == CV_8U)
        return py::array_t<std::uint8_t>({m.rows, m.cols}, m.data);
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

}  // namespace globalopt_py
