// The calibrated camera pose (DESIGN.md §6): a branch and bound over rotations (angle-axis boxes) and
// the camera-frame depth of the object's centroid, each box bounded by one SOCP — per point the cap
// hull of its rotated position, the rotation's first- and second-order parts shared by all points
// (R = R0(I + [d]ₓ + M): one d, one bounded M, which makes the gap quadratic in the box size and keeps
// points from absorbing their noise independently), the secant bound of §3 and the incumbent cut —
// with certified bounds.
#pragma once

#include <opencv2/globalopt/params.hpp>

#include <Eigen/Core>

#include <string>

namespace cv {
namespace globalopt {
namespace problems {

struct PoseSolution {
    Status status = STATUS_INVALID_INPUT;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< object → camera
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    double cost = std::numeric_limits<double>::infinity();  ///< Σ‖r‖² px² (undistorted image)
    double lowerBound = -std::numeric_limits<double>::infinity();
    double startCost = std::numeric_limits<double>::infinity();  ///< the local (SQPnP + LM) start
    int iterations = 0, nodes = 0, socpSolves = 0, socpIterations = 0;
    double timeTotal = 0, timeSocp = 0, timePolish = 0, timeInit = 0;
    std::string message;
};

/// X: N×3 object points; m: N×2 normalised image points (K⁻¹ applied, distortion removed); A: the 2×2
/// upper-left of K (pixels = A·normalised + c), so residuals are exact pixels. N ≥ 4. Only NORM_L2_L2.
PoseSolution solvePose(const Eigen::MatrixXd& X, const Eigen::MatrixXd& m, const Eigen::Matrix2d& A,
                       const Params& params);

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
