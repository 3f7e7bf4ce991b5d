// What every fractional-program formulation (triangulation, projections) does around the branch and
// bound: options from Params in program units, the search, the final polish, and the counts copied into
// its solution.
#pragma once

#include "bnb/branch_and_bound.hpp"

#include <opencv2/globalopt/params.hpp>

namespace cv {
namespace globalopt {
namespace problems {

/// Tolerances in program units (absTol / costScale), limits, the local solver of Params, and the
/// measurement hooks GLOBALOPT_OBBT ("root,child") and GLOBALOPT_RELAX (0 envelope, 1 secant, 2 linear).
/// ratioBound: the user's maxReprojError in program units (+inf: none).
bnb::BnbOptions searchOptions(const Params& params, double costScale, double ratioBound, int obbtRoot, int obbtChild);

/// The search from x0, then (L1 norms) the final polish of polishProgram; returns the best x (r.x if the
/// polish did not improve). *polishSeconds gets the final polish's time.
Eigen::VectorXd runSearch(const Params& params, const bnb::FractionalProgram& program, const Eigen::VectorXd& x0,
                          const bnb::BnbOptions& options, bnb::BnbResult& r, double* polishSeconds);

/// Status and message of a search into a solution struct with those field names; its counts and times
/// are added (a retried search reports all the work done).
template <class Solution> void copyCounts(const bnb::BnbResult& r, double polishSeconds, Solution& out) {
    out.status = r.status;
    out.message = r.message;
    out.iterations += r.iterations;
    out.nodes += r.nodes;
    out.socpSolves += r.socpSolves;
    out.socpIterations += r.socpIterations;
    out.timeSocp += r.timeSocp;
    out.timePolish += r.timePolish + polishSeconds;
    out.timeInit += r.timeInit;
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
