// Sparse LDLᵀ factorisation of a symmetric quasi-definite matrix, without pivoting (the
// up-looking algorithm of QDLDL / Davis's LDL). The elimination tree and the pattern of L are
// computed once per matrix pattern (analyse); factor() then only recomputes the numbers and
// allocates nothing. Pivots of the wrong sign or too small are replaced by ±delta (dynamic
// regularisation); the caller refines against the true matrix.
#pragma once

#include <vector>

namespace cv {
namespace globalopt {
namespace conic {

class SparseLdl {
public:
    /// Pattern of the upper triangle (diagonal included) in CSC: column j holds rows ≤ j
    /// (colStart has n + 1 entries; both are copied).
    void analyse(int n, const int* colStart, const int* rowIndex);

    /// Work of one factorisation and two solves (multiply-adds), and nnz(L), for the matrix with
    /// the symmetric pattern start/index (CSC, both triangles) permuted by perm (perm[old] = new),
    /// without forming the permuted pattern or allocating the factor: to compare orderings.
    static double factorCost(int n, const std::vector<int>& start, const std::vector<int>& index,
                             const std::vector<int>& perm, long* nonzeros = nullptr);

    /// Numeric factorisation of the values Kx (same pattern). sign[k] = ±1 is the expected sign
    /// of pivot k. Returns the number of pivots replaced by dynamic regularisation.
    int factor(const double* Kx, const int* sign, double eps, double delta);

    /// Sets the current factor aside (the next factor() computes a new one) / brings it back in
    /// place of the current one. Exchanges storage, copies nothing once the spare is allocated.
    void saveFactor();
    void restoreFactor();

    /// x ← K⁻¹ x (in place), with the factor of the last factor().
    void solve(double* x) const;
    /// The two stages of solve(): x ← D⁻¹L⁻¹x (one pass), x ← L⁻ᵀx.
    void forwardSolve(double* x) const;
    void backwardSolve(double* x) const;
    /// The same stages on two right-hand sides at once (one pass over the factor; each vector gets
    /// exactly the operations the one-vector stage would make).
    void forwardSolve2(double* x, double* y) const;
    void backwardSolve2(double* x, double* y) const;

    /// The factor, column-compressed (strictly lower part; unit diagonal implied), and D⁻¹.
    const std::vector<int>& colStart() const { return Lp_; }
    const std::vector<int>& rowIndex() const { return Li_; }
    const std::vector<double>& values() const { return Lx_; }
    const std::vector<double>& inverseDiagonal() const { return Dinv_; }
    /// Parent of each column in the elimination tree (−1: a root).
    const std::vector<int>& etree() const { return etree_; }

    int size() const { return n_; }
    int nonzerosL() const { return static_cast<int>(Li_.size()); }

private:
    int n_ = 0;
    std::vector<int> Kp_, Ki_;        // pattern of the input
    std::vector<int> etree_, Lp_, Li_;
    std::vector<double> Lx_, Dinv_;  // D itself is not kept: the solves only divide by it
    std::vector<double> savedLx_, savedDinv_;  // the factor set aside by saveFactor()
    // One step of the recorded elimination schedule: L(k, col) goes to Lx_[pos], the entries
    // Lx_[start, pos) of column col (rows < k) updating y before.
    struct Step {
        int col, start, pos;
    };
    std::vector<int> schedStart_;  // row k replays steps [schedStart_[k], schedStart_[k + 1])
    std::vector<Step> sched_;
    std::vector<int> scratch_;  // analyse()'s (kept, so that a reused object does not allocate it)
    std::vector<double> yVals_;                                    // workspace of factor()
};

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
