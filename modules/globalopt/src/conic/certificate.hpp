// Lower bounds and infeasibility proofs that hold in floating point (DESIGN.md §3).
//
// For any dual point (y, z) with z ∈ K* and any feasible x:
//     cᵀx = rᵀx − bᵀy − hᵀz + zᵀs ≥ −bᵀy − hᵀz + Σ_j min_{lo_j ≤ x_j ≤ hi_j} r_j x_j,
// r = c + Aᵀy + Gᵀz (weak duality, charged for the dual residual r through the variable bounds).
// Dropping c gives Farkas with bounds: if the right-hand side with r = Aᵀy + Gᵀz is > 0 no
// feasible x exists in the box. Every sum is computed with its rounding-error bound (γ_k = k·u
// style, Higham §3) subtracted, and z is first moved into K* by the least change that is
// provably enough in floating point, so the results are certificates, not estimates.
#pragma once

#include "problem.hpp"

namespace cv {
namespace globalopt {
namespace conic {

struct VariableBounds {
    Vector lo, hi;  ///< size n, ±inf where unbounded
    /// The singleton orthant rows g·x_j ≤ h behind a lower (g < 0) / upper (g > 0) bound, or −1;
    /// with q = h/g and |g|. Their dual may absorb a dual residual of the wrong sign on the
    /// other, unbounded side: lowering z_row by δ changes r_j by |g|δ and the objective by
    /// exactly compensating amounts, so the column contributes r_j·q (DESIGN.md §3's correction
    /// without the missing bound).
    std::vector<int> loRow, hiRow;
    Vector loQ, hiQ, loG, hiG;
    /// Scratch of collectBounds: per row, its entries and the column and value of the last one.
    struct RowCount {
        int count = 0, col = -1;
        double val = 0;
    };
    std::vector<RowCount> rows;
};

/// Merges Problem::xlo/xhi with the bounds implied by singleton rows of the orthant part of G and
/// of A (box rows), each widened by its rounding error.
VariableBounds collectBounds(const Problem& p);
/// The same into bnd, reusing its buffers.
void collectBounds(const Problem& p, VariableBounds& bnd);

/// z ← the nearest point of K* in the sense above (orthant: max(z, 0); SOC: raise z₀; rotated:
/// raise the smaller of u, v), with a margin covering the rounding of the cone test.
void repairDual(const Cones& cones, Vector& z);

/// The certified bound above for (y, z) (z is repaired on a copy in zWork). With
/// withObjective = false it is the Farkas quantity: > 0 proves infeasibility on the box.
/// −inf if y or z is not finite or a needed bound is infinite.
double weakDualityBound(const Problem& p, const VariableBounds& bounds, const Vector& y, const Vector& z,
                        bool withObjective, Vector& zWork);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
