// globalopt: certified N-view triangulation (Kahl et al., IJCV 2008, §4.1).
#ifndef OPENCV_GLOBALOPT_TRIANGULATION_HPP
#define OPENCV_GLOBALOPT_TRIANGULATION_HPP

#include "opencv2/globalopt/params.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <vector>

namespace cv {
namespace globalopt {

//! @addtogroup globalopt
//! @{

/// Called from the thread that called the batch function: at the start, about every 0.1 s and at the end,
/// with the number of points finished and the total. Return false to cancel: the points not yet
/// started are left with STATUS_INVALID_INPUT and the message "cancelled".
using ProgressCallback = std::function<bool(int done, int total)>;

/** @brief Two-view triangulation with `cv::triangulatePoints`' signature, certified globally optimal.

@param projMatr1 3×4 projection matrix of the first camera (CV_32F or CV_64F).
@param projMatr2 3×4 projection matrix of the second camera.
@param projPoints1 2×N, N×2 or N×1×2 (2-channel) array of points in the first image.
@param projPoints2 the same in the second image, same N.
@param points4D 4×N output, homogeneous, of projPoints1's type (CV_32F or CV_64F), as cv::triangulatePoints.

Minimises Σ‖r‖² (NORM_L2_L2) with the default Params, each point in front of both cameras, and
certifies each to relTol = 1 %. A point that could not be triangulated (cameras with a common centre,
a point at a camera centre) is returned as (0, 0, 0, 0). Use the N-view form for a Report.
*/
CV_EXPORTS_W void triangulatePoints(InputArray projMatr1, InputArray projMatr2, InputArray projPoints1,
                                    InputArray projPoints2, OutputArray points4D);

/** @brief N-view triangulation of M points, certified globally optimal under Params::norm.

@param points2d one array per view, 2×M or M×2 (CV_32F or CV_64F), with NaN in both coordinates
       where the point is not seen in that view (cv::sfm::triangulatePoints' layout).
@param projectionMatrices one 3×4 matrix per view, same count as points2d.
@param points3d 3×M CV_64F output: the Euclidean points. A point without a result (fewer than two
       observations, invalid) is NaN, and so is an optimum at infinity (a direction, X₄ = 0: its
       itemMessage says so; forward motion with noise can have one).
@param params norm, tolerances, limits, numThreads (points are solved in parallel).
@param report totals (status: OPTIMAL only if every point is; cost and lowerBound are sums) and, in
       the item* arrays, one entry per point.
@param progress optional, see ProgressCallback.

Every point is constrained to lie in front of every camera that sees it. Per point, status
STATUS_INVALID_INPUT (with the reason in itemMessage) for fewer than two observations, all its
cameras sharing one centre, or an observation that is not finite; the rest of the batch is solved.
STATUS_INFEASIBLE (certified, the point NaN) where no point is in front of every camera that sees it
(a camera matrix of the wrong sign can do that). Where the constrained optimum is not attained — the
cost's infimum is the limit at a camera centre, approached along that camera's ray through its
observation (a point just in front of a camera, seen through noise, or a camera facing away) — the
point returned is on that ray just in front of the camera (10⁻¹⁰ to 10⁻³ of the scene's size), and
its cost, the one reported and certified, is within the tolerance of the infimum.
Malformed arrays (P not 3×4, non-finite P, views of different lengths, wrong shapes) raise cv::Exception.
*/
CV_EXPORTS void triangulatePoints(const std::vector<Mat>& points2d, const std::vector<Mat>& projectionMatrices,
                                  OutputArray points3d, const Params& params, Report& report,
                                  const ProgressCallback& progress = ProgressCallback());

//! @}

}  // namespace globalopt
}  // namespace cv

#endif  // OPENCV_GLOBALOPT_TRIANGULATION_HPP
