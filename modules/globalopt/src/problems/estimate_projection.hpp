// One projective map P^n → P^m end to end: the frame, a normalised DLT start in front of every point
// (or the SOCP fallback of DESIGN.md §5 when the DLT is not), a local polish, the branch and bound with
// bound tightening, and the answer in the caller's coordinates and units.
#pragma once

#include "problems/projection_program.hpp"

#include <opencv2/globalopt/params.hpp>

#include <string>

namespace cv {
namespace globalopt {
namespace problems {

struct ProjectionSolution {
    Status status = STATUS_INVALID_INPUT;
    Eigen::MatrixXd H;  ///< (m+1)×(n+1), caller's coordinates, unit Frobenius norm, depths positive
    double cost = std::numeric_limits<double>::infinity();
    double lowerBound = -std::numeric_limits<double>::infinity();
    int iterations = 0, nodes = 0, socpSolves = 0, socpIterations = 0;
    double timeTotal = 0, timeSocp = 0, timePolish = 0, timeInit = 0;
    double startCost = std::numeric_limits<double>::infinity();  ///< the DLT (or fallback) start
    double localCost = std::numeric_limits<double>::infinity();  ///< after the first polish
    std::string message;
};

/// The fewest correspondences that determine a P^n → P^m map: ⌈((m+1)(n+1) − 1)/m⌉.
int minimalPoints(int n, int m);

/// src N×n, dst N×m (caller's coordinates). Throws for malformed input (sizes, non-finite, N below
/// minimalPoints); a degenerate configuration is STATUS_INVALID_INPUT with the reason in message.
/// params must be valid.
ProjectionSolution estimateProjection(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, const Params& params);

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
