// The initial box of the branch and bound (DESIGN.md §5, paper §5.2): the range of the branching
// denominators over the γ-region {x : ratio_j(x) ≤ ρ for every term j, the program's inequalities},
// by the project's own conic solver, certified; then the other denominators by propagation (and by
// their own solves where propagation leaves them unbounded below 0), and a finite box on x.
#pragma once

#include "bnb/branching_set.hpp"
#include "bnb/solve_counters.hpp"
#include "bnb/unknowns_box.hpp"
#include "bnb/node_relaxation.hpp"
#include "conic/solver.hpp"

namespace cv {
namespace globalopt {
namespace bnb {


enum class GammaStatus {
    OK,          ///< box holds every point of the γ-region
    EMPTY,       ///< the γ-region is certified empty
    UNBOUNDED,   ///< no finite box could be certified (the region may be unbounded)
    NUMERICAL,   ///< a bound could not be certified (solver trouble)
};


struct GammaResult {
    GammaStatus status = GammaStatus::NUMERICAL;
    NodeBox box;  ///< L, U for every non-convex term (convex terms: 1, 1); xlo, xhi; l, u unset
    XBoxMap xmap; ///< the map that gave box.xlo/xhi, fixed rows' ranges filled in (for per-node boxes)
    std::string message;
};

/// ρ bounds each term's ratio: ‖e_j‖₂/g_j ≤ ρ for the L2 norms, ‖e_j‖₁/g_j ≤ ρ for L1_L1 (g ≡ 1 for a
/// convex term). `centre` is a point of the region (the incumbent), around which trial x-boxes of
/// growing radius are tried; the bounds are certified over region ∩ trial box and the result is kept
/// only when the box it implies lies strictly inside the trial box — then, the region being convex
/// and containing `centre`, it lies inside the trial box altogether, so the bounds hold on the whole
/// region (a convexity argument; no a-priori bound on x is assumed).
GammaResult gammaInitialBox(const FractionalProgram& program, const BranchingSet& set, double rho,
                            const Eigen::VectorXd& centre, SolveCounters& counters);


}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
