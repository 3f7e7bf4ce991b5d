// The SOCP relaxation of one branch-and-bound node (DESIGN.md §3): its optimum is a lower bound
// on the cost of the fractional program over the node, and every variable has a finite bound, so
// the solver's certified bound (Info::lowerBound) is finite.
#pragma once

#include "bnb/conic_builder.hpp"
#include "bnb/fractional_program.hpp"
#include "conic/problem.hpp"

#include <vector>

namespace cv {
namespace globalopt {
namespace bnb {

enum class RelaxationKind {
    ENVELOPE,  ///< the paper's convex envelope of t/s per term (§3), every norm
    SECANT,    ///< L2_L2 only: ‖e‖²/((U + L)g − UL) per term, no numerator bounds (§3)
    LINEAR,    ///< t_i/U_i per term with the epigraph t_i ≥ f_i (§3, "a cheaper relaxation")
};

/// A node (§3): per term, the denominator interval [L_i, U_i] (ignored for convex terms) and the
/// interval [l_i, u_i] on the f-value t_i = f_i(e_i) of §2's table (‖e‖²/g for L2_L2, ‖e‖ for
/// L2_L1, ‖e‖₁ for L1_L1); and a finite box on the unknowns.
struct NodeBox {
    Eigen::VectorXd L, U;      ///< N, 0 < L_i < U_i
    Eigen::VectorXd l, u;      ///< N, 0 ≤ l_i < u_i (u_i = UB·U_i in a B&B, §3)
    Eigen::VectorXd xlo, xhi;  ///< d, xlo < xhi
};

/// Where the relaxation's variables are (−1: not present for that term).
struct NodeLayout {
    int d = 0;                                 ///< x = conic variables [0, d)
    std::vector<int> t;                        ///< per term: t_i (ρ_i for a SECANT non-convex term)
    std::vector<int> sPrime, rPrime, rSecond;  ///< ENVELOPE split variables
    std::vector<int> w;                        ///< L1_L1: first of the term's m variables w ≥ |e|
};

struct NodeRelaxation {
    conic::Problem problem;
    NodeLayout layout;
    /// What depends on the box (h rows, positions in G's value array, c entries); the variable
    /// bounds xlo/xhi always do. The pattern of G and A is a function of (program, kind,
    /// lowerCones) only, so a Solver set up on one node takes any other node through
    /// updateH / updateGValues / updateC / updateBounds.
    ChangingEntries changing;
};

struct NodeRelaxationOptions {
    /// ENVELOPE: keep r' and its cone r'·s' ≥ (λ√l)² even when l_i = 0 (fixed pattern for any l).
    /// False drops them (the B&B's usual l = 0, one cone less per term) and then requires l = 0.
    bool lowerCones = true;
    /// Optimality-based bound tightening (§4): add the objective cut "relaxation objective ≤ cutValue"
    /// as one more orthant row (coefficients and cutValue marked as varying), so that minimising and
    /// maximising a denominator over this set bounds it among the points better than the cut.
    bool objectiveCut = false;
    double cutValue = 0;
};

/// Throws cv::Exception naming the argument: sizes, non-finite entries, L_i ≤ 0, L_i ≥ U_i,
/// l_i < 0, l_i ≥ u_i, xlo ≥ xhi, SECANT with a norm other than L2_L2.
void validateNode(const FractionalProgram& program, const NodeBox& box, RelaxationKind kind,
                  const NodeRelaxationOptions& options = NodeRelaxationOptions());

/// The relaxation (see node_relaxation.cpp for the rows). Validates program and box.
NodeRelaxation buildNodeRelaxation(const FractionalProgram& program, const NodeBox& box, RelaxationKind kind,
                                   const NodeRelaxationOptions& options = NodeRelaxationOptions());

/// The unknowns x of a conic solution (its minimiser is feasible for the node, so cost(x) is an
/// upper bound, §3 — re-evaluate it with cost(), §7).
Eigen::VectorXd nodeUnknowns(const NodeRelaxation& relaxation, const conic::Vector& conicX);

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
