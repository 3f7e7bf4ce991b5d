// A finish for the non-smooth norms in triangulation (d = 3): where a view's residual vanishes at the
// minimum, L2_L1 and L1_L1 have a kink there, and the minimum lies on that view's ray. IRLS converges
// to such a point only linearly, and Ipopt on the smoothed L2_L1 can end in restoration failure short
// of it (dinosaur points were seen ending 1.2–1.3e-5 relative above the local minimum). On the ray the
// cost is a function of one variable, which a bracketing search minimises to working precision.
#pragma once

#include "polish/ipopt_polish.hpp"

namespace cv {
namespace globalopt {
namespace polish {

/// For the two views with the smallest residual at x0 (r_i = e_i/g_i, by ‖r_i‖): the ray where
/// e_i(x) = 0 (E_i is 2×3), through the point of it nearest x0; along it the true cost is bracketed
/// from that point (steps growing ×2 from 1e-6·(1 + ‖x0‖∞)) and the bracket narrowed by golden section
/// until it is 1e-14·(1 + ‖x‖∞) wide. The best point found replaces x0 only if it is strictly cheaper
/// (acceptIfBetter: finite, in front of every camera). Status SOLVE_SUCCEEDED; iterations = cost
/// evaluations. For programs with d ≠ 3 or terms that are not 2×3, and for L2_L2 (smooth, no kink), x0
/// is returned as it is. Throws cv::Exception for bad input (validatePolishInput).
PolishResult polishAlongRays(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0,
                             const PolishOptions& options = {});

}  // namespace polish
}  // namespace globalopt
}  // namespace cv
