#include "equilibration.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace cv {
namespace globalopt {
namespace conic {

namespace {

constexpr double kMinScale = 1e-2, kMaxScale = 1e2;

double clampScale(double v) { return std::min(kMaxScale, std::max(kMinScale, v)); }

/// The norms of a run of consecutive columns with one row pattern (j0 … j0 + count − 1, count ≤
/// kMaxSameRows; resection's shared unknowns, each with every term's rows), one pass down the rows:
/// per row the maximum over the run, per column over the rows, of the same products |m|·e_i·d_j as
/// column by column (maxima are exact and order-free: the same norms). Four rows at a time in
/// vectors where there is AVX. The setup of resection from 20 points on took 8–11 % less.
constexpr int kMaxSameRows = 16;
/// Columns of more entries are long (a shared unknown's), and worth a run of their own.
constexpr int kLongColumn = 64;

void sameRowsNorms(const SparseMatrix& M, int j0, int count, const double* e, const Vector& D, double* col,
                   double* row) {
    const int* colStart = M.outerIndexPtr();
    const int* rows = M.innerIndexPtr() + colStart[j0];
    const int len = colStart[j0 + 1] - colStart[j0];
    const double* val[kMaxSameRows];
    double d[kMaxSameRows], cmax[kMaxSameRows];
    for (int u = 0; u < count; ++u) {
        val[u] = M.valuePtr() + colStart[j0 + u];
        d[u] = D[j0 + u];
        cmax[u] = col[j0 + u];
    }
    int k = 0;
#if defined(__AVX__)
    __m256d cmaxV[kMaxSameRows];
    for (int u = 0; u < count; ++u) cmaxV[u] = _mm256_setzero_pd();
    const __m256d absMask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    for (; k + 4 <= len; k += 4) {
        const int i0 = rows[k], i1 = rows[k + 1], i2 = rows[k + 2], i3 = rows[k + 3];
        const __m256d ev = _mm256_setr_pd(e[i0], e[i1], e[i2], e[i3]);
        __m256d rmax = _mm256_setzero_pd();
        for (int u = 0; u < count; ++u) {
            const __m256d a = _mm256_and_pd(_mm256_loadu_pd(val[u] + k), absMask);
            const __m256d v = _mm256_mul_pd(_mm256_mul_pd(a, ev), _mm256_set1_pd(d[u]));
            cmaxV[u] = _mm256_max_pd(cmaxV[u], v);
            rmax = _mm256_max_pd(rmax, v);
        }
        alignas(32) double r[4];
        _mm256_store_pd(r, rmax);
        row[i0] = std::max(row[i0], r[0]);
        row[i1] = std::max(row[i1], r[1]);
        row[i2] = std::max(row[i2], r[2]);
        row[i3] = std::max(row[i3], r[3]);
    }
    for (int u = 0; u < count; ++u) {
        alignas(32) double c[4];
        _mm256_store_pd(c, cmaxV[u]);
        cmax[u] = std::max(std::max(cmax[u], std::max(c[0], c[1])), std::max(c[2], c[3]));
    }
#endif
    for (; k < len; ++k) {
        const int i = rows[k];
        double rmax = row[i];
        for (int u = 0; u < count; ++u) {
            const double v = std::abs(val[u][k]) * e[i] * d[u];
            cmax[u] = std::max(cmax[u], v);
            rmax = std::max(rmax, v);
        }
        row[i] = rmax;
    }
    for (int u = 0; u < count; ++u) col[j0 + u] = cmax[u];
}

/// The runs of sameRowsNorms in M: (first column, count) of each run of at least two consecutive
/// long columns (more than kLongColumn entries) with one row pattern.
void sameRowsRuns(const SparseMatrix& M, std::vector<std::pair<int, int>>& runs) {
    runs.clear();
    const int* colStart = M.outerIndexPtr();
    const int* rows = M.innerIndexPtr();
    for (int j = 0; j < M.outerSize();) {
        const int len = colStart[j + 1] - colStart[j];
        int end = j + 1;
        if (len > kLongColumn)
            while (end < M.outerSize() && end - j < kMaxSameRows &&
                   colStart[end + 1] - colStart[end] == len &&
                   std::equal(rows + colStart[j], rows + colStart[j + 1], rows + colStart[end]))
                ++end;
        if (end - j >= 2) runs.emplace_back(j, end - j);
        j = end;
    }
}

/// Running ∞-norms of the rows and columns of diag(E) M diag(D) (col: M.cols(), row: M.rows()),
/// the runs of sameRowsRuns by sameRowsNorms.
void norms(const SparseMatrix& M, const Vector& E, const Vector& D, double* col, double* row,
           const std::vector<std::pair<int, int>>& runs) {
    // Maxima are exact and order-free: the column's runs as four partial maxima (the long columns of
    // the shared unknowns would otherwise be one chain of dependent max operations).
    const int* colStart = M.outerIndexPtr();
    const int* rowIndex = M.innerIndexPtr();
    const double* val = M.valuePtr();
    const double* e = E.data();
    double* r = row;
    auto run = runs.begin();
    for (int j = 0; j < M.outerSize(); ++j) {
        if (run != runs.end() && run->first == j) {
            sameRowsNorms(M, j, run->second, e, D, col, row);
            j += run->second - 1;
            ++run;
            continue;
        }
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
    if (iterations > 0) {
        sameRowsRuns(A, runsA);
        sameRowsRuns(G, runsG);
    }
    for (int it = 0; it < iterations; ++it) {
        work.setZero();
        norms(A, EA, D, col, rowA, runsA);
        norms(G, EG, D, col, rowG, runsG);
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
