// A finite box on the unknowns x, for the certified bounds of DESIGN.md §3: interval arithmetic on d
// independent linear forms of x with known ranges — the branching denominators (per node) and numerator
// rows or solved directions (fixed at the root).
#pragma once

#include "bnb/branching_set.hpp"

#include <Eigen/Core>

#include <vector>

namespace cv {
namespace globalopt {
namespace bnb {

/// A few ulps below / above v, so that adding an offset to a certified bound in floating point never
/// cuts a point.
inline double roundedDown(double v) { return v - 4e-16 * (1.0 + (v < 0 ? -v : v)); }
inline double roundedUp(double v) { return v + 4e-16 * (1.0 + (v < 0 ? -v : v)); }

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

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
