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
    Eigen::Vector4d X = Eigen::Vector4d::Zero();  ///< homogeneous, X₄ ≥ 0, in front of every camera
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

/// The local solver Params choose (empty when params.polish is false), for any program.
bool polishProgram(const Params& params, const bnb::FractionalProgram& program, const Eigen::VectorXd& x0,
                   Eigen::VectorXd& x, double& cost);

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
