// The initial box of the branch and bound (DESIGN.md §5, paper §5.2): the range of the branching
// denominators over the γ-region {x : ratio_j(x) ≤ ρ for every term j, the program's inequalities},
// by the project's own conic solver, certified; then the other denominators by propagation (and by
// their own solves where propagation leaves them unbounded below 0), and a finite box on x.
#pragma once

#include "bnb/branching_set.hpp"
#include "bnb/node_relaxation.hpp"
#include "conic/solver.hpp"

namespace cv {
namespace globalopt {
namespace bnb {

struct SolveCounters {
    int solves = 0;
    int iterations = 0;
    double seconds = 0;
    /// firstOfSolver: the Solver's one-off setup (Info::timeSetup, repeated in every later Info) is counted.
    void add(const conic::Info& info, bool firstOfSolver) {
        ++solves;
        iterations += info.iterations;
        seconds += info.timeTotal + (firstOfSolver ? info.timeSetup : 0.0);
    }
};

enum class GammaStatus {
    OK,          ///< box holds every point of the γ-region
    EMPTY,       ///< the γ-region is certified empty
    UNBOUNDED,   ///< no finite box could be certified (the region may be unbounded)
    NUMERICAL,   ///< a bound could not be certified (solver trouble)
};

/// The x-box implied by d independent linear forms of x with known ranges: the r branching
/// denominators (a_bᵀx ∈ [L_b − a0_b, U_b − a0_b], per node) and d − r fixed rows q_kᵀx ∈ [lo_k, hi_k]
/// — numerator rows, whose range |e_ik| ≤ ρ·U_i holds on the whole γ-region, or, where they do not
/// complete the rank, directions whose range was solved for. Interval arithmetic on x = Q⁻¹v,
/// widened by its rounding.
struct XBoxMap {
    Eigen::MatrixXd rows;          ///< d×d: the a_B rows first, then the fixed rows
    Eigen::MatrixXd Qinv;          ///< inverse of rows
    Eigen::VectorXd q0;            ///< r: a0_B
    Eigen::VectorXd fixedLo, fixedHi;  ///< d − r ranges of the fixed rows (±inf until known)
    std::vector<char> solved;      ///< d − r: true for a direction whose range needs its own solves
    bool valid = false;
};
/// The a_B rows completed to rank d, first by numerator rows (ranges from |e_ik| ≤ ρ·g_i ≤ ρ·U_i, ρ for a
/// convex term; no solve needed; picked greedily by what each adds per unit of range), then by an
/// orthonormal complement (solved). U: the denominators' upper bounds (size 0: convex terms only).
XBoxMap makeXBoxMap(const FractionalProgram& program, const BranchingSet& set, double rho,
                    const Eigen::VectorXd& U = Eigen::VectorXd());
void xBoxFromDenominators(const XBoxMap& map, const BranchingSet& set, const Eigen::VectorXd& L,
                          const Eigen::VectorXd& U, Eigen::VectorXd& xlo, Eigen::VectorXd& xhi);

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
