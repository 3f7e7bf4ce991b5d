// The solver's state, shared by the files that implement it: solver.cpp (the main loop),
// solver_setup.cpp (shape analysis, data updates, the public accessors), solver_newton.cpp (the
// Newton system and step), solver_iterates.cpp (initial/warm points, residuals, the final report
// and its certified bounds). Not a public header.
#pragma once

#include "certificate.hpp"
#include "cones.hpp"
#include "equilibration.hpp"
#include "float_bits.hpp"
#include "kkt_system.hpp"
#include "rotated_cone.hpp"
#include "solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace cv {
namespace globalopt {
namespace conic {

namespace detail {

using Clock = std::chrono::steady_clock;
inline double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

/// The phase clock of the main loop: the time-stamp counter where there is one (a few ns to read,
/// against ~25 ns for steady_clock on the VMs we run on, where six reads per iteration were ~2 % of
/// a two-view triangulation's solve); solve() converts ticks to seconds with the rate steady_clock
/// measures over the whole solve. Elsewhere steady_clock's own count. Read only with
/// Settings::timePhases: even the counter's six reads were 4–5 % of that solve.
inline std::uint64_t phaseTicks() {
#if defined(__x86_64__) || defined(__i386__)
    return __rdtsc();
#else
    return static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
#endif
}

constexpr double kInf = std::numeric_limits<double>::infinity();

/// out += M v
inline void addMv(const SparseMatrix& M, const double* v, double* out) {
    for (int j = 0; j < M.outerSize(); ++j) {
        const double vj = v[j];
        if (vj == 0)
            continue;
        for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k)
            out[M.innerIndexPtr()[k]] += M.valuePtr()[k] * vj;
    }
}

/// out += Mᵀ v
inline void addMtv(const SparseMatrix& M, const double* v, double* out) {
    for (int j = 0; j < M.outerSize(); ++j) {
        double acc = 0;
        for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k)
            acc += M.valuePtr()[k] * v[M.innerIndexPtr()[k]];
        out[j] += acc;
    }
}

/// outT[c] += Σ M(:, c)·v over the N columns c of cols, each sum one chain in the column's order
/// (as a column-by-column loop makes it), the N chains in step while they all go on.
template <int N>
inline void addColumnSums(const SparseMatrix& M, const int* cols, const double* v, double* outT) {
    const int* colStart = M.outerIndexPtr();
    const int* row[N];
    const double* val[N];
    int len[N];
    double acc[N];
    int common = std::numeric_limits<int>::max();
    for (int u = 0; u < N; ++u) {
        row[u] = M.innerIndexPtr() + colStart[cols[u]];
        val[u] = M.valuePtr() + colStart[cols[u]];
        len[u] = colStart[cols[u] + 1] - colStart[cols[u]];
        common = std::min(common, len[u]);
        acc[u] = 0;
    }
    for (int k = 0; k < common; ++k)
        for (int u = 0; u < N; ++u) acc[u] = std::fma(val[u][k], v[row[u][k]], acc[u]);
    for (int u = 0; u < N; ++u) {
        for (int k = common; k < len[u]; ++k) acc[u] = std::fma(val[u][k], v[row[u][k]], acc[u]);
        outT[cols[u]] += acc[u];
    }
}

/// outT += Mᵀ v and out += M x in one pass over M (the same sums, in the same order, as addMtv and
/// addMv would make). A long column's sum (a shared unknown's: an entry per term) is one chain of
/// dependent additions, which would run at the adder's latency; so the long columns get their
/// scatter into out in the column order, as the others, and their sums afterwards four columns at
/// a time, each its own chain in its own order (the same numbers; the chains overlap). v must not
/// alias out.
inline void addMtvAndMx(const SparseMatrix& M, const double* v, double* outT, const double* x, double* out) {
    constexpr int kLong = 64;
    const int* colStart = M.outerIndexPtr();
    const int* row = M.innerIndexPtr();
    const double* val = M.valuePtr();
    int pending[4], numPending = 0;
    auto sums = [&]() {
        switch (numPending) {
        case 4: addColumnSums<4>(M, pending, v, outT); break;
        case 3: addColumnSums<3>(M, pending, v, outT); break;
        case 2: addColumnSums<2>(M, pending, v, outT); break;
        case 1: addColumnSums<1>(M, pending, v, outT); break;
        default: break;
        }
        numPending = 0;
    };
    for (int j = 0; j < M.outerSize(); ++j) {
        const double xj = x[j];
        if (colStart[j + 1] - colStart[j] > kLong) {
            if (xj != 0)
                for (int k = colStart[j]; k < colStart[j + 1]; ++k) out[row[k]] = std::fma(val[k], xj, out[row[k]]);
            pending[numPending++] = j;
            if (numPending == 4) sums();
            continue;
        }
        double acc = 0;
        if (xj == 0) {
            for (int k = colStart[j]; k < colStart[j + 1]; ++k) acc = std::fma(val[k], v[row[k]], acc);
        } else {
            for (int k = colStart[j]; k < colStart[j + 1]; ++k) {
                acc = std::fma(val[k], v[row[k]], acc);
                out[row[k]] = std::fma(val[k], xj, out[row[k]]);
            }
        }
        outT[j] += acc;
    }
    sums();
}

/// out ← v + a·u; false if an entry of out is not finite (one pass for the two). Written as the
/// Eigen expression v + a·u it replaces, so that the compiler contracts it (or not) alike: with
/// -march=native, into the same fused multiply-adds.
inline bool axpyFinite(const double* v, double a, const double* u, double* out, int len) {
    std::uint64_t bad = 0;
    for (int i = 0; i < len; ++i) {
        out[i] = v[i] + a * u[i];
        bad |= nonFiniteBit(out[i]);
    }
    return !anyNonFinite(bad);
}

template <typename Derived>
double infNorm(const Eigen::MatrixBase<Derived>& v) {  // expression in, no temporary
    return v.size() ? v.template lpNorm<Eigen::Infinity>() : 0.0;
}

/// The gap test of termination (Clarabel's; Settings::gapAbsTol): |a − b| within gapAbsTol, or
/// within gapRelTol of max(1, min(|a|, |b|)).
inline bool gapWithinTolerance(const Settings& st, double a, double b) {
    const double gap = std::abs(a - b);
    return gap <= st.gapAbsTol || gap <= st.gapRelTol * std::max(1.0, std::min(std::abs(a), std::abs(b)));
}

}  // namespace detail

struct Solver::Impl {
    Problem prob;  // as given (rotated cones, original G and h)
    Settings set;
    int n = 0, p = 0, m = 0;

    // Internal data: rotated blocks mapped to second-order cones.
    std::vector<int> rotStarts;
    std::vector<char> rowRole;  // scratch of mapRotatedMatrix
    SparseMatrix A, G;  // equilibrated
    Vector cI, bI, h;   // equilibrated c, b, h
    Equilibration eq;
    ConeSet cones;
    KktSystem kkt;
    VariableBounds bounds;
    double normC = 0, normB = 0, normH = 0;

    // Iterate and workspaces (all sized once).
    Vector x, y, z, s;
    double tau = 1, kappa = 1;
    Vector rx, ry, rz;
    double rtau = 0;
    double cx = 0, by = 0, hz = 0;  // cᵀx, bᵀy, hᵀz of the last computeResiduals
    Vector rhs, rhsB, sol1, sol2;  // stacked (x, y, z); in the main loop rhs = (−c, b, h)
    Vector bestSol1, bestSol2;     // factorAndSolve: the solutions of the best δ while a larger one is tried
    Vector dx, dy, dz, ds;
    double dtau = 0, dkappa = 0;
    bool directionFinite = true;  // dx, dy, dz, ds all finite (the corrector's directionFinish)
    Vector dsCorr, t1, t2, t3;  // length m
    Vector yScaled, zScaled, zWork, yRay, zRay;
    bool havePrevious = false;
    Solution previous;

    Solution solution;
    Info info;

    void setupInternal();
    void refreshH();
    void refreshNorms();
    void initialPoint(Info& info);
    bool warmPoint();
    void computeResiduals();
    double certifiedBoundAtIterate();
    /// The bound after one Newton correction of the dual residual (Aᵀδy + Gᵀδz = −r_x/τ with the
    /// last factorisation): the weak-duality charge Σ|r_j|·|x_j| then drops to rounding level.
    double polishedDualBound();
    /// The reported bound: the iterate's, and the polished one unless the iterate's already passes
    /// the gap test against the primal objective (status OPTIMAL).
    double certifiedBound(Status status);
    /// Solves for the direction given the right-hand sides; fills dx, dy, dz, ds, dtau, dkappa.
    void direction(double dScale, const Vector& dsTarget, double dkappaTarget);
    /// The two halves of direction(): its right-hand side (into out; t1, t2 hold λ \ d_s, W(λ \ d_s)),
    /// and, once sol2 solves it, the step from sol1 and sol2. affine: the predictor's call, after
    /// sol1 changed (the corrector reuses its (c, b, h)ᵀsol1); it leaves Δx, Δy alone, which only
    /// the corrector's step uses.
    void directionRhs(double dScale, const Vector& dsTarget, Vector& out);
    /// directionRhs(1, λ∘λ, out) of the predictor, in closed form (t2 = s; t1 is left alone).
    void directionRhsAffine(Vector& out);
    void directionFinish(double dScale, double dkappaTarget, bool affine);
    double q1 = 0;  // (c, b, h)ᵀsol1 of this iteration's sol1
    /// Factors and solves K·sol1 = rhs and K·sol2 = rhsB in the same pass, sol2 refined (as sol1 is,
    /// when refine ≥ 0) only with refineSecond. rhsNorm: infNorm(rhs), which the main loop's
    /// constant rhs has once per solve.
    void factorAndSolve(bool identity, int refine, Info& info, bool refineSecond, double rhsNorm);
    double kktResidual = 0;  // factorAndSolve: the residual of the solve it kept (0 if unchecked)
    double mu = 0, refineBelowMu = 0;  // current μ; refine the direction solves only below this
    double stepLength(double alphaMax);
    /// Takes back h of the last step (dx … dkappa still hold its direction): false, and nothing
    /// changed, if the point there is not strictly interior.
    bool backtrack(double h);
    void finish(Status status);
    double bz() const { return bI.dot(y) + h.dot(z); }
    /// Internal (equilibrated, rotated cones mapped) iterates to the caller's problem and back.
    void toOriginal(const Vector& xi, const Vector& si, const Vector& yi, const Vector& zi,
                    Solution& out) const;
    void toInternal(const Solution& in);
    void refreshC() { cI = eq.sigma * eq.D.cwiseProduct(prob.c); }
    void refreshB() { bI = eq.EA.cwiseProduct(prob.b); }
};

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
