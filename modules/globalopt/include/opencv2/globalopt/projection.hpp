// globalopt: certified projective maps P^n → P^m — resection, homographies (Kahl et al., IJCV 2008, §4.2).
#ifndef OPENCV_GLOBALOPT_PROJECTION_HPP
#define OPENCV_GLOBALOPT_PROJECTION_HPP

#include "opencv2/globalopt/params.hpp"

#include <opencv2/core.hpp>

namespace cv {
namespace globalopt {

//! @addtogroup globalopt
//! @{

/** @brief The projective map P^n → P^m (n ≥ m ≥ 1) that minimises the reprojection cost in the target,
certified globally optimal.

@param src N×n source points: an N×n single-channel matrix, or N×1 / 1×N with n channels
       (std::vector<Point3f> for resection, std::vector<Point2f> for a homography), CV_32F or CV_64F.
@param dst N×m target points, same N, same layouts.
@param params norm, tolerances, limits; maxReprojError restricts every residual (pixels).
@param report status, cost (target units: px² for NORM_L2_L2, px otherwise), certified lowerBound, …

@return the (m+1)×(n+1) CV_64F matrix H, y ~ H·(X, 1), scaled to unit Frobenius norm with every source
point at a positive depth (h_{m+1}ᵀ(X_i, 1) > 0): a 3×4 camera for n = 3, m = 2; a homography for n = m.
Empty when no estimate could be made (see report.status: STATUS_INVALID_INPUT with "degenerate
configuration" when the points do not determine H — collinear points for a homography, coplanar object
points for a 3×4 camera).

At least ⌈((m+1)(n+1) − 1)/m⌉ points are needed (6 for a camera, 4 for a homography, 5 for a 3D
homography). Malformed input (sizes, non-finite values, too few points, n < m) raises cv::Exception.
*/
CV_EXPORTS_W Mat estimateProjectionGlobal(InputArray src, InputArray dst, const Params& params, CV_OUT Report& report);

/** @brief `cv::findHomography` with a certified globally optimal final estimate.

Same conventions: method 0 uses every point; RANSAC, LMEDS, RHO and the USAC methods first select
inliers with cv::findHomography itself (same threshold, maxIters and confidence), and the certified
optimum is then computed over those inliers. The mask (N×1 CV_8U) marks the points used. H is 3×3
CV_64F with H₃₃ = 1; empty where OpenCV would return an empty matrix (or when no estimate could be
made: see report).
*/
CV_EXPORTS_W Mat findHomographyGlobal(InputArray srcPoints, InputArray dstPoints, int method,
                                      double ransacReprojThreshold, OutputArray mask, int maxIters,
                                      double confidence, const Params& params, CV_OUT Report& report);
/// The same without a report.
CV_EXPORTS Mat findHomographyGlobal(InputArray srcPoints, InputArray dstPoints, int method = 0,
                                    double ransacReprojThreshold = 3, OutputArray mask = noArray(),
                                    int maxIters = 2000, double confidence = 0.995, const Params& params = Params());

//! @}

}  // namespace globalopt
}  // namespace cv

#endif  // OPENCV_GLOBALOPT_PROJECTION_HPP
