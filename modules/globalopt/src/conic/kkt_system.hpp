// The Newton system of the interior-point method (DESIGN.md §7):
//
//     K = [ δI   Aᵀ    Gᵀ      ]      unknowns (Δx, Δy, Δz),
//         [ A   −δI    0       ]      W² the NT scaling (block diagonal: a scalar per orthant row,
//         [ G    0   −W² − δI  ]      a dense block per second-order cone).
//
// Quasi-definite, so it has an LDLᵀ factor for any symmetric permutation. The permutation
// (kkt_order.hpp) eliminates each term's own variables and cone rows before the unknowns they
// share, which makes the factorisation the per-term-blocks-plus-Schur-complement of the arrow
// structure, with cost linear in the number of terms; a pattern without that structure gets a
// minimum-degree order. Pattern, order and symbolic factorisation are computed once; each
// iteration only writes the W² entries and refactors. Solves are refined against K without δ (iterative refinement).
#pragma once

#include "cones.hpp"
#include "block_ldl.hpp"
#include "kkt_order.hpp"
#include "problem.hpp"

#include <vector>

namespace cv {
namespace globalopt {
namespace conic {

class KktSystem {
public:
    /// A (p×n) and G (m×n) are the internal matrices (rotated cones already mapped); they must
    /// outlive this object and keep their pattern.
    void setup(const SparseMatrix& A, const SparseMatrix& G, const ConeSet& cones, double staticReg);

    /// Writes the values of A and G (after their numbers changed, pattern unchanged).
    void refreshData();
    /// Writes the W² blocks of the current scaling and refactors. Returns false on breakdown.
    bool factor(const ConeSet& cones, double regEps, double regDelta);
    /// Same with W = I (for the initial point).
    bool factorIdentity(double regEps, double regDelta);

    /// Sets the current factor aside (with its δ); the next factor() or factorIdentity() computes
    /// a new one. restoreFactor(cones or identity) brings it back, writing K̃'s values for its δ again
    /// (the scaling must be the one it was factored with): afterwards everything is as right after
    /// that factorisation, without redoing it.
    void saveFactor();
    void restoreFactor(const ConeSet& cones);
    void restoreFactorIdentity();

    /// How far iterative refinement goes: until the residual's ∞-norm is ≤ a + r·‖rhs‖∞ (or a step
    /// gains less than 5×, or refineSteps are spent).
    ///   Tight:     a = 1e-10, r = 1e-11 (100× Clarabel's default) — for the certified bound's
    ///              dual correction, where the residual left is charged to the bound.
    ///   Direction: a = 1e-9, r = 1e-10 — for Newton directions, which need only be accurate enough
    ///              for the step they give (the iteration's own residuals, not the KKT solve's, decide
    ///              termination). On 360 node relaxations of the bench's shapes (all classes, three
    ///              norms, parents and children) Tight and Direction take the same iterations (4782,
    ///              4785). 100× looser again (1e-7, 1e-8) saved more solves there but lost the
    ///              dual-infeasibility certificate on 3 of the 200 random problems of the tests.
    enum class Accuracy { Tight, Direction };

    /// Solves K (x; y; z) = (rx; ry; rz) with iterative refinement against K without δ.
    /// rhs and sol are of length n + p + m: (x, y, z) stacked. Returns the final residual ∞-norm;
    /// refineSteps < 0 skips the residual (and refinement) altogether and returns 0.
    double solve(const double* rhs, double* sol, int refineSteps, Accuracy accuracy);
    /// solve() on two right-hand sides with one pass over the factor for the first solve (the
    /// refinement, if any, then runs for each on its own). Each result is exactly what solve() gives;
    /// returns the first one's residual, the second's in *residual2. With refineSecond false, the
    /// second system is left as the factor solves it (no residual: *residual2 = 0), as solve() with
    /// refineSteps < 0 leaves it.
    double solve2(const double* rhs, double* sol, const double* rhs2, double* sol2, int refineSteps,
                  Accuracy accuracy, double* residual2, bool refineSecond = true);
    /// Whether the last solve() or solve2() met its target without a correction step (false if it
    /// skipped the residual; for solve2, of the systems it refines).
    bool lastSolveWasAccurate() const { return lastAccurate_; }

    /// Changes the static regularisation δ (written at the next factor()).
    void setStaticReg(double delta);
    double staticReg() const { return delta_; }

    int dimension() const { return dim_; }
    /// Numeric factorisations and triangular solves since setup (for the solve statistics).
    long factorizations() const { return numFactor_; }
    long triangularSolves() const { return numSolve_; }
    int factorNonzeros() const { return ldl_.nonzerosL(); }
    int denseBlockSize() const { return ldl_.trailing(); }  ///< size of the dense trailing block (0: none)

private:
    void writeStaticReg();                                  // δ into the x and y diagonals
    void writeScaling(const ConeSet& cones);                // K̃'s values at that scaling (and δ)
    void writeIdentity();                                   // K̃'s values with W = I
    void multiplyTrue(const double* v, double* out) const;  // out ← K v without δ (permuted order)
    void multiplyTrue2(const double* v, const double* w, double* out, double* outW) const;  // both at once
    template <int C>
    void multiplyTrueN(const double* const* v, double* const* out) const;
    /// After work ← K̃⁻¹b (b, work permuted): the residual check and refinement, then sol ← work
    /// unpermuted. rhs is b in the original order (for its norm).
    double refineAndUnpermute(const double* rhs, const double* b, std::vector<double>& work, double* sol,
                              int refineSteps, Accuracy accuracy);
    // The pieces of the refinement (shared by refineAndUnpermute and solve2).
    double refineTarget(const double* rhs, Accuracy accuracy) const;
    double finishResidual(const double* b, double* r) const;
    double correctionStep(const double* b, const std::vector<double>& work, const std::vector<double>& res,
                          std::vector<double>& corr, std::vector<double>& res2);
    static bool acceptStep(double newNorm, double& resNorm, double target, std::vector<double>& work,
                           std::vector<double>& corr, std::vector<double>& res, std::vector<double>& res2);

    const SparseMatrix* A_ = nullptr;
    const SparseMatrix* G_ = nullptr;
    const ConeSet* cones_ = nullptr;
    int n_ = 0, p_ = 0, m_ = 0, dim_ = 0;
    double delta_ = 0, factoredDelta_ = 0;  // δ to use, δ in the current factor
    double savedDelta_ = 0;                 // δ of the factor set aside by saveFactor()
    long numFactor_ = 0, numSolve_ = 0;
    bool lastAccurate_ = false;

    std::vector<int> perm_;      // perm_[old] = new
    // Scratch of setup() (kept, so that a reused KktSystem does not allocate it).
    Graph pat_;
    std::vector<int> next_, local_;
    std::vector<char> shared_;
    OrderScratch orderScratch_;
    std::vector<int> Kp_, Ki_;   // permuted upper triangle, CSC
    std::vector<double> Kx_;
    std::vector<int> sign_;      // expected pivot signs, permuted
    std::vector<int> posA_, posG_;                   // entry of each A / G nonzero in Kx_
    std::vector<int> posDiagX_, posDiagY_, posOrth_; // diagonal entries
    std::vector<int> posSoc_;  // upper-triangle entries of the SOC blocks, cone after cone (row by row)
    BlockLdl ldl_;
    std::vector<double> rhsPerm_, work_, res_, res2_, corr_;  // permuted order
    std::vector<double> rhsPermB_, workB_, resB_, res2B_, corrB_;  // the second system of solve2
};

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
