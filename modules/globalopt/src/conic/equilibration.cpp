#include "equilibration.hpp"

#include <algorithm>
#include <cmath>

namespace cv {
namespace globalopt {
namespace conic {

namespace {

constexpr double kMinScale = 1e-2, kMaxScale = 1e2;

double clampScale(double v) { return std::min(kMaxScale, std::max(kMinScale, v)); }

/// Running ∞-norms of the rows and columns of diag(E) M diag(D).
void norms(const SparseMatrix& M, const Vector& E, const Vector& D, Vector& col, Vector& row) {
    for (int j = 0; j < M.outerSize(); ++j) {
        const double dj = D[j];
        double cj = col[j];  // in a register: through col it could alias row
        for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k) {
            const int i = M.innerIndexPtr()[k];
            const double v = std::abs(M.valuePtr()[k]) * E[i] * dj;
            cj = std::max(cj, v);
            row[i] = std::max(row[i], v);
        }
        col[j] = cj;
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
    Vector col(n), rowA(A.rows()), rowG(G.rows());
    for (int it = 0; it < iterations; ++it) {
        col.setZero();
        rowA.setZero();
        rowG.setZero();
        norms(A, EA, D, col, rowA);
        norms(G, EG, D, col, rowG);
        for (Eigen::Index j = 0; j < n; ++j)
            if (col[j] > 0) D[j] = clampScale(D[j] / std::sqrt(col[j]));
        for (Eigen::Index i = 0; i < rowA.size(); ++i)
            if (rowA[i] > 0) EA[i] = clampScale(EA[i] / std::sqrt(rowA[i]));
        for (Eigen::Index i = 0; i < rowG.size(); ++i)
            if (rowG[i] > 0) EG[i] = clampScale(EG[i] / std::sqrt(rowG[i]));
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
