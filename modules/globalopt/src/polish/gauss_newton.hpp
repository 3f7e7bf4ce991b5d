// A native Levenberg–Marquardt polish for small fractional programs (triangulation: d = 3), for when
// Ipopt's per-call overhead dominates (DESIGN.md §8, issue 3 item 2): Gauss–Newton for L2_L2, and
// iteratively reweighted least squares for the L1 norms. Same contract as polishIpopt: never worse than
// the start, cheirality kept.
#pragma once

#include "polish/ipopt_polish.hpp"

namespace cv {
namespace globalopt {
namespace polish {

/// Levenberg–Marquardt on the stacked residuals r_i = e_i/g_i (r_i = e_i for a convex term), whose
/// squared norm is the L2_L2 cost. The damped normal equations (JᵀJ + λ·diag(JᵀJ)) δ = −Jᵀr are solved
/// densely (d×d); a step that would take a non-convex term below g_i ≥ minDenominator·(1 + |g_i(x0)|)
/// is cut back to that bound, and a step is rejected, and λ raised, unless the cost decreases (every g_i
/// stays above its bound, whatever happens: x moves only on accepted steps). Status: SOLVE_SUCCEEDED when the
/// tolerance test of PolishOptions holds, SEARCH_DIRECTION_BECOMES_TOO_SMALL when λ grows past 1e16
/// with no acceptable step (a local minimum to working precision), MAXIMUM_ITERATIONS_EXCEEDED,
/// INVALID_PROBLEM_DEFINITION for a start with cost +inf.
/// L2_L1 and L1_L1: the same loop on the weighted residuals of IRLS (weights 1/‖r_i‖ per term, or
/// 1/|r_ik| per component, recomputed at every accepted point; the weighted sum majorises the cost,
/// so a Gauss–Newton step on it is a descent direction), every step still judged by the true cost.
/// Throws cv::Exception for bad input (validatePolishInput).
PolishResult polishGaussNewton(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0,
                               const PolishOptions& options = {});

}  // namespace polish
}  // namespace globalopt
}  // namespace cv
