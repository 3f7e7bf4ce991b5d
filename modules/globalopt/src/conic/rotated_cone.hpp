// Rotated second-order cones, 2·u·v ≥ ‖w‖² with u, v ≥ 0, are second-order cones after the fixed
// orthogonal, symmetric map (u, v, w) ↦ ((u + v)/√2, (u − v)/√2, w): (u+v)²/2 − (u−v)²/2 = 2uv.
// The solver maps the rows of G and h of every rotated block once, solves with plain
// second-order cones, and maps s and z back (the map is its own inverse and its own transpose,
// so the dual variables transform the same way).
#pragma once

#include "problem.hpp"

namespace cv {
namespace globalopt {
namespace conic {

/// First row of each rotated block.
std::vector<int> rotatedBlockStarts(const Cones& cones);

/// v ← M v on the rows of every rotated block (M = M⁻¹ = Mᵀ).
void mapRotatedRows(const std::vector<int>& starts, double* v);

/// out ← M G. The pattern of out depends only on the pattern of G (rows u and v of a block
/// share the union of their patterns, zeros kept), so a later call with new values of G
/// yields the same pattern. out's storage is reused; role is scratch.
void mapRotatedMatrix(const SparseMatrix& G, const std::vector<int>& starts, SparseMatrix& out,
                      std::vector<char>& role);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
