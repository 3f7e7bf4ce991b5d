// globalopt: certified calibrated camera pose (DESIGN.md §6).
#ifndef OPENCV_GLOBALOPT_PNP_HPP
#define OPENCV_GLOBALOPT_PNP_HPP

#include "opencv2/globalopt/params.hpp"

#include <opencv2/core.hpp>

namespace cv {
namespace globalopt {

//! @addtogroup globalopt
//! @{

/** @brief The camera pose that minimises the sum of squared reprojection errors, certified globally
optimal — `cv::solvePnP`'s conventions.

@param objectPoints N×3 / 1×N×3 / N×1×3 (CV_32F or CV_64F; std::vector<Point3f> works), N ≥ 4.
@param imagePoints N×2 / 1×N×2 / N×1×2, same N.
@param cameraMatrix 3×3 K with third row (0, 0, 1).
@param distCoeffs as cv::solvePnP (empty = none). Distortion is removed from the image points first
       (cv::undistortPoints); residuals are then measured in pixels of the *undistorted* image, A·(p − m)
       with A the upper-left 2×2 of K — exactly the pixel error when there is no distortion.
@param rvec output Rodrigues rotation (3×1 CV_64F), object → camera.
@param tvec output translation (3×1 CV_64F).
@param params relTol, absTol, maxIterations, timeLimit; only NORM_L2_L2 (otherwise cv::Exception).
@param report status (OPTIMAL = certified: cost − lowerBound ≤ max(absTol, relTol·cost)), cost (px²), …

@return true when a pose is returned (report.status says whether it is certified).

The search branches over rotations (angle-axis boxes) and the depth of the object's centroid; each box
is bounded by an SOCP (cap hulls of the rotated points, the rotation's first- and second-order parts
shared by every point, the secant bound and the incumbent cut), solved by the module's own conic solver. The start is the best of SQPnP, EPnP
and ITERATIVE, refined by Levenberg–Marquardt in pixels.
*/
CV_EXPORTS_W bool solvePnPGlobal(InputArray objectPoints, InputArray imagePoints, InputArray cameraMatrix,
                                 InputArray distCoeffs, OutputArray rvec, OutputArray tvec, const Params& params,
                                 CV_OUT Report& report);

//! @}

}  // namespace globalopt
}  // namespace cv

#endif  // OPENCV_GLOBALOPT_PNP_HPP
