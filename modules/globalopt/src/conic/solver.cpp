// The interior-point main loop. Each iteration, in phases:
//   residuals → termination → NT scaling + factorisation → affine (predictor) step →
//   combined (Mehrotra corrector) step → step length → update.
// Homogeneous self-dual embedding (ECOS's form, Domahidi, Chu, Boyd 2013):
//   r_x = Aᵀy + Gᵀz + cτ,  r_y = Ax − bτ,  r_z = Gx + s − hτ,  r_τ = cᵀx + bᵀy + hᵀz + κ,
// all zero with s ∘ z = 0, τκ = 0 at a solution (τ > 0) or a certificate (κ > 0).
#include "solver_impl.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cv {
namespace globalopt {
namespace conic {

using namespace detail;

Status Solver::solve() {
    Impl& d = *impl_;
    const Settings& st = d.set;
    Info& info = d.info;
    const double setup = info.timeSetup;
    const int kktDim = info.kktDimension, nnzL = info.factorNonzeros;
    info = Info();
    info.timeSetup = setup;
    info.kktDimension = kktDim;
    info.factorNonzeros = nnzL;

    const auto tStart = Clock::now();
    // The phase clock, read only when the phases are measured (Settings::timePhases): else every
    // tick is 0, and so are the phase times.
    auto tick = [timed = st.timePhases]() -> std::uint64_t { return timed ? phaseTicks() : 0; };
    const std::uint64_t tick0 = tick();
    std::uint64_t ticksScaling = 0, ticksKkt = 0;  // the phases, in phaseTicks()
    const long factor0 = d.kkt.factorizations(), solve0 = d.kkt.triangularSolves();
    const double nu = d.cones.degree();
    if (!(st.warmStart && d.warmPoint()))
        d.initialPoint(info);
    auto tNow = Clock::now();
    info.timeInit = seconds(tStart, tNow);

    int iterBase = 0;
    auto iterate = [&]() {
        Status status = Status::MAX_ITERATIONS;
        int stalls = 0;
        double lastStep = 0;  // the step length that made this iterate (0: none yet)
        int backtracks = 0;
        // K·sol1 = (−c, b, h), the direction of τ, every iteration: rhs is set once (the directions'
        // right-hand sides go to rhsB).
        d.rhs.head(d.n) = -d.cI;
        d.rhs.segment(d.n, d.p) = d.bI;
        d.rhs.segment(d.n + d.p, d.m) = d.h;
        const double rhsNorm = infNorm(d.rhs);
        for (int iter = iterBase;; ++iter) {
            // --- residuals
            d.computeResiduals();
            const double tau = d.tau;
            const double pcost = d.cx / tau;  // of the equilibrated problem (σ·original)
            const double bz = d.by + d.hz;
            const double dcost = -bz / tau;
            const double sz = d.s.dot(d.z);
            const double mu = (sz + d.tau * d.kappa) / (nu + 1);
            d.mu = mu;
            // The direction solves are checked (and refined) once μ is 1e-6 of its start: the last
            // few iterations. 1e-4 cost 4–6 % more on resection with the same iterations on the 144
            // CBF files; 1e-7 lost a planted-optimum instance of the C++ random tests.
            if (iter == iterBase)
                d.refineBelowMu = 1e-6 * mu;
            info.iterations = iter;
            info.primalObjective = pcost / d.eq.sigma;  // in the caller's units
            info.dualObjective = dcost / d.eq.sigma;
            info.primalResidual =
                std::max(infNorm(d.ry) / (1 + d.normB), infNorm(d.rz) / (1 + d.normH)) / tau;
            info.dualResidual = infNorm(d.rx) / (1 + d.normC) / tau;
            info.gap = sz / (tau * tau) / d.eq.sigma;
            if (st.verbose)
                std::printf(
                    "%3d  pcost %+.9e  dcost %+.9e  gap %.2e  pres %.2e  dres %.2e  k/t %.2e  mu %.2e\n",
                    iter, pcost, dcost, info.gap, info.primalResidual, info.dualResidual, d.kappa / tau, mu);

            // --- termination
            if (!std::isfinite(mu) || !std::isfinite(pcost) || !std::isfinite(dcost)) {
                status = Status::NUMERICAL_ERROR;
                break;
            }
            // sᵀz/τ² is reported, not tested: with the residuals within feasTol it is the objective
            // gap up to their terms.
            const bool gapOk = gapWithinTolerance(st, info.primalObjective, info.dualObjective);
            if (info.primalResidual <= st.feasTol && info.dualResidual <= st.feasTol && gapOk &&
                d.kappa <= d.tau) {
                status = Status::OPTIMAL;
                break;
            }
            if (d.kappa > d.tau) {
                // Certificates of the embedding: τ → 0, κ > 0.
                const double Atyz = infNorm(d.rx - d.cI * tau);
                if (bz < 0 && Atyz <= st.infTol * -bz) {
                    status = Status::PRIMAL_INFEASIBLE;
                    break;
                }
                const double cx = d.cx;
                if (cx < 0) {
                    const double ax = infNorm(d.ry + d.bI * tau), gxs = infNorm(d.rz + d.h * tau);
                    if (std::max(ax, gxs) <= st.infTol * -cx) {
                        status = Status::DUAL_INFEASIBLE;
                        break;
                    }
                }
            }
            if (std::isfinite(st.earlyExitBound) && d.certifiedBoundAtIterate() > st.earlyExitBound) {
                status = Status::EARLY_EXIT;
                break;
            }
            if (iter - iterBase >= st.maxIterations) {
                status = Status::MAX_ITERATIONS;
                break;
            }
            if (st.timeLimit > 0 && seconds(tStart, Clock::now()) > st.timeLimit) {
                status = Status::TIME_LIMIT;
                break;
            }

            // --- scaling and factorisation
            const std::uint64_t t0 = tick();
            if (!d.cones.updateScaling(d.s.data(), d.z.data())) {
                status = Status::NUMERICAL_ERROR;
                break;
            }
            const std::uint64_t t1 = tick();
            ticksScaling += t1 - t0;
            // --- affine (predictor) step: d_s = λ∘λ (kept in dsCorr for the corrector; the right-hand
            // side needs only W(λ \ d_s) = s), d_κ = τκ; its system is solved with sol1's in one pass
            // over the factor, and not refined: it only steers σ and the corrector, whose own solve is
            // (late in the solve, 1.5–3 % of the time went into the predictor's residual and
            // corrections; the same iterations on the 144 CBF files)
            const auto& lambda = d.cones.lambda();
            d.cones.product(lambda.data(), lambda.data(), d.dsCorr.data());
            d.directionRhsAffine(d.rhsB);
            d.factorAndSolve(false, d.mu > d.refineBelowMu ? -1 : st.refineSteps, info, false, rhsNorm);
            if (d.kktResidual > 1e-3 * (1 + rhsNorm) && lastStep > 0 && backtracks < 3 &&
                d.backtrack(0.5 * lastStep)) {
                // The Newton system broke down here (W² too ill-conditioned for the factor, larger δ
                // tried): half of the last step back, to a more central point, and on from there.
                if (st.verbose > 1)
                    std::printf("     backtrack %.3f of the last step\n", 0.5 * lastStep);
                lastStep *= 0.5;
                ++backtracks;
                ticksKkt += tick() - t1;
                continue;
            }
            d.directionFinish(1.0, d.tau * d.kappa, true);
            const std::uint64_t t2 = tick();
            ticksKkt += t2 - t1;
            const double alphaAff = d.stepLength(1.0);
            // Mehrotra's centring σ = (μ_aff/μ)^2; in the embedding the affine direction has
            // Δsᵀ Δz + Δτ Δκ = 0, so μ_aff/μ = 1 − α_aff. Clarabel and ECOS take the cube: the square
            // took 2.5–3.6 % fewer iterations on the bench's shapes (1976 → 1904 on the 144 CBF
            // files; 1941 → 1892 on 150 other nodes of the same shapes, three norms).
            const double oneMinus = std::max(0.0, std::min(1.0, 1 - alphaAff));
            const double sigma = oneMinus * oneMinus;

            // --- combined (corrector) step: d_s = λ∘λ + (W⁻¹Δs_aff)∘(WΔz_aff) − σμe, where
            // Δs_aff = −s − W²Δz_aff makes W⁻¹Δs_aff = −λ − WΔz_aff (as ECOS takes it; no W⁻¹ applied)
            d.cones.applyW(d.dz.data(), d.t2.data());
            const double* lambdaData = lambda.data();
            for (int i = 0; i < d.m; ++i)
                d.t1[i] = -lambdaData[i] - d.t2[i];
            d.cones.product(d.t1.data(), d.t2.data(), d.t3.data());
            d.dsCorr += d.t3;  // dsCorr still holds λ∘λ from the affine step
            // − σμe: the identity's zeros would subtract σμ·0 = +0 (σμ > 0), which changes nothing
            d.cones.shift(d.dsCorr.data(), -(sigma * mu));
            const double dkappaTarget = d.tau * d.kappa + d.dkappa * d.dtau - sigma * mu;
            const std::uint64_t t3 = tick();
            ticksScaling += t3 - t2;
            d.direction(1 - sigma, d.dsCorr, dkappaTarget);
            const std::uint64_t t4 = tick();
            ticksKkt += t4 - t3;

            // --- step length and update
            const double alpha = st.stepFraction * d.stepLength(1.0 / st.stepFraction);
            double a = std::min(1.0, alpha);
            // Guard against rounding in the step length: the new s, z must be strictly interior.
            bool stepped = false;  // t1, t2 hold the new s + a·Δs, z + a·Δz
            for (int back = 0; back < 20 && a > 0; ++back) {
                for (int i = 0; i < d.m; ++i) {  // one pass for the two (see axpyFinite)
                    d.t1[i] = d.s[i] + a * d.ds[i];
                    d.t2[i] = d.z[i] + a * d.dz[i];
                }
                if (d.cones.interior(d.t1.data()) && d.cones.interior(d.t2.data()) &&
                    d.tau + a * d.dtau > 0 && d.kappa + a * d.dkappa > 0) {
                    stepped = true;
                    break;
                }
                a *= 0.5;
            }
            ticksScaling += tick() - t4;
            if (st.verbose > 1)
                std::printf("     alpha_aff %.3f sigma %.3f alpha %.3f (step %.3f)\n", alphaAff, sigma, a,
                            alpha);
            if (!std::isfinite(a) || !std::isfinite(d.dtau) || !std::isfinite(d.dkappa) ||
                !d.directionFinite) {
                status = Status::NUMERICAL_ERROR;  // keep the last finite iterate for the report
                break;
            }
            if (!(a > 1e-10)) {
                if (++stalls >= 3) {
                    status = Status::NUMERICAL_ERROR;
                    break;
                }
            } else {
                stalls = 0;
            }
            d.x += a * d.dx;
            d.y += a * d.dy;
            if (stepped) {
                d.z.swap(d.t2);
                d.s.swap(d.t1);
            } else {
                d.z += a * d.dz;
                d.s += a * d.ds;
            }
            d.tau += a * d.dtau;
            d.kappa += a * d.dkappa;
            lastStep = a;
        }
        return status;
    };
    const bool warm = st.warmStart && d.havePrevious;
    Status status = iterate();
    if (warm && (status == Status::NUMERICAL_ERROR || status == Status::MAX_ITERATIONS)) {
        // A warm start that went wrong is not the problem's fault: start again from the cold point.
        iterBase = info.iterations;
        d.initialPoint(info);
        status = iterate();
        ++info.coldRestarts;
    }
    d.finish(status);
    info.factorizations = static_cast<int>(d.kkt.factorizations() - factor0);
    info.triangularSolves = static_cast<int>(d.kkt.triangularSolves() - solve0);
    const auto tEnd = Clock::now();
    const std::uint64_t tickEnd = tick();
    info.timeTotal = seconds(tStart, tEnd);
    const double perTick = tickEnd > tick0 ? info.timeTotal / static_cast<double>(tickEnd - tick0) : 0.0;
    info.timeScaling = perTick * static_cast<double>(ticksScaling);
    info.timeKkt = perTick * static_cast<double>(ticksKkt);
    return status;
}

Status solve(const Problem& problem, Solution& solution, Info& info, const Settings& settings) {
    Solver solver(problem, settings);
    const Status st = solver.solve();
    solution = solver.solution();
    info = solver.info();
    return st;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
