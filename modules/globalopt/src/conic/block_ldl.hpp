// LDLᵀ of a quasi-definite matrix whose trailing s×s block couples to everything before it — the
// arrow structure of our node relaxations, where every term talks to the same few unknowns:
//
//     K = [K₁₁ K₁₂; K₂₁ K₂₂] = [L₁₁ 0; L₂₁ L₂₂] [D₁ 0; 0 D₂] [L₁₁ᵀ L₂₁ᵀ; 0 L₂₂ᵀ].
//
// K₁₁ (per-term blocks) is factored by the sparse up-looking LDLᵀ; W = L₁₁⁻¹K₁₂ (so L₂₁ = WᵀD₁⁻¹)
// is kept as dense rows of length s, and the Schur complement S = K₂₂ − WᵀD₁⁻¹W is a small dense
// update and a dense LDLᵀ. The flops are those of the sparse factor, but the part that dominates —
// every term updating the shared block — runs on contiguous rows instead of scattered indices.
// Row i of W can only be nonzero if i is a row of K₁₂ or an elimination-tree ancestor of one (the
// forward solve only propagates along the tree), so only those rows are stored and visited: a
// term's variables that do not touch the shared block cost nothing there.
// Low-rank coupling: in the arrow shapes with many shared unknowns (resection: 11) a term's rows of
// K₁₂ are multiples of a few rows — every cone row of a term sees the shared unknowns only through
// its denominator and its two residuals, so ≤ 3 distinct directions against 11 columns. Per
// component c of K₁₁ (one term), K₁₂ = M_c B_c with B_c the r basis rows; then W = V_c B_c with
// V_c = L₁₁⁻¹M_c only r wide, the term's update of S is B_cᵀ(V_cᵀD₁⁻¹V_c)B_c, and the solves go
// through B_c. setCoupling() finds the bases (rows proportional to within 1e-13 share one; the
// factor is then of K₁₂ to that rounding, the caller's refinement against the true K covers it) and
// keeps the full W where that costs less.
// With s = 0 it is just the sparse factorisation.
#pragma once

#include "ldl.hpp"

#include <Eigen/Core>

#include <vector>

namespace cv {
namespace globalopt {
namespace conic {

class BlockLdl {
public:
    /// Pattern of the upper triangle of the whole (permuted) matrix in CSC, and the size s of the
    /// trailing dense block.
    void analyse(int n, const std::vector<int>& colStart, const std::vector<int>& rowIndex, int trailing);
    /// Takes the values of K₁₂ from Kx (the pattern's storage order) into a dense copy, which
    /// factor() uses instead of Kx's: call it whenever they change (K₁₂ holds data, not scaling).
    void setCoupling(const std::vector<double>& Kx);
    /// Kx: values in the pattern's storage order (K₁₂'s are those of the last setCoupling());
    /// sign[k] = expected sign of pivot k.
    int factor(const std::vector<double>& Kx, const std::vector<int>& sign, double eps, double delta);
    /// Sets the current factor aside / brings it back (SparseLdl::saveFactor, with the dense part).
    void saveFactor();
    void restoreFactor();
    void solve(double* x) const;
    /// x ← K⁻¹x and y ← K⁻¹y in one pass over the factor (each exactly as solve() would do it).
    void solve2(double* x, double* y) const;

    int size() const { return n_; }
    int trailing() const { return s_; }
    int nonzerosL() const;
    /// Whether the last setCoupling() chose the low-rank coupling (see the top).
    bool lowRankCoupling() const { return lowRank_; }

private:
    // The loops over the stored rows of W, with the row length fixed at compile time for the shapes
    // that matter (S = 0: runtime length s).
    /// W ← L₁₁⁻¹K₁₂ row by row (each row pulls from the earlier rows it depends on) and
    /// S −= WᵀD₁⁻¹W four finished rows at a time, while they are still in cache.
    template <int S>
    void rowsAndSchur();
    /// rowsAndSchur or its low-rank form, for the coupling and the size at hand.
    void rowsAndSchurAnySize();
    /// out ← start − Σ_k L(r, k)·row k of `rows` (width N, 0: runtime `width`) over the stored rows k
    /// that stored row q pulls from: the recurrence of W = L₁₁⁻¹K₁₂ and of V = L₁₁⁻¹M.
    template <int N>
    void recurrenceRow(int q, const double* start, const double* rows, int width, double* out) const;
    /// The coupling part of solve() on C vectors at once (solve: 1, solve2: 2).
    template <int S, int C>
    void solveCoupling(double* const* v) const;
    template <int C>
    void solveCouplingAnySize(double* const* v) const;
    /// The frame of both coupling solves: body(x₂) on a local copy of the C vectors' x₂, copied back.
    template <int S, int C, class Body>
    void withShared(double* const* v, Body&& body) const;
    /// The dense part of both coupling solves: x₂ ← S⁻¹x₂ with S's factor, on C vectors.
    template <int S, int C>
    void solveSchur(double* const* x2) const;
    /// The low-rank forms of rowsAndSchur and solveCoupling (rank R; 0: runtime rank_).
    template <int S, int R>
    void lowRankRowsAndSchur();
    template <int S, int R, int C>
    void lowRankSolveCoupling(double* const* v) const;
    /// Finds each component's basis rows of K₁₂ (K12_ filled); false if the low rank does not pay.
    bool findLowRank();

    int n_ = 0, s_ = 0, n1_ = 0;
    SparseLdl sparse_;
    std::vector<int> row22_, col22_, idx22_;      // K₂₂ upper entries
    std::vector<int> rows_;                       // the rows of W that are stored, ascending
    std::vector<int> pullStart_, pullRow_, pullIdx_;  // per stored row r: the stored rows k < r with
                                                      // L(r, k) ≠ 0, ascending, and the Lx index of L(r, k)
    int k12First_ = 0;                            // Kx index of the first entry of the last s columns
    std::vector<int> k12Pos_;                     // per entry from there on: its index in K12_, −1 if in K₂₂
    using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMatrix W_;                                 // the stored rows of W, |rows_|×s
    RowMatrix K12_;                               // K₁₂ at the stored rows, dense (zeros included)
    std::vector<double> dinvRows_;                // D₁⁻¹ at the stored rows
    Eigen::MatrixXd S_;                           // Schur complement (lower part), then its unit-lower factor
    Eigen::VectorXd D2inv_;
    std::vector<double> denseScratch_;            // factor()'s D₂ and one row of L₂₂D₂ (2·s)
    RowMatrix savedW_;                            // the dense part of the factor set aside by saveFactor()
    std::vector<double> savedDinvRows_;
    Eigen::MatrixXd savedS_;
    Eigen::VectorXd savedD2inv_;
    mutable std::vector<double> t2_;  // x₂ of the runtime-size coupling solves, C ≤ 2 vectors (2·s)
    // Low-rank coupling (see the top): the components' ranges in rows_ (contiguous; empty if the
    // order does not keep them so), the blocks' (runs of components sharing one basis), the common
    // rank r (a block with fewer basis rows pads with zero rows), M (|rows_|×r), the bases (block b
    // at rows b·r … b·r + r − 1), V = L₁₁⁻¹M.
    bool lowRank_ = false;
    int rank_ = 0;
    std::vector<int> compStart_, blockStart_;
    RowMatrix M_, B_, V_, savedV_;
    mutable std::vector<double> u_;  // r·C scratch of lowRankSolveCoupling<_, 0, C>
    // Scratch of analyse() and findLowRank(), kept so that a reused object does not allocate it.
    std::vector<int> stored_, root_, next_, pivot_, blockRank_;
    std::vector<char> done_;
    std::vector<double> basis_, coef_, bases_;
};

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
