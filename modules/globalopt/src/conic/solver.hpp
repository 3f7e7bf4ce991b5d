// Primal–dual interior-point solver for Problem (DESIGN.md §7): homogeneous self-dual
// embedding, Nesterov–Todd scaling, Mehrotra predictor–corrector, sparse quasi-definite
// LDLᵀ whose ordering and symbolic factorisation are computed once per problem shape.
#pragma once

#include "problem.hpp"

#include <limits>
#include <memory>
#include <string>

namespace cv {
namespace globalopt {
namespace conic {

enum class Status {
    UNSOLVED = 0,         ///< solve() not called yet
    OPTIMAL,              ///< x, y, z satisfy the tolerances; lowerBound is certified
    PRIMAL_INFEASIBLE,    ///< (y, z) is a Farkas certificate: bᵀy + hᵀz < 0, Aᵀy + Gᵀz ≈ 0, z ∈ K*
    DUAL_INFEASIBLE,      ///< x is an unbounded ray: cᵀx < 0, Ax ≈ 0, Gx + s ≈ 0, s ∈ K
    MAX_ITERATIONS,       ///< iteration limit; the iterate and lowerBound are still reported
    TIME_LIMIT,           ///< time limit; as above
    NUMERICAL_ERROR,      ///< the Newton system or the line search broke down; lowerBound still valid
    EARLY_EXIT,           ///< the certified lower bound passed Settings::earlyExitBound
};
const char* statusName(Status s);

/// Solver settings. Every default is what the tests and benchmarks run with.
struct Settings {
    int maxIterations = 100;     ///< Newton steps
    double timeLimit = 0;        ///< seconds, 0 = none
    double feasTol = 1e-8;       ///< ‖primal/dual residual‖∞ relative to 1 + ‖data‖∞
    /// The gap test of the termination, Clarabel's: |pcost − dcost| ≤ gapAbsTol or
    /// ≤ gapRelTol·max(1, min(|pcost|, |dcost|)), objectives in the caller's units.
    double gapAbsTol = 1e-8;
    double gapRelTol = 1e-8;
    double infTol = 1e-8;        ///< tolerance of the infeasibility certificates
    double staticReg = 1e-8;     ///< static regularisation of the KKT diagonal
    double dynamicRegEps = 1e-13;///< pivots smaller than this are replaced …
    double dynamicRegDelta = 2e-7;///< … by ±this
    int refineSteps = 6;         ///< iterative refinement steps per KKT solve (max)
    double stepFraction = 0.99;  ///< fraction of the distance to the cone boundary
    bool warmStart = false;      ///< start from the previous solution (same Solver) if there is one
    /// Ruiz-equilibrate rows and columns (and scale the cost) before the solve. The residual and gap
    /// tolerances then apply to the equilibrated problem; objectives and solutions are reported in the
    /// caller's units, and the certified bound is always computed on the caller's problem.
    bool equilibrate = true;
    /// Early exit for branch and bound: stop (EARLY_EXIT) as soon as the certified lower bound
    /// exceeds this value. +inf disables it.
    double earlyExitBound = std::numeric_limits<double>::infinity();
    int verbose = 0;             ///< 1: one line per iteration to stdout; 2: also factorisations and steps
    /// Measure the phases of the iterations (Info::timeKkt, Info::timeScaling; 0 when off). Off by
    /// default, as Ipopt's timing_statistics is: the phase clock is read six times an iteration,
    /// which measured 4–5 % of a two-view triangulation's solve (and under 0.5 % from ten views
    /// on). Info's other times are always measured.
    bool timePhases = false;

    /// False, with the reason in *why, if a setting is out of range (negative tolerance, …).
    bool isValid(std::string* why = nullptr) const;
};

/// What a solve did. Objectives are of the original (unscaled) problem.
struct Info {
    Status status = Status::UNSOLVED;
    int iterations = 0;
    double primalObjective = 0;  ///< cᵀx/τ
    double dualObjective = 0;    ///< −(bᵀy + hᵀz)/τ
    double primalResidual = 0;   ///< max(‖Ax−b‖∞/(1+‖b‖∞), ‖Gx+s−h‖∞/(1+‖h‖∞)), equilibrated problem
    double dualResidual = 0;     ///< ‖c + Aᵀy + Gᵀz‖∞/(1+‖c‖∞), equilibrated problem
    double gap = 0;              ///< sᵀz/τ²
    /// Certified lower bound on the optimal value, valid in floating point whatever the status
    /// (weak duality with the dual residual charged against the variable bounds, DESIGN.md §3);
    /// −inf when a variable with a non-zero reduced cost has no bound; +inf when primal
    /// infeasibility is certified.
    double lowerBound = -std::numeric_limits<double>::infinity();
    bool infeasibilityCertified = false;  ///< the Farkas certificate was checked, with bounds
    double timeSetup = 0;        ///< s: data checks, ordering, symbolic factorisation, workspaces
    double timeInit = 0;         ///< s: initial point
    double timeKkt = 0;          ///< s: KKT assembly, numeric factorisation and solves (Settings::timePhases)
    double timeScaling = 0;      ///< s: NT scaling and step lengths (Settings::timePhases)
    double timeTotal = 0;        ///< s: solve(), setup excluded
    int kktDimension = 0;
    int regularisationBumps = 0; ///< factorisations redone with a larger static regularisation
    int factorizations = 0;      ///< numeric KKT factorisations in this solve
    int triangularSolves = 0;    ///< KKT triangular solves in this solve (refinement included)
    int coldRestarts = 0;        ///< warm-started solves that failed and were redone from the cold start
    int factorNonzeros = 0;      ///< nnz(L)

    std::string brief() const;   ///< one line for logs
};

/// The iterate of the original problem (divided by τ at the end of a successful solve; the raw
/// certificate direction for PRIMAL_INFEASIBLE / DUAL_INFEASIBLE).
struct Solution {
    Vector x, y, z, s;
};

class Solver {
public:
    /// Validates the problem (throws cv::Exception on bad input) and does all shape-dependent
    /// work: cone bookkeeping, KKT pattern, fill-reducing ordering, symbolic factorisation. The
    /// buffers of the last Solver destroyed on this thread are reused (every value is set anew), so
    /// that a run of Solvers of one shape — the nodes of a branch and bound, a batch of points —
    /// allocates next to nothing and works in memory that is still in cache.
    explicit Solver(const Problem& problem, const Settings& settings = Settings());
    ~Solver();
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;

    /// New numbers, same shape: O(nnz) each, no re-analysis.
    void updateC(const Vector& c);
    void updateB(const Vector& b);
    void updateH(const Vector& h);
    /// New values of G with exactly the same sparsity pattern (values in G's storage order).
    void updateGValues(const Vector& values);
    void updateBounds(const Vector& xlo, const Vector& xhi);
    void setSettings(const Settings& settings);

    Status solve();

    const Problem& problem() const;
    const Settings& settings() const;
    const Solution& solution() const;
    const Info& info() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    /// The slot of this thread's kept Impl (the last Solver destroyed on the thread, for its
    /// buffers; see ~Solver), or null once the thread's slot is gone (a Solver destroyed during the
    /// thread's exit, or a static one at program exit, just frees its own).
    static std::unique_ptr<Impl>* spareImpl();
};

/// Convenience: one solve.
Status solve(const Problem& problem, Solution& solution, Info& info, const Settings& settings = Settings());

/// Certified lower bound of weak duality for dual point (y, z) (DESIGN.md §3): z is first moved into
/// K* if it is not, then  LB = −bᵀy − hᵀz + Σ_j min(r_j·lo_j, r_j·hi_j),  r = c + Aᵀy + Gᵀz, with the
/// rounding error of every sum charged against the bound. lo/hi merge Problem::xlo/xhi and the box
/// rows of G. Returns −inf if some r_j ≠ 0 has no bound on the side that matters.
double certifiedLowerBound(const Problem& problem, const Vector& y, const Vector& z);

/// True if (y, z) proves the problem infeasible on the box lo ≤ x ≤ hi (Farkas, with bounds):
/// z ∈ K* (after the same repair) and bᵀy + hᵀz + Σ_j max(−r_j lo_j, −r_j hi_j) < 0, r = Aᵀy + Gᵀz.
bool checkInfeasibilityCertificate(const Problem& problem, const Vector& y, const Vector& z);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
