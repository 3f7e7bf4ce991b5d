#include "polish/gauss_newton.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cv {
namespace globalopt {
namespace polish {

namespace {

// The true cost at x and, when JtJ is given, the normal equations of the weighted least squares
// Σ w·r² that majorises it at x (IRLS): w ≡ 1 for L2_L2 (plain Gauss–Newton), w_i = 1/‖r_i‖ per term
// for L2_L1 and w_ik = 1/|r_ik| per component for L1_L1, each floored at `eps` so that a vanishing
// residual gets a large but finite weight. For r = e/g, ∂r/∂x = (E − r aᵀ)/g. Returns +inf if a
// non-convex g_i falls below its bound.
double linearise(const bnb::FractionalProgram& p, const Eigen::VectorXd& x, const std::vector<double>& bounds,
                 double eps, Eigen::MatrixXd* JtJ, Eigen::VectorXd* Jtr) {
    double total = 0;
    if (!bnb::satisfiesInequalities(p, x))
        return std::numeric_limits<double>::infinity();
    if (JtJ) {
        JtJ->setZero(p.d, p.d);
        Jtr->setZero(p.d);
    }
    Eigen::MatrixXd J;
    Eigen::VectorXd w;
    for (int i = 0, j = 0; i < p.numTerms(); ++i) {
        const bnb::Term& t = p.terms[i];
        const double g = bnb::denominator(t, x);
        if (!t.convex && !(g >= bounds[j++]))
            return std::numeric_limits<double>::infinity();
        const Eigen::VectorXd r = bnb::numerator(t, x) / g;
        const int m = static_cast<int>(r.size());
        w.setOnes(m);
        switch (p.norm) {
        case bnb::Norm::L2_L2:
            total += r.squaredNorm();
            break;
        case bnb::Norm::L2_L1: {
            const double n = r.norm();
            total += n;
            w.setConstant(0.5 / std::max(n, eps));
            break;
        }
        case bnb::Norm::L1_L1:
            for (int k = 0; k < m; ++k) {
                total += std::abs(r[k]);
                w[k] = 0.5 / std::max(std::abs(r[k]), eps);
            }
            break;
        }
        if (!JtJ)
            continue;
        J = t.E / g;
        if (!t.convex)
            J.noalias() -= r * (t.a.transpose() / g);
        JtJ->noalias() += J.transpose() * w.asDiagonal() * J;
        Jtr->noalias() += J.transpose() * w.asDiagonal() * r;
    }
    return total;
}

}  // namespace

PolishResult polishGaussNewton(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0,
                               const PolishOptions& options) {
    PolishCall call(p, x0, options);
    PolishResult& result = call.result;
    if (!call.started) return call.done();

    std::vector<double> bounds;
    for (const bnb::Term& t : p.terms)
        if (!t.convex)
            bounds.push_back(options.minDenominator * (1 + std::abs(bnb::denominator(t, x0))));

    const double tol = options.tolerance;
    Eigen::VectorXd x = x0, Jtr, delta, xTrial;
    Eigen::MatrixXd JtJ, A;
    // x0 may lie below a bound yet have g > 0: then every step is judged against the bounds, and the
    // current point's cost is its true cost.
    // The IRLS weight floor: far below any residual that matters (1e-9 of the start's), so the
    // majoriser is tight except at a kink, where the true-cost test still judges every step.
    double eps = 1e-300;
    if (p.norm != bnb::Norm::L2_L2) {
        const double f0 = linearise(p, x, bounds, 1e-300, nullptr, nullptr);
        eps = std::max(1e-9 * (std::isfinite(f0) ? f0 : 1.0) / std::max(1, p.numTerms()), 1e-300);
    }
    double f = linearise(p, x, bounds, eps, &JtJ, &Jtr);
    if (!std::isfinite(f))
        f = result.cost;
    double lambda = 1e-4;
    result.status = status::MAXIMUM_ITERATIONS_EXCEEDED;
    for (int it = 0; it < options.maxIterations; ++it) {
        result.iterations = it + 1;
        // ∇f = 2 Jᵀr (for the L1 norms, the gradient of the cost where it is smooth).
        if (2 * Jtr.lpNorm<Eigen::Infinity>() <= tol * (1 + f)) {
            result.status = status::SOLVE_SUCCEEDED;
            break;
        }
        A = JtJ;
        for (int c = 0; c < p.d; ++c)
            A(c, c) += lambda * std::max(JtJ(c, c), 1e-300);
        delta = A.ldlt().solve(-Jtr);
        // A step that would cross a cheirality bound is cut back to the bound (α ≤ 1 along δ), so an
        // active bound is reached in one step; the cut step is still rejected unless the cost drops.
        double alpha = 1;
        for (int i = 0, j = 0; i < p.numTerms(); ++i) {
            const bnb::Term& t = p.terms[i];
            if (t.convex)
                continue;
            const double slope = t.a.dot(delta), slack = bnb::denominator(t, x) - bounds[j++];
            if (slope < 0 && slack + slope < 0)
                alpha = std::min(alpha, std::max(slack, 0.0) / -slope);
        }
        xTrial = x + alpha * delta;
        const double fTrial = delta.allFinite() && alpha > 0 ? linearise(p, xTrial, bounds, eps, nullptr, nullptr)
                                                             : std::numeric_limits<double>::infinity();
        if (fTrial < f) {
            x = xTrial;
            f = fTrial;
            lambda = std::max(lambda / 10, 1e-12);
            linearise(p, x, bounds, eps, &JtJ, &Jtr);
            if (alpha * delta.norm() <= tol * (x.norm() + tol)) {
                result.status = status::SOLVE_SUCCEEDED;
                break;
            }
        } else {
            lambda *= 10;
            if (lambda > 1e16) {
                result.status = status::SEARCH_DIRECTION_BECOMES_TOO_SMALL;
                break;
            }
        }
    }

    acceptIfBetter(p, x, result);
    return call.done();
}

}  // namespace polish
}  // namespace globalopt
}  // namespace cv
