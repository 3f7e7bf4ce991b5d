// The Newton system and step: factorisation with regularisation retries, the direction, the step length.
#include "solver_impl.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cv {
namespace globalopt {
namespace conic {

using namespace detail;

// Factors K (at the current scaling, or with W = I for the initial point) and solves K·sol1 = rhs
// and K·sol2 = rhsB in one pass; sol2 is refined only with refineSecond (the residual tests below
// are sol1's). A factor with the nominal δ can be useless — near the boundary W² spans many
// decades (residual 0.25 seen on a random problem), and equality rows can spoil even W = I (0.33
// seen): then it refactors with a larger δ — the factor is only a preconditioner, refinement runs
// against the true K — and keeps the best. refine < 0 skips the check (far from the solution).
void Solver::Impl::factorAndSolve(bool identity, int refine, Info& info, bool refineSecond, double rhsNorm) {
    double reg = set.staticReg, bestReg = reg, bestRes = kInf;
    auto factorWith = [&](double delta) {
        kkt.setStaticReg(delta);
        if (identity)
            kkt.factorIdentity(set.dynamicRegEps, set.dynamicRegDelta);
        else
            kkt.factor(cones, set.dynamicRegEps, set.dynamicRegDelta);
    };
    auto solveWith = [&]() {
        double resB = 0;
        const double res = kkt.solve2(rhs.data(), sol1.data(), rhsB.data(), sol2.data(), refine,
                                      KktSystem::Accuracy::Direction, &resB, refineSecond);
        if (set.verbose > 1 && refineSecond)
            std::printf("     kkt residual %.2e (rhs %.2e)\n", resB, rhsB.lpNorm<Eigen::Infinity>());
        return res;
    };
    for (int attempt = 0;; ++attempt) {
        factorWith(reg);
        const double res = solveWith();
        kktResidual = res;
        if (set.verbose > 1)
            std::printf("     factor with reg %.1e: residual %.2e\n", reg, res);
        // The breakdowns a larger δ mends leave residuals near 1 (see above). Late iterations often
        // end at 1e-7…1e-5, where a larger δ was measured to help almost never (on the bench's
        // shapes it came back worse and was dropped), so those are not retried.
        if (res <= 1e-5 * (1 + rhsNorm))
            return;
        if (attempt == 3 && res < bestRes)
            return;  // the last attempt, and the best: keep it
        kktResidual = std::min(res, bestRes);  // what the paths below keep
        if (res < bestRes) {
            // Kept aside while a larger δ is tried (the factor, its δ and the solutions): going back
            // to it then needs neither the factorisation nor the solves again, which would repeat
            // exactly the same operations.
            bestRes = res;
            bestReg = reg;
            kkt.saveFactor();
            bestSol1 = sol1;
            bestSol2 = sol2;
        } else if (reg != bestReg && !std::isfinite(bestRes)) {  // nothing better kept: as it was
            factorWith(bestReg);
            kktResidual = solveWith();
            return;
        } else if (reg != bestReg) {  // worse than a smaller δ: go back to the best one
            if (identity)
                kkt.restoreFactorIdentity();
            else
                kkt.restoreFactor(cones);
            sol1.swap(bestSol1);
            sol2.swap(bestSol2);
            return;
        }
        if (attempt == 3)
            return;
        reg *= 100;
        ++info.regularisationBumps;
    }
}

// Newton direction for targets d = dScale·(r_x, r_y, r_z, r_τ), d_s = dsTarget (the complementarity
// target λ∘λ + corrections − σμe), d_κ = dkappaTarget. Uses sol1 = K⁻¹(−c, b, h) computed this
// iteration.
void Solver::Impl::direction(double dScale, const Vector& dsTarget, double dkappaTarget) {
    directionRhs(dScale, dsTarget, rhsB);  // rhs keeps (−c, b, h) for the next iteration
    // Far from the solution (μ well above its final size) the regularised solve is accurate enough
    // for a Newton direction: skip the residual check and refinement, which cost as much again. So
    // also when this factor's first solve (τ's; the predictor's is not checked) met the target
    // unrefined.
    const int refine = mu > refineBelowMu || kkt.lastSolveWasAccurate() ? -1 : set.refineSteps;
    const double res2 = kkt.solve(rhsB.data(), sol2.data(), refine, KktSystem::Accuracy::Direction);
    if (set.verbose > 1)
        std::printf("     kkt residual %.2e (rhs %.2e)\n", res2, rhsB.lpNorm<Eigen::Infinity>());
    directionFinish(dScale, dkappaTarget, false);
}

void Solver::Impl::directionRhsAffine(Vector& out) {
    // d_s = λ∘λ, so λ \ d_s = λ and W(λ \ d_s) = Wλ = s, which is taken as it is (ECOS does too): the
    // inverse product and W cost 1.5–2 % of a two-view triangulation's solve, and only rounded it.
    t2 = s;
    out.head(n) = -rx;
    out.segment(n, p) = -ry;
    out.segment(n + p, m) = s - rz;
}

void Solver::Impl::directionRhs(double dScale, const Vector& dsTarget, Vector& out) {
    // t1 ← λ \ d_s, t2 ← W t1
    cones.inverseProduct(cones.lambda().data(), dsTarget.data(), t1.data());
    cones.applyW(t1.data(), t2.data());
    out.head(n) = -dScale * rx;
    out.segment(n, p) = -dScale * ry;
    out.segment(n + p, m) = -dScale * rz + t2;
}

void Solver::Impl::directionFinish(double dScale, double dkappaTarget, bool affine) {
    if (affine)
        q1 = cI.dot(sol1.head(n)) + bI.dot(sol1.segment(n, p)) + h.dot(sol1.segment(n + p, m));
    const double q2 = cI.dot(sol2.head(n)) + bI.dot(sol2.segment(n, p)) + h.dot(sol2.segment(n + p, m));
    const double dtauTarget = dScale * rtau;
    dtau = (dtauTarget + q2 - dkappaTarget / tau) / (kappa / tau - q1);
    // The finiteness the main loop checks comes with the passes that make the direction.
    const double* s1 = sol1.data();
    const double* s2 = sol2.data();
    bool finite = axpyFinite(s2 + n + p, dtau, s1 + n + p, dz.data(), m);
    if (!affine) {
        finite &= axpyFinite(s2, dtau, s1, dx.data(), n);
        finite &= axpyFinite(s2 + n, dtau, s1 + n, dy.data(), p);
    }
    // Δs = −W(λ \ d_s) − W² Δz
    cones.applyW2(dz.data(), t3.data());
    std::uint64_t bad = 0;
    for (int i = 0; i < m; ++i) {
        ds[i] = -t2[i] - t3[i];
        bad |= nonFiniteBit(ds[i]);
    }
    directionFinite = finite && !anyNonFinite(bad);
    dkappa = -(dkappaTarget + kappa * dtau) / tau;
}

bool Solver::Impl::backtrack(double h) {
    const bool ok = axpyFinite(s.data(), -h, ds.data(), t1.data(), m) &&
                    axpyFinite(z.data(), -h, dz.data(), t2.data(), m);
    if (!ok || !cones.interior(t1.data()) || !cones.interior(t2.data()) || !(tau - h * dtau > 0) ||
        !(kappa - h * dkappa > 0))
        return false;
    x -= h * dx;
    y -= h * dy;
    s.swap(t1);
    z.swap(t2);
    tau -= h * dtau;
    kappa -= h * dkappa;
    return true;
}

double Solver::Impl::stepLength(double alphaMax) {
    double a = alphaMax;
    if (dtau < 0)
        a = std::min(a, -tau / dtau);
    if (dkappa < 0)
        a = std::min(a, -kappa / dkappa);
    return cones.stepLength(s.data(), ds.data(), z.data(), dz.data(), a);
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
