// The point arrays of the OpenCV-facing functions (estimateProjectionGlobal, findHomographyGlobal,
// solvePnPGlobal): one reader for the layouts OpenCV accepts, every failure a cv::Exception naming the
// argument.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>

namespace cv {
namespace globalopt {

/// N points of k coordinates from an N×k single-channel array or an N×1 / 1×N k-channel one
/// (std::vector<Point2f>, <Point3f>, …), CV_32F or CV_64F, as N×k doubles. k = 0: any k. Throws naming
/// `name` for an empty array, another depth or layout, a different k, or a non-finite entry.
Eigen::MatrixXd pointRows(InputArray a, const char* name, int k = 0);

}  // namespace globalopt
}  // namespace cv
