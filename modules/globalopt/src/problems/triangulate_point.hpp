// One point of a triangulation, end to end: a linear start in front of every camera, the chart and
// scaling of DESIGN.md §2, a local polish, the branch and bound, and the answer in the caller's frame
// and units. The public functions (api/triangulation.cpp) run this per point.
#pragma once

#include "problems/triangulation_program.hpp"

#include <opencv2/globalopt/params.hpp>

#include <string>
#include <vector>

namespace cv {
namespace globalopt {
namespace problems {

struct PointSolution {
    Status status = STATUS_INVALID_INPUT;
    /// Homogeneous, X₄ ≥ 0, in front of every camera; (x, 1) exactly when the point is finite, so that cost
    /// is the cost of the Euclidean x the caller gets.
    Eigen::Vector4d X = Eigen::Vector4d::Zero();
    double cost = std::numeric_limits<double>::infinity();  ///< caller's units
    double lowerBound = -std::numeric_limits<double>::infinity();
    int iterations = 0, nodes = 0, socpSolves = 0, socpIterations = 0;
    double timeTotal = 0, timeSocp = 0, timePolish = 0, timeInit = 0;
    double startCost = std::numeric_limits<double>::infinity();  ///< the linear start's cost
    double localCost = std::numeric_limits<double>::infinity();  ///< after the first polish
    std::string message;
};

/// Never throws for a bad point (status STATUS_INVALID_INPUT with the reason in message); params must
/// be valid (checked by the caller).
PointSolution triangulatePoint(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv,
                               const Params& params);

/// The local solver Params choose (none when params.polish is false), for any program. final: the last
/// polish of a search — for the L1 norms with LOCAL_AUTO, Ipopt after the native solver, because IRLS
/// stops short of a kink (measured: up to 2.8e-4 relative above Ipopt's minimum on dinosaur tracks).
bool polishProgram(const Params& params, const bnb::FractionalProgram& program, const Eigen::VectorXd& x0,
                   Eigen::VectorXd& x, double& cost, bool final = false);

/// Σ over views of the norm's cost of the reprojection error of X (homogeneous); +inf if X is not in front
/// of a camera (P_i.row(2)·X ≤ 0).
double reprojectionCost(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv, ErrorNorm norm,
                        const Eigen::Vector4d& X);

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
