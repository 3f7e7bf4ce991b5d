// numpy ↔ cv::Mat for the geometry functions: cv2's conventions (float32 stays float32, other numbers
// become float64; (N, 1, k) arrays are k-channel), every failure a cv::Exception naming the argument.
#pragma once

#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace globalopt_py {

/// A copy of a 2-D array (rows×cols, one channel) or an (N, 1, k) / (1, N, k) array (k channels).
cv::Mat toMat(const pybind11::handle& obj, const std::string& name);
/// A list/tuple of arrays.
std::vector<cv::Mat> toMats(const pybind11::handle& seq, const char* name);
/// A continuous single-channel CV_32F/CV_64F/CV_8U Mat as a new 2-D numpy array.
pybind11::array matToNumpy(const cv::Mat& m);

}  // namespace globalopt_py
