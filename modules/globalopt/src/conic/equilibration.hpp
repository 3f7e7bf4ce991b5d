// Ruiz equilibration of the internal problem (Ruiz 2001; as Clarabel and OSQP do): diagonal
// scalings D (columns), E_A, E_G (rows) and a cost scale σ such that E [A; G] D has rows and
// columns of ∞-norm near 1. The IPM then solves
//     min σ cᵀD x̃  s.t.  E_A A D x̃ = E_A b,  E_G G D x̃ + s̃ = E_G h,  s̃ ∈ K,
// whose central path is better conditioned (Clarabel: 20–30 % more iterations without it on our
// node relaxations). E_G is constant on each second-order cone so that s̃ = E_G s stays in K.
// Solutions map back by x = D x̃, s = s̃ / E_G, y = E_A ỹ / σ, z = E_G z̃ / σ.
#pragma once

#include "cones.hpp"
#include "problem.hpp"

#include <utility>
#include <vector>

namespace cv {
namespace globalopt {
namespace conic {

struct Equilibration {
    Vector D, EA, EG;  ///< column and row scalings (all 1: none)
    double sigma = 1;  ///< cost scaling
    Vector work;       ///< scratch of compute (kept for a reused object)
    /// Scratch of compute: the runs of A's and of G's columns with one row pattern.
    std::vector<std::pair<int, int>> runsA, runsG;

    /// Computes the scalings from A, G (internal, second-order cones only) and c, in `iterations`
    /// Ruiz sweeps, each factor clamped to [1e-2, 1e2] (1e±4, as Clarabel, broke a random problem
    /// whose rows differ by 1e4 in norm); iterations = 0 gives the identity.
    void compute(const SparseMatrix& A, const SparseMatrix& G, const Vector& c, const ConeSet& cones,
                 int iterations);
    /// M ← diag(rowScale) M diag(D), in place (values only).
    void scaleMatrix(SparseMatrix& M, const Vector& rowScale) const;
};

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
