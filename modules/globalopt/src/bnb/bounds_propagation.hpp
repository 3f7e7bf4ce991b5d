// Bounds propagation and the split rule of DESIGN.md §4 (paper §3.3, §5.1): every in-span
// denominator's range over a node follows from the box of the branching denominators g_B by one
// interval-arithmetic line; the node is split on a denominator of B only.
#pragma once

#include "bnb/branching_set.hpp"
#include "bnb/node_relaxation.hpp"

namespace cv {
namespace globalopt {
namespace bnb {

/// For every in-span non-convex term i outside B: [L_i, U_i] ∩= the range of
/// C.row(i)·g_B + dOffset[i] over the box Π_b [L_b, U_b] (exact: the box of g_B is attained, g_B
/// being onto R^r), widened outward by the rounding of the computation and by the remainder of
/// BranchingSet (ρ_iᵀx over the box's x-box), so that no feasible point is ever cut.
/// With clampNonNegative (γ-initialisation, §5: g ≥ 0 is implied on the domain) every non-convex
/// term's L_i becomes max(L_i, 0) afterwards.
///
/// Returns false when some interval is empty — the node is proven empty — and then leaves the box
/// unchanged. Only L and U of terms outside B change; B's own bounds are read, never tightened.
/// Non-B bounds may be infinite (±inf: "no bound yet", as in γ-initialisation); B's bounds must be
/// finite. An infinite x-box is allowed; a term with a nonzero remainder is then not tightened.
/// Throws cv::Exception naming the argument: sizes of box.L, box.U, box.xlo, box.xhi that do not
/// match the set, NaN entries, non-finite bounds of a branching term.
bool propagateBounds(const BranchingSet& set, NodeBox& box, bool clampNonNegative = false);

/// The term of B with the largest relative width (U_b − L_b)/U_b (absolute widths depend on each
/// camera's arbitrary scale, §4); the first such in pivot order on ties; −1 when B is empty.
/// Throws cv::Exception naming the argument for wrong box sizes or a B bound with U_b ≤ 0, U_b < L_b
/// or a non-finite one.
int chooseSplit(const BranchingSet& set, const NodeBox& box);

/// The split point of [L, U]: the relaxation's value clamped to [L + α(U − L), U − α(U − L)] (§4;
/// α = 0.5 is bisection, measured never worse than the original toolbox's 0.2). The paper's
/// Algorithm 2 writes V_j = L_j + α(U_j − L_j), a typo: that ignores the relaxation's value.
/// Throws cv::Exception naming the argument: non-finite L, U or value, L ≥ U, α ∉ (0, 0.5].
double splitPoint(double L, double U, double value, double alpha = 0.5);

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
