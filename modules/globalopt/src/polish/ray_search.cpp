#include "polish/ray_search.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace cv {
namespace globalopt {
namespace polish {

namespace {

/// Minimises f(λ) = cost(base + λ·dir) from λ = 0; returns the best λ evaluated and its cost.
template <class F>
std::pair<double, double> minimiseAlong(F f, double h, double tol, int& evaluations) {
    auto eval = [&](double l) {
        ++evaluations;
        return f(l);
    };
    double best = 0, fBest = eval(0);
    auto note = [&](double l, double fl) {
        if (fl < fBest) best = l, fBest = fl;
        return fl;
    };
    if (!std::isfinite(fBest)) return {best, fBest};
    // Bracket: downhill from 0 with steps growing ×2 until the cost rises again.
    double lo = -h, hi = h;
    const double f0 = fBest, fPlus = note(h, eval(h)), fMinus = note(-h, eval(-h));
    if (fPlus < f0 || fMinus < f0) {
        const double sign = fPlus <= fMinus ? 1.0 : -1.0;
        double prev = 0, cur = sign * h, fCur = std::min(fPlus, fMinus), step = h;
        for (int k = 0; k < 100; ++k) {
            step *= 2;
            const double next = cur + sign * step, fNext = note(next, eval(next));
            if (!(fNext < fCur)) {
                lo = std::min(prev, next);
                hi = std::max(prev, next);
                break;
            }
            prev = cur;
            cur = next;
            fCur = fNext;
        }
    }
    // Golden section inside the bracket.
    const double phi = 0.5 * (std::sqrt(5.0) - 1);
    double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
    double fa = note(a, eval(a)), fb = note(b, eval(b));
    for (int k = 0; k < 200 && hi - lo > tol; ++k) {
        if (fa < fb) {
            hi = b;
            b = a;
            fb = fa;
            a = hi - phi * (hi - lo);
            fa = note(a, eval(a));
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + phi * (hi - lo);
            fb = note(b, eval(b));
        }
    }
    return {best, fBest};
}

}  // namespace

PolishResult polishAlongRays(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0,
                             const PolishOptions& options) {
    PolishCall call(p, x0, options);
    PolishResult& result = call.result;
    if (!call.started) return call.done();
    result.status = status::SOLVE_SUCCEEDED;
    if (p.norm == bnb::Norm::L2_L2 || p.d != 3) return call.done();
    for (const bnb::Term& t : p.terms)
        if (t.E.rows() != 2) return call.done();

    // the two views whose residual is smallest at x0
    std::vector<std::pair<double, int>> byResidual;
    for (int i = 0; i < p.numTerms(); ++i) {
        const bnb::Term& t = p.terms[i];
        const double g = t.convex ? 1.0 : bnb::denominator(t, x0);
        byResidual.push_back({bnb::numerator(t, x0).norm() / std::abs(g), i});
    }
    const int tries = std::min<int>(2, static_cast<int>(byResidual.size()));
    std::partial_sort(byResidual.begin(), byResidual.begin() + tries, byResidual.end());

    const double scale = 1 + x0.cwiseAbs().maxCoeff();
    for (int k = 0; k < tries; ++k) {
        const bnb::Term& t = p.terms[byResidual[k].second];
        const Eigen::Vector3d r0 = t.E.row(0).transpose(), r1 = t.E.row(1).transpose();
        Eigen::Vector3d dir = r0.cross(r1);
        if (!(dir.norm() > 0)) continue;
        dir.normalize();
        // the point of the ray nearest x0: x0 − Eᵀ(EEᵀ)⁻¹(E x0 + e0)
        const Eigen::Matrix2d EEt = t.E * t.E.transpose();
        const Eigen::Vector3d base = x0 - t.E.transpose() * EEt.inverse() * (t.E * x0 + t.e0);
        const auto [lambda, f] = minimiseAlong(
            [&](double l) { return bnb::cost(p, Eigen::VectorXd(base + l * dir)); }, 1e-6 * scale,
            1e-14 * scale, result.iterations);
        if (f < result.cost)
            acceptIfBetter(p, Eigen::VectorXd(base + lambda * dir), result);
    }
    return call.done();
}

}  // namespace polish
}  // namespace globalopt
}  // namespace cv
