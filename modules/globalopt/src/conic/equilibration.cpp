#include "equilibration.hpp"

#include <algorithm>
#include <cmath>

namespace cv {
namespace globalopt {
namespace conic {

namespace {

constexpr double kMinScale = 1e-2, kMaxScale = 1e2;

double clampScale(double v) { return std::min(kMaxScale, std::max(kMinScale, v)); }

/// Running ∞-norms of the rows and columns of diag(E) M diag(D) (col: M.cols(), row: M.rows()).
void norms(const SparseMatrix& M, const Vector& E, const Vector& D, double* col, double* row) {
    // Maxima are exact and order-free: the column's runs as four partial maxima (the long columns of
    // the shared unknowns would otherwise be one chain of dependent max operations).
    const int* colStart = M.outerIndexPtr();
    const int* rowIndex = M.innerIndexPtr();
    const double* val = M.valuePtr();
    const double* e = E.data();
    double* r = row;
    for (int j = 0; j < M.outerSize(); ++j) {
        const double dj = D[j];
        double c0 = col[j], c1 = 0, c2 = 0, c3 = 0;  // in registers: through col it could alias row
        int k = colStart[j];
        const int end = colStart[j + 1];
        for (; k + 4 <= end; k += 4) {
            const int i0 = rowIndex[k], i1 = rowIndex[k + 1], i2 = rowIndex[k + 2], i3 = rowIndex[k + 3];
            const double v0 = std::abs(val[k]) * e[i0] * dj, v1 = std::abs(val[k + 1]) * e[i1] * dj,
                         v2 = std::abs(val[k + 2]) * e[i2] * dj, v3 = std::abs(val[k + 3]) * e[i3] * dj;
            c0 = std::max(c0, v0);
            c1 = std::max(c1, v1);
            c2 = std::max(c2, v2);
            c3 = std::max(c3, v3);
            r[i0] = std::max(r[i0], v0);
            r[i1] = std::max(r[i1], v1);
            r[i2] = std::max(r[i2], v2);
            r[i3] = std::max(r[i3], v3);
        }
        for (; k < end; ++k) {
            const int i = rowIndex[k];
            const double v = std::abs(val[k]) * e[i] * dj;
            c0 = std::max(c0, v);
            r[i] = std::max(r[i], v);
        }
        col[j] = std::max(std::max(c0, c1), std::max(c2, c3));
    }
}

/// scale ← clamp(scale / √norm) where norm > 0 (an empty row or column keeps its scale). Written
/// without a branch, every entry's quotient computed and the kept ones selected, so that the
/// compiler vectorises the square roots and divisions (built with -fno-math-errno, see
/// CMakeLists.txt): they were most of the sweep's time, one at a time on the divider.
void rescale(Vector& scale, const double* norm) {
    double* sc = scale.data();
    const double* nr = norm;
    for (Eigen::Index i = 0; i < scale.size(); ++i) {
        const double v = clampScale(sc[i] / std::sqrt(nr[i]));
        sc[i] = nr[i] > 0 ? v : sc[i];
    }
}

}  // namespace

void Equilibration::compute(const SparseMatrix& A, const SparseMatrix& G, const Vector& c, const ConeSet& cones,
                            int iterations) {
    const Eigen::Index n = G.cols();
    D = Vector::Ones(n);
    EA = Vector::Ones(A.rows());
    EG = Vector::Ones(G.rows());
    sigma = 1;
    // The norms of the columns, of A's rows and of G's rows, one after another in one vector.
    work.resize(n + A.rows() + G.rows());
    double* col = work.data();
    double* rowA = col + n;
    double* rowG = rowA + A.rows();
    for (int it = 0; it < iterations; ++it) {
        work.setZero();
        norms(A, EA, D, col, rowA);
        norms(G, EG, D, col, rowG);
        rescale(D, col);
        rescale(EA, rowA);
        rescale(EG, rowG);
        // one factor per second-order cone (its mean), so that the cone is preserved
        for (int k = 0; k < cones.numSoc(); ++k) {
            const int o = cones.socStart(k), d = cones.socSize(k);
            const double mean = EG.segment(o, d).mean();
            EG.segment(o, d).setConstant(mean);
        }
    }
    if (iterations > 0) {
        const double cmax = (D.array() * c.array()).abs().maxCoeff();
        sigma = cmax > 0 ? clampScale(1 / cmax) : 1.0;
    }
}

void Equilibration::scaleMatrix(SparseMatrix& M, const Vector& rowScale) const {
    for (int j = 0; j < M.outerSize(); ++j)
        for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k)
            M.valuePtr()[k] *= rowScale[M.innerIndexPtr()[k]] * D[j];
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
