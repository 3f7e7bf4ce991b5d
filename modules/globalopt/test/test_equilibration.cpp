// Ruiz equilibration (src/conic/equilibration.hpp) against the sweeps written out column by column:
// the norms of a run of long columns with one row pattern (resection's shared unknowns) are taken
// row by row, and the scalings must be the same bits.
#include "conic/cones.hpp"
#include "conic/equilibration.hpp"
#include "test_rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using cv::globalopt::conic::ConeSet;
using cv::globalopt::conic::Equilibration;
using cv::globalopt::conic::SparseMatrix;
using cv::globalopt::conic::Vector;

/// The sweeps of Equilibration::compute, one column at a time.
void referenceRuiz(const SparseMatrix& A, const SparseMatrix& G, const Vector& c, const ConeSet& cones,
                   int iterations, Vector& D, Vector& EA, Vector& EG, double& sigma) {
    auto clamp = [](double v) { return std::min(1e2, std::max(1e-2, v)); };
    D = Vector::Ones(G.cols());
    EA = Vector::Ones(A.rows());
    EG = Vector::Ones(G.rows());
    for (int it = 0; it < iterations; ++it) {
        Vector col = Vector::Zero(G.cols()), rowA = Vector::Zero(A.rows()), rowG = Vector::Zero(G.rows());
        for (const auto* m : {&A, &G}) {
            const Vector& E = m == &A ? EA : EG;
            Vector& row = m == &A ? rowA : rowG;
            for (int j = 0; j < m->outerSize(); ++j)
                for (SparseMatrix::InnerIterator e(*m, j); e; ++e) {
                    const double v = std::abs(e.value()) * E[e.row()] * D[j];
                    col[j] = std::max(col[j], v);
                    row[e.row()] = std::max(row[e.row()], v);
                }
        }
        auto rescale = [&](Vector& scale, const Vector& norm) {
            for (Eigen::Index i = 0; i < scale.size(); ++i)
                if (norm[i] > 0) scale[i] = clamp(scale[i] / std::sqrt(norm[i]));
        };
        rescale(D, col);
        rescale(EA, rowA);
        rescale(EG, rowG);
        for (int k = 0; k < cones.numSoc(); ++k) {
            const double mean = EG.segment(cones.socStart(k), cones.socSize(k)).mean();
            EG.segment(cones.socStart(k), cones.socSize(k)).setConstant(mean);
        }
    }
    const double cmax = (D.array() * c.array()).abs().maxCoeff();
    sigma = cmax > 0 ? clamp(1 / cmax) : 1.0;
}

TEST(SocpEquilibration, SameRowColumnsGiveTheBitsOfColumnByColumn) {
    globalopt_test::TestRng rng;
    // 60 orthant rows and 30 cones of sizes 3 and 4; columns: a run of 7 with one pattern of 83
    // rows (odd: the vector loop's remainder), a run of 2 with another, one long column alone,
    // then short columns; A: 5 rows touching some columns.
    std::vector<int> socSizes;
    int m = 60;
    for (int k = 0; k < 30; ++k) socSizes.push_back(k % 2 ? 3 : 4), m += socSizes.back();
    const ConeSet cones(60, socSizes);
    const int n = 7 + 2 + 1 + 20;
    std::vector<Eigen::Triplet<double>> g, a;
    auto value = [&]() { return rng.sign() * std::pow(10.0, rng.uniform(-3, 3)); };
    auto longPattern = [&](int count) {
        std::vector<int> rows;
        for (int i = 0; i < m; ++i) rows.push_back(i);
        for (int i = m - 1; i > 0; --i)
            std::swap(rows[i], rows[static_cast<int>(rng.uniform(0, i + 1)) % (i + 1)]);
        rows.resize(count);
        std::sort(rows.begin(), rows.end());
        return rows;
    };
    const std::vector<int> p1 = longPattern(83), p2 = longPattern(70), p3 = longPattern(90);
    for (int j = 0; j < 7; ++j)
        for (int i : p1) g.emplace_back(i, j, value());
    for (int j = 7; j < 9; ++j)
        for (int i : p2) g.emplace_back(i, j, value());
    for (int i : p3) g.emplace_back(i, 9, value());
    for (int j = 10; j < n; ++j)
        for (int q = 0; q < 6; ++q) g.emplace_back(static_cast<int>(rng.uniform(0, m)) % m, j, value());
    for (int i = 0; i < 5; ++i)
        for (int q = 0; q < 4; ++q) a.emplace_back(i, static_cast<int>(rng.uniform(0, n)) % n, value());
    SparseMatrix G(m, n), A(5, n);
    G.setFromTriplets(g.begin(), g.end());
    A.setFromTriplets(a.begin(), a.end());
    G.makeCompressed();
    A.makeCompressed();
    Vector c(n);
    for (int j = 0; j < n; ++j) c[j] = value();

    Equilibration eq;
    eq.compute(A, G, c, cones, 10);
    Vector D, EA, EG;
    double sigma = 0;
    referenceRuiz(A, G, c, cones, 10, D, EA, EG, sigma);
    EXPECT_TRUE(eq.D == D);
    EXPECT_TRUE(eq.EA == EA);
    EXPECT_TRUE(eq.EG == EG);
    EXPECT_EQ(eq.sigma, sigma);
    EXPECT_GT((D.array() - 1).abs().maxCoeff(), 0.1) << "the scalings did not move: a test of nothing";
}

}  // namespace
