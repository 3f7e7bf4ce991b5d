// The branch and bound of DESIGN.md §3–5 (paper Algorithm 1–2), generic over the fractional program:
// the initial box by γ-initialisation, best-first search over boxes of the branching denominators,
// certified SOCP lower bounds (only those prune), bounds propagation into every child, the split at
// the relaxation's value clamped to [α, 1 − α], polished incumbents. Knows nothing about cameras.
#pragma once

#include "bnb/fractional_program.hpp"
#include "bnb/node_relaxation.hpp"

#include <opencv2/globalopt/params.hpp>

#include <functional>
#include <string>

namespace cv {
namespace globalopt {
namespace bnb {

/// A local solver: from x0, a point with cost ≤ cost(x0) (polish::polishIpopt or polishGaussNewton).
/// Returns false when it did not improve.
using LocalSolverFn = std::function<bool(const FractionalProgram&, const Eigen::VectorXd& x0,
                                         Eigen::VectorXd& x, double& cost)>;

struct BnbOptions {
    double relTol = 0.01;  ///< stop when UB − LB ≤ max(absTol, relTol·UB) (program units)
    double absTol = 1e-9;
    int maxIterations = 10000;  ///< splits
    double timeLimit = 0;       ///< s, 0 = none
    /// The user's bound on each term's ratio (‖e‖₂/g, ‖e‖₁/g for L1_L1), program units; +inf = none,
    /// then ρ comes from the incumbent (exact, §5).
    double ratioBound = std::numeric_limits<double>::infinity();
    /// Relaxation: SECANT for L2_L2 and ENVELOPE otherwise unless set (measured, see the issue note).
    bool autoKind = true;
    RelaxationKind kind = RelaxationKind::SECANT;
    double alpha = 0.5;        ///< split clamp (§4)
    LocalSolverFn localSolver;  ///< empty = no polish
    int maxPolishes = 3;        ///< polishes of improved candidates during the search
    double rankTol = 1e-9;      ///< branching set rank threshold (relative)
    bool warmStart = false;     ///< warm-start each child's SOCP from the last solve
    /// Optimality-based bound tightening (§4): rounds at the root (when the root does not already
    /// prune) and on every child — per round, min and max of each branching denominator over the
    /// relaxation plus the cut "objective ≤ UB − tolerance", then propagation.
    int obbtRootRounds = 0;
    int obbtChildRounds = 0;
};

struct BnbResult {
    Status status = STATUS_NUMERICAL_ERROR;
    Eigen::VectorXd x;  ///< best point (the incumbent), program units
    double cost = std::numeric_limits<double>::infinity();  ///< UB
    double lowerBound = -std::numeric_limits<double>::infinity();
    int iterations = 0, nodes = 0, socpSolves = 0, socpIterations = 0, polishes = 0;
    int obbtSolves = 0;  ///< of socpSolves, those of bound tightening
    int rank = 0;  ///< branched dimensions
    double timeSocp = 0, timePolish = 0, timeInit = 0, timeTotal = 0;
    /// γ-initialisation found no trial box containing the region where every term is ≤ UB.
    bool unboundedRegion = false;
    std::string message;
};

/// Minimises the program's cost from the incumbent x0 (finite cost: in front, inequalities hold).
/// Throws cv::Exception for a bad program or x0; numerical trouble is a status.
BnbResult branchAndBound(const FractionalProgram& program, const Eigen::VectorXd& x0,
                         const BnbOptions& options = BnbOptions());

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
