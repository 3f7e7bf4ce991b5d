#include "certificate.hpp"

#include "solver.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace conic {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon() / 2;  // unit roundoff u
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Bound on the relative error of a k-term floating-point sum of products, generously: 2(k+2)u.
double gammaK(long k) { return 2.0 * (k + 2) * kEps; }

/// min of r·x over r ∈ [rl, rh], x ∈ [lo, hi] (bilinear: attained at a corner). A zero
/// coefficient times an infinite bound counts as 0 (that corner contributes nothing).
double boxMin(double rl, double rh, double lo, double hi) {
    auto prod = [](double r, double x) { return r == 0 ? 0.0 : r * x; };
    return std::min(std::min(prod(rl, lo), prod(rl, hi)), std::min(prod(rh, lo), prod(rh, hi)));
}

}  // namespace

VariableBounds collectBounds(const Problem& p) {
    VariableBounds bnd;
    collectBounds(p, bnd);
    return bnd;
}

void collectBounds(const Problem& p, VariableBounds& bnd) {
    const int n = p.numVariables();
    bnd.lo = Vector::Constant(n, -kInf);
    bnd.hi = Vector::Constant(n, kInf);
    if (p.xlo.size() == n) bnd.lo = p.xlo;
    if (p.xhi.size() == n) bnd.hi = p.xhi;
    bnd.loRow.assign(n, -1);
    bnd.hiRow.assign(n, -1);
    bnd.loQ = bnd.hiQ = bnd.loG = bnd.hiG = Vector::Zero(n);

    // Count entries per row (structural non-zeros with a non-zero value) of A and the orthant rows of G.
    auto singletonBounds = [&](const SparseMatrix& M, const Vector& rhs, int rowsUsed, bool equality) {
        std::vector<VariableBounds::RowCount>& rows = bnd.rows;
        rows.assign(rowsUsed, VariableBounds::RowCount());
        for (int j = 0; j < M.outerSize(); ++j)
            for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k) {
                const int i = M.innerIndexPtr()[k];
                if (i >= rowsUsed || M.valuePtr()[k] == 0) continue;
                rows[i].count++;
                rows[i].col = j;
                rows[i].val = M.valuePtr()[k];
            }
        for (int i = 0; i < rowsUsed; ++i) {
            if (rows[i].count != 1) continue;
            const double val = rows[i].val;
            const double q = rhs[i] / val;
            const double slack = std::abs(q) * 4 * kEps + std::numeric_limits<double>::denorm_min();
            const int j = rows[i].col;
            // G row: val·x_j ≤ rhs. A row: val·x_j = rhs.
            if (equality || val > 0) bnd.hi[j] = std::min(bnd.hi[j], q + slack);
            if (equality || val < 0) bnd.lo[j] = std::max(bnd.lo[j], q - slack);
            if (!equality && val > 0 && (bnd.hiRow[j] < 0 || q < bnd.hiQ[j])) {
                bnd.hiRow[j] = i;
                bnd.hiQ[j] = q;
                bnd.hiG[j] = val;
            }
            if (!equality && val < 0 && (bnd.loRow[j] < 0 || q > bnd.loQ[j])) {
                bnd.loRow[j] = i;
                bnd.loQ[j] = q;
                bnd.loG[j] = -val;
            }
        }
    };
    singletonBounds(p.G, p.h, p.cones.nonneg, false);
    if (p.A.rows() > 0) singletonBounds(p.A, p.b, static_cast<int>(p.A.rows()), true);
}

void repairDual(const Cones& cones, Vector& z) {
    int o = 0;
    for (; o < cones.nonneg; ++o) z[o] = std::max(z[o], 0.0);
    for (int d : cones.soc) {
        double nrm2 = 0;
        for (int i = 1; i < d; ++i) nrm2 += z[o + i] * z[o + i];
        const double need = std::sqrt(nrm2) * (1 + gammaK(d));
        z[o] = std::max(z[o], need);
        o += d;
    }
    for (int d : cones.rsoc) {
        double ww = 0;
        for (int i = 2; i < d; ++i) ww += z[o + i] * z[o + i];
        ww *= 1 + gammaK(d);
        double& u = z[o];
        double& v = z[o + 1];
        u = std::max(u, 0.0);
        v = std::max(v, 0.0);
        if (ww > 0 && !(2 * u * v * (1 - 4 * kEps) >= ww)) {
            const double grow = 1 + 8 * kEps;
            if (u >= v && u > 0)
                v = ww / (2 * u) * grow;
            else if (v > 0)
                u = ww / (2 * v) * grow;
            else
                u = v = std::sqrt(ww / 2) * grow;
        }
        o += d;
    }
}

double weakDualityBound(const Problem& p, const VariableBounds& bounds, const Vector& y, const Vector& z,
                        bool withObjective, Vector& zWork) {
    if (!y.allFinite() || !z.allFinite()) return -kInf;
    const int n = p.numVariables();
    for (int j = 0; j < n; ++j)
        if (bounds.lo[j] > bounds.hi[j]) return kInf;  // the box itself is empty (bounds carry slack)
    zWork = z;
    repairDual(p.cones, zWork);
    double sum = 0, sumAbs = 0;
    long terms = 0;
    for (int i = 0; i < p.numEqualities(); ++i) {
        const double t = -p.b[i] * y[i];
        sum += t;
        sumAbs += std::abs(t);
    }
    for (int i = 0; i < p.numConeRows(); ++i) {
        const double t = -p.h[i] * zWork[i];
        sum += t;
        sumAbs += std::abs(t);
    }
    terms += p.numEqualities() + p.numConeRows();
    const bool hasA = p.A.rows() > 0;
    for (int j = 0; j < n; ++j) {
        double r = withObjective ? p.c[j] : 0.0;
        double rAbs = std::abs(r);
        long k = 1;
        if (hasA)
            for (int q = p.A.outerIndexPtr()[j]; q < p.A.outerIndexPtr()[j + 1]; ++q, ++k) {
                const double t = p.A.valuePtr()[q] * y[p.A.innerIndexPtr()[q]];
                r += t;
                rAbs += std::abs(t);
            }
        for (int q = p.G.outerIndexPtr()[j]; q < p.G.outerIndexPtr()[j + 1]; ++q, ++k) {
            const double t = p.G.valuePtr()[q] * zWork[p.G.innerIndexPtr()[q]];
            r += t;
            rAbs += std::abs(t);
        }
        const double e = gammaK(k) * rAbs;
        double t = boxMin(r - e, r + e, bounds.lo[j], bounds.hi[j]);
        // A residual of the sign that needs the far bound can instead be absorbed by the dual of the
        // near bound's singleton row, if that dual is large enough: the column then contributes r·q.
        bool absorb = false;
        double q = 0;
        if (r - e < 0 && bounds.loRow[j] >= 0 && e - r <= bounds.loG[j] * zWork[bounds.loRow[j]] * (1 - 8 * kEps)) {
            absorb = true;
            q = bounds.loQ[j];
        } else if (r + e > 0 && bounds.hiRow[j] >= 0 &&
                   r + e <= bounds.hiG[j] * zWork[bounds.hiRow[j]] * (1 - 8 * kEps)) {
            absorb = true;
            q = bounds.hiQ[j];
        }
        if (absorb)
            t = std::max(t, std::min((r - e) * q, (r + e) * q) - (std::abs(r) + e) * std::abs(q) * 4 * kEps);
        if (t == -kInf || std::isnan(t)) return -kInf;
        sum += t;
        sumAbs += std::abs(t);
        ++terms;
    }
    const double bound = sum - gammaK(terms) * sumAbs - std::numeric_limits<double>::denorm_min();
    return std::isnan(bound) ? -kInf : bound;
}

namespace {

/// The free functions' common preamble: a validated, compressed copy and the dual's sizes checked.
Problem preparedCopy(const Problem& problem, const Vector& y, const Vector& z) {
    problem.validate();
    if (y.size() != problem.numEqualities() || z.size() != problem.numConeRows())
        CV_Error(cv::Error::StsBadArg, cv::format("dual point: y has %d entries (expected %d), z has %d (expected %d)",
                                                  int(y.size()), problem.numEqualities(), int(z.size()),
                                                  problem.numConeRows()));
    Problem p = problem;
    p.A.makeCompressed();
    p.G.makeCompressed();
    if (p.A.rows() == 0) p.A.resize(0, p.numVariables());
    return p;
}

}  // namespace

double certifiedLowerBound(const Problem& problem, const Vector& y, const Vector& z) {
    const Problem p = preparedCopy(problem, y, z);
    Vector work;
    return weakDualityBound(p, collectBounds(p), y, z, true, work);
}

bool checkInfeasibilityCertificate(const Problem& problem, const Vector& y, const Vector& z) {
    const Problem p = preparedCopy(problem, y, z);
    Vector work;
    return weakDualityBound(p, collectBounds(p), y, z, false, work) > 0;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
