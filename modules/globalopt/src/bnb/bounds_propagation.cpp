#include "bnb/bounds_propagation.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace bnb {

static void checkSet(const BranchingSet& set) {
    const int N = set.numTerms(), d = set.numUnknowns();
    if (set.rank != static_cast<int>(set.terms.size()) || set.C.rows() != N || set.C.cols() != set.rank ||
        set.dOffset.size() != N || set.offsetBound.size() != N || set.residualBound.cols() != N ||
        static_cast<int>(set.hasDenominator.size()) != N)
        CV_Error(
            Error::StsBadArg,
            cv::format("set is inconsistent: rank %d, %d terms in B, C %dx%d, dOffset %d, offsetBound %d, "
                       "residualBound %dx%d, inSpan %d",
                       set.rank, static_cast<int>(set.terms.size()), static_cast<int>(set.C.rows()),
                       static_cast<int>(set.C.cols()), static_cast<int>(set.dOffset.size()),
                       static_cast<int>(set.offsetBound.size()), d,
                       static_cast<int>(set.residualBound.cols()), N));
    for (int b : set.terms)
        if (b < 0 || b >= N || !set.hasDenominator[b])
            CV_Error(Error::StsBadArg,
                     cv::format("set.terms holds %d: not a non-convex term in [0, %d)", b, N));
}

static void checkBoxSizes(const BranchingSet& set, const NodeBox& box, bool needX) {
    const int N = set.numTerms(), d = set.numUnknowns();
    if (box.L.size() != N)
        CV_Error(Error::StsBadArg,
                 cv::format("box.L must have size %d, got %d", N, static_cast<int>(box.L.size())));
    if (box.U.size() != N)
        CV_Error(Error::StsBadArg,
                 cv::format("box.U must have size %d, got %d", N, static_cast<int>(box.U.size())));
    if (needX && box.xlo.size() != d)
        CV_Error(Error::StsBadArg,
                 cv::format("box.xlo must have size %d, got %d", d, static_cast<int>(box.xlo.size())));
    if (needX && box.xhi.size() != d)
        CV_Error(Error::StsBadArg,
                 cv::format("box.xhi must have size %d, got %d", d, static_cast<int>(box.xhi.size())));
}

bool propagateBounds(const BranchingSet& set, NodeBox& box, bool clampNonNegative) {
    checkSet(set);
    checkBoxSizes(set, box, true);
    const int N = set.numTerms(), d = set.numUnknowns(), r = set.rank;
    for (int i = 0; i < N; ++i) {
        if (set.hasDenominator[i] && std::isnan(box.L[i]))
            CV_Error(Error::StsBadArg, cv::format("box.L[%d] is NaN", i));
        if (set.hasDenominator[i] && std::isnan(box.U[i]))
            CV_Error(Error::StsBadArg, cv::format("box.U[%d] is NaN", i));
    }
    for (int j = 0; j < d; ++j) {
        if (std::isnan(box.xlo[j]))
            CV_Error(Error::StsBadArg, cv::format("box.xlo[%d] is NaN", j));
        if (std::isnan(box.xhi[j]))
            CV_Error(Error::StsBadArg, cv::format("box.xhi[%d] is NaN", j));
    }
    for (int b : set.terms)
        if (!std::isfinite(box.L[b]) || !std::isfinite(box.U[b]))
            CV_Error(Error::StsBadArg, cv::format("box.L[%d], box.U[%d] of branching term %d must be finite, "
                                                  "got [%g, %g]",
                                                  b, b, b, box.L[b], box.U[b]));

    // |x_j| ≤ xAbs_j on the node; the remainder ρ_iᵀx is bounded through it.
    Eigen::VectorXd xAbs(d);
    for (int j = 0; j < d; ++j)
        xAbs[j] = std::max(std::abs(box.xlo[j]), std::abs(box.xhi[j]));

    Eigen::VectorXd L = box.L, U = box.U;
    const double eps = std::numeric_limits<double>::epsilon();
    for (int i = 0; i < N; ++i) {
        if (!set.inSpan[i] || set.positionInB(i) >= 0)
            continue;
        // The interval line: g_i ∈ d_i + Σ_b [min, max](c_b·L_b, c_b·U_b), exact in real arithmetic.
        double lo = set.dOffset[i], hi = set.dOffset[i], mag = std::abs(set.dOffset[i]);
        for (int k = 0; k < r; ++k) {
            const int b = set.terms[k];
            const double p = set.C(i, k) * box.L[b], q = set.C(i, k) * box.U[b];
            lo += std::min(p, q);
            hi += std::max(p, q);
            mag += std::max(std::abs(p), std::abs(q));
        }
        // Rounding: widen outward so that propagation never cuts a feasible point. The r products
        // and r sums above are each off by at most u = eps/2 of a partial magnitude (≤ mag), and the
        // final lo − widen by u·mag again: (r + 2)·u·mag in all; widen by (r + 1)·eps·mag ≥ that, a
        // few ulps of the terms. Plus the remainder of BranchingSet (offset rounding and ρ_iᵀx over
        // the x-box: the "in span" of a numerical rank is not exact).
        double rem = set.offsetBound[i];
        for (int j = 0; j < d; ++j)
            if (set.residualBound(j, i) != 0)  // an exact zero stays exact even for an infinite x-box
                rem += set.residualBound(j, i) * xAbs[j];
        const double widen = (r + 1) * eps * mag + (1 + 2.0 * (d + 2) * eps) * rem;
        L[i] = std::max(L[i], lo - widen);
        U[i] = std::min(U[i], hi + widen);
    }
    for (int i = 0; i < N; ++i) {
        if (!set.hasDenominator[i])
            continue;
        if (clampNonNegative)
            L[i] = std::max(L[i], 0.0);
        if (L[i] > U[i])
            return false;  // empty: the node holds no feasible point; the box is left as it was
    }
    box.L = L;
    box.U = U;
    return true;
}

int chooseSplit(const BranchingSet& set, const NodeBox& box) {
    checkSet(set);
    checkBoxSizes(set, box, false);
    int best = -1;
    double bestWidth = -1;
    for (int b : set.terms) {
        if (!(std::isfinite(box.L[b]) && std::isfinite(box.U[b]) && box.U[b] > 0 && box.L[b] <= box.U[b]))
            CV_Error(Error::StsBadArg, cv::format("box bounds of branching term %d must be finite with "
                                                  "L <= U and U > 0, got [%g, %g]",
                                                  b, box.L[b], box.U[b]));
        const double rel = (box.U[b] - box.L[b]) / box.U[b];
        if (rel > bestWidth) {
            bestWidth = rel;
            best = b;
        }
    }
    return best;
}

double splitPoint(double L, double U, double value, double alpha) {
    if (!std::isfinite(L) || !std::isfinite(U) || !(L < U))
        CV_Error(Error::StsBadArg, cv::format("L, U must be finite with L < U, got [%g, %g]", L, U));
    if (!std::isfinite(value))
        CV_Error(Error::StsBadArg, cv::format("value must be finite, got %g", value));
    if (!(alpha > 0 && alpha <= 0.5))
        CV_Error(Error::StsBadArg, cv::format("alpha must be in (0, 0.5], got %g", alpha));
    const double w = U - L;
    double lo = L + alpha * w, hi = U - alpha * w;
    if (lo > hi)  // α = 0.5: the two ends are the midpoint up to an ulp
        lo = hi = L + 0.5 * w;
    return std::min(std::max(value, lo), hi);
}

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
