// Initial and warm-start points, residuals, and the final report with its certified bounds.
#include "solver_impl.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cv {
namespace globalopt {
namespace conic {

using namespace detail;

// Initial point of ECOS: s from min ½‖s‖² s.t. Ax = b, Gx + s = h, z from min ½‖z‖² s.t.
// Aᵀy + Gᵀz + c = 0 (both one solve with W = I), each shifted into the cone interior.
void Solver::Impl::initialPoint(Info& info) {
    rhs.setZero();
    rhs.segment(n, p) = bI;
    rhs.segment(n + p, m) = h;
    rhsB.setZero();
    rhsB.head(n) = -cI;
    factorAndSolve(true, set.refineSteps, info, true, infNorm(rhs));  // both systems refined, one factor pass
    x = sol1.head(n);
    s = -sol1.segment(n + p, m);
    double a = cones.maxViolation(s.data());
    if (a >= 0)
        cones.shift(s.data(), 1 + a);

    y = sol2.segment(n, p);
    z = sol2.segment(n + p, m);
    a = cones.maxViolation(z.data());
    if (a >= 0)
        cones.shift(z.data(), 1 + a);
    tau = kappa = 1;
}

// Warm start: the previous solution, pushed into the interior by a margin proportional to its size.
bool Solver::Impl::warmPoint() {
    if (!havePrevious || !previous.x.allFinite() || !previous.z.allFinite())
        return false;
    toInternal(previous);
    const double margin = 1e-2;
    double a = cones.maxViolation(s.data());
    cones.shift(s.data(), std::max(a, 0.0) + margin * (1 + infNorm(s)));
    a = cones.maxViolation(z.data());
    cones.shift(z.data(), std::max(a, 0.0) + margin * (1 + infNorm(z)));
    tau = kappa = 1;
    return true;
}

void Solver::Impl::computeResiduals() {
    rx = cI * tau;
    ry = -bI * tau;
    rz = s - h * tau;
    addMtvAndMx(A, y.data(), rx.data(), x.data(), ry.data());
    addMtvAndMx(G, z.data(), rx.data(), x.data(), rz.data());
    cx = cI.dot(x);
    by = bI.dot(y);
    hz = h.dot(z);
    rtau = cx + by + hz + kappa;
}

double Solver::Impl::certifiedBoundAtIterate() {
    yScaled = eq.EA.cwiseProduct(y) / (tau * eq.sigma);
    zScaled = eq.EG.cwiseProduct(z) / (tau * eq.sigma);
    mapRotatedRows(rotStarts, zScaled.data());
    return weakDualityBound(prob, bounds, yScaled, zScaled, true, zWork);
}

double Solver::Impl::polishedDualBound() {
    if (!y.allFinite() || !z.allFinite() || !(tau > 0))
        return -kInf;
    rhs.setZero();
    rhs.head(n) = cI * tau;
    addMtv(A, y.data(), rhs.data());
    addMtv(G, z.data(), rhs.data());
    rhs.head(n) /= -tau;  // −(c + Aᵀy/τ + Gᵀz/τ)
    kkt.solve(rhs.data(), sol2.data(), set.refineSteps, KktSystem::Accuracy::Tight);
    yScaled = y / tau + sol2.segment(n, p);
    zScaled = z / tau + sol2.segment(n + p, m);
    if (!yScaled.allFinite() || !zScaled.allFinite())
        return -kInf;
    yScaled = eq.EA.cwiseProduct(yScaled) / eq.sigma;
    zScaled = eq.EG.cwiseProduct(zScaled) / eq.sigma;
    mapRotatedRows(rotStarts, zScaled.data());
    return weakDualityBound(prob, bounds, yScaled, zScaled, true, zWork);
}

double Solver::Impl::certifiedBound(Status status) {
    // The polish costs a solve with tight refinement (5–11 % of a small node's solve). It is skipped
    // when the iterate's bound is already within the gap the solve was asked to close, as it was on
    // 132 of the 144 CBF files (on those, the polish had raised it by at most 2.9e-9).
    const double atIterate = certifiedBoundAtIterate();
    if (status == Status::OPTIMAL && gapWithinTolerance(set, info.primalObjective, atIterate))
        return atIterate;
    return std::max(atIterate, polishedDualBound());
}

void Solver::Impl::finish(Status status) {
    // Farkas with bounds, checked in floating point (certificate.hpp): whatever made the loop stop,
    // a dual iterate that proves infeasibility settles the status. (Positive scalings of y, z do not
    // change a certificate, so σ is left out.)
    yRay = eq.EA.cwiseProduct(y);
    zRay = eq.EG.cwiseProduct(z);
    mapRotatedRows(rotStarts, zRay.data());
    info.infeasibilityCertified = status != Status::DUAL_INFEASIBLE && status != Status::OPTIMAL &&
                                  (bz() < 0) && weakDualityBound(prob, bounds, yRay, zRay, false, zWork) > 0;
    if (info.infeasibilityCertified)
        status = Status::PRIMAL_INFEASIBLE;
    info.status = status;
    toOriginal(x, s, y, z, solution);
    if (status == Status::PRIMAL_INFEASIBLE) {
        const double scale = -(prob.b.dot(solution.y) + prob.h.dot(solution.z));
        solution.y /= scale;
        solution.z /= scale;
        solution.x.setConstant(std::numeric_limits<double>::quiet_NaN());
        solution.s.setConstant(std::numeric_limits<double>::quiet_NaN());
    } else if (status == Status::DUAL_INFEASIBLE) {
        const double scale = -prob.c.dot(solution.x);
        solution.x /= scale;
        solution.s /= scale;
        solution.y.setConstant(std::numeric_limits<double>::quiet_NaN());
        solution.z.setConstant(std::numeric_limits<double>::quiet_NaN());
    } else {
        solution.x /= tau;
        solution.y /= tau;
        solution.z /= tau;
        solution.s /= tau;
    }

    // Certified bound: a Farkas certificate (checked, with bounds) means +inf; otherwise weak duality
    // at the scaled dual iterate, whatever the status.
    if (info.infeasibilityCertified)
        info.lowerBound = kInf;
    else if (status == Status::DUAL_INFEASIBLE)
        info.lowerBound = -kInf;
    else
        info.lowerBound = certifiedBound(status);
    havePrevious = status == Status::OPTIMAL;
    if (havePrevious)
        previous = solution;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
