// globalopt: certified globally optimal multiview geometry, an OpenCV-compatible module.
#ifndef OPENCV_GLOBALOPT_HPP
#define OPENCV_GLOBALOPT_HPP

#include "opencv2/globalopt/params.hpp"
#include "opencv2/globalopt/pnp.hpp"
#include "opencv2/globalopt/projection.hpp"
#include "opencv2/globalopt/triangulation.hpp"

/**
@defgroup globalopt Certified globally optimal multiview geometry

Estimators for the classic small problems of multiview geometry — N-view triangulation,
camera resection, 2D and 3D homographies and the calibrated camera pose — that return the
*global* minimum of the reprojection error together with a proof of it, following
Kahl, Agarwal, Chandraker, Kriegman and Belongie, "Practical Global Optimization for Multiview
Geometry", IJCV 2008 @cite Kahl2008.

Each problem is written as a sum-of-ratios fractional program over the residuals r_i (pixels).
A branch and bound over the ratios' denominators bounds every box from below by a second-order
cone program (the convex envelope of each ratio), solved by the module's own interior-point
solver; the best point found so far, polished locally (Ipopt), bounds it from above. The search
stops when the two meet: the status cv::globalopt::STATUS_OPTIMAL means
UB − LB ≤ max(absTol, relTol·UB) with LB certified in floating point, not merely that a solver
stopped.

Three costs are available (cv::globalopt::ErrorNorm): the sum of squared residual norms
(Gaussian noise, the usual reprojection error), the sum of residual 2-norms and the sum of
residual 1-norms (both robust to outliers).

Every call takes a cv::globalopt::Params (tolerances, limits, the norm) and fills a
cv::globalopt::Report (status, cost, certified lower bound, gap, counts, time per phase).
Bad input raises cv::Exception naming the argument; bad options are caught by
cv::globalopt::Params::isValid; numerical trouble is a status in the report, never an exception.
*/

#endif  // OPENCV_GLOBALOPT_HPP
