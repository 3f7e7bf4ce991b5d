// globalopt: certified globally optimal multiview geometry, an OpenCV-compatible module.
#ifndef OPENCV_GLOBALOPT_PARAMS_HPP
#define OPENCV_GLOBALOPT_PARAMS_HPP

#include <opencv2/core.hpp>

#include <limits>
#include <string>
#include <vector>

namespace cv {
namespace globalopt {

//! @addtogroup globalopt
//! @{

/// The cost minimised over the residuals r_i (pixels) of the N observations.
enum ErrorNorm {
    NORM_L2_L2 = 0,  ///< Σ ‖r_i‖₂²: Gaussian noise, the usual reprojection error
    NORM_L2_L1 = 1,  ///< Σ ‖r_i‖₂: Laplacian noise on the distance (robust)
    NORM_L1_L1 = 2,  ///< Σ ‖r_i‖₁: Laplacian noise per coordinate (robust)
};

/// How a global solve ended, and whether its result may be used.
enum Status {
    STATUS_OPTIMAL,          ///< usable and certified: cost − lowerBound ≤ max(absTol, relTol·cost)
    STATUS_ITERATION_LIMIT,  ///< usable, not certified: maxIterations reached; lowerBound still holds
    STATUS_TIME_LIMIT,       ///< usable, not certified: timeLimit reached; lowerBound still holds
    STATUS_INFEASIBLE,       ///< not usable: no point satisfies the constraints (cheirality, maxReprojError)
    STATUS_NUMERICAL_ERROR,  ///< not usable as optimal: a relaxation broke down; the estimate is the best
                             ///< found
    STATUS_INVALID_INPUT,  ///< not usable: input or Params rejected (see message); also a report never filled
};

/// Values of Params::localSolver.
enum LocalSolver {
    LOCAL_AUTO = 0,    ///< the benchmarks' choice (see Params::localSolver)
    LOCAL_IPOPT = 1,   ///< Ipopt, exact derivatives, cheirality as inequalities (every norm)
    LOCAL_NATIVE = 2,  ///< native Levenberg–Marquardt (iteratively reweighted for the L1 norms)
};

/// Options of every global solve. Each comment states the exact test the option enters.
struct CV_EXPORTS_W_SIMPLE Params {
    /// The cost minimised. Valid: one of the ErrorNorm values.
    CV_PROP_RW ErrorNorm norm = NORM_L2_L2;
    /// Relative tolerance: stop with STATUS_OPTIMAL when UB − LB ≤ max(absTol, relTol·UB).
    /// Valid: finite, 0 ≤ relTol < 1.
    CV_PROP_RW double relTol = 0.01;
    /// Absolute tolerance, in the cost's units (px² for NORM_L2_L2, px otherwise): the same test.
    /// Valid: finite, ≥ 0; absTol and relTol not both 0.
    CV_PROP_RW double absTol = 1e-9;
    /// Stop with STATUS_ITERATION_LIMIT after this many branch-and-bound splits.
    /// Valid: ≥ 1.
    CV_PROP_RW int maxIterations = 10000;
    /// Stop with STATUS_TIME_LIMIT when the wall time of the call exceeds this many seconds
    /// (tested between branch-and-bound iterations). 0 = no limit. Valid: finite, ≥ 0.
    CV_PROP_RW double timeLimit = 0;
    /// γ of the initial box (paper §5.2), pixels: every residual of an accepted point satisfies
    /// ‖r_i‖ ≤ maxReprojError. 0 = exact, derived from the incumbent's cost. Valid: finite, ≥ 0.
    CV_PROP_RW double maxReprojError = 0;
    /// Refine the incumbent with a local solver (Ipopt) before and during the search. The
    /// certificate does not depend on it; a good incumbent early only makes pruning bite.
    CV_PROP_RW bool polish = true;
    /// Which local solver polishes (when polish is true). LOCAL_AUTO: the native Levenberg–Marquardt
    /// (iteratively reweighted for the L1 norms) during the search, where Ipopt's fixed cost per call
    /// (~4 ms) would dominate, and for the L1 norms one final Ipopt polish, which reaches the kinks
    /// the reweighting approaches only slowly. LOCAL_IPOPT: Ipopt throughout. LOCAL_NATIVE: native only.
    /// (solvePnPGlobal always polishes on SE(3) with its own Levenberg–Marquardt.) Valid: a LocalSolver.
    CV_PROP_RW int localSolver = LOCAL_AUTO;
    /// Worker threads for batches of independent problems (points of a triangulation, ...).
    /// 0 = cv::getNumThreads(). Valid: ≥ 0.
    CV_PROP_RW int numThreads = 1;

    /// True if every option is valid; otherwise false, with the first offending option, its value
    /// and the valid range in *why (when why is not null).
    bool isValid(std::string* why = nullptr) const;
};

/// What a global solve did. Costs are in the caller's units (pixels, or pixels squared).
struct CV_EXPORTS_W_SIMPLE Report {
    CV_PROP_RW Status status = STATUS_INVALID_INPUT;
    /// Cost of the returned estimate: the upper bound UB. +inf if no feasible point was found.
    CV_PROP_RW double cost = std::numeric_limits<double>::infinity();
    /// Certified lower bound LB on the optimal cost (valid whatever the status). −inf if none.
    CV_PROP_RW double lowerBound = -std::numeric_limits<double>::infinity();
    /// UB − LB.
    CV_PROP_RW double gap = std::numeric_limits<double>::infinity();
    CV_PROP_RW int iterations = 0;      ///< branch-and-bound splits
    CV_PROP_RW int nodes = 0;           ///< boxes created (root included)
    CV_PROP_RW int socpSolves = 0;      ///< conic programs solved (bounds, γ-initialisation, propagation)
    CV_PROP_RW int socpIterations = 0;  ///< interior-point iterations over all of them
    CV_PROP_RW double timeTotal = 0;    ///< s: the whole call
    CV_PROP_RW double timeSocp = 0;     ///< s: in the conic solver
    CV_PROP_RW double timePolish = 0;   ///< s: in the local solver
    CV_PROP_RW double timeInit = 0;     ///< s: initial estimate and initial box (its conic solves also count in timeSocp)
    CV_PROP_RW std::string message;     ///< human-readable: why it stopped, what was wrong

    /// Batches (one entry per item, e.g. per point of a triangulation); empty for a single problem.
    /// The scalar fields above are then totals: status OPTIMAL only if every item is (else the
    /// first non-optimal item's status), cost and lowerBound sums (a sum of certified bounds is a
    /// certified bound on the sum), counts and times summed over items (timeTotal: the wall time).
    CV_PROP_RW std::vector<int> itemStatus;
    CV_PROP_RW std::vector<double> itemCost, itemLowerBound, itemGap, itemTime;
    CV_PROP_RW std::vector<int> itemIterations, itemNodes, itemSocpSolves, itemSocpIterations;
    CV_PROP_RW std::vector<std::string> itemMessage;

    /// One line for logs: status, cost, bound, gap, counts and times.
    CV_WRAP std::string brief() const;
};

//! @}

}  // namespace globalopt
}  // namespace cv

#endif  // OPENCV_GLOBALOPT_PARAMS_HPP
