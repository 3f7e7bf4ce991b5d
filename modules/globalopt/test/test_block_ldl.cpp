// BlockLdl (the arrow-structured LDLᵀ of the KKT system) against a dense solve: with the full
// coupling W and with the low-rank coupling it switches to when each term's coupling rows are
// multiples of a few rows (block_ldl.hpp). And the shared set of small arrow problems
// (kkt_order.hpp).
#include "conic/block_ldl.hpp"
#include "conic/kkt_order.hpp"
#include "test_rng.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace {

using cv::globalopt::conic::BlockLdl;

/// A quasi-definite arrow matrix: `terms` components of 3 positive and 5 negative nodes, each
/// followed by two single negative nodes that see only the shared block (a denominator's bounds),
/// then s positive shared nodes. The coupling rows of a term are multiples of `rank` random rows
/// (rank 0: every row random).
struct Arrow {
    Eigen::MatrixXd K;
    std::vector<int> sign;
    int s = 0;
};

Arrow makeArrow(globalopt_test::TestRng& rng, int terms, int s, int rank) {
    auto u = [&]() { return rng.uniform(-1, 1); };
    auto pos = [&]() { return rng.uniform(0.5, 2); };
    const int per = 10, n = terms * per + s;
    Arrow a;
    a.s = s;
    a.K.setZero(n, n);
    a.sign.assign(n, -1);
    const int sh = terms * per;
    for (int t = 0; t < terms; ++t) {
        const int o = t * per;
        Eigen::MatrixXd basis(std::max(rank, 1), s);
        for (int j = 0; j < basis.rows(); ++j)
            for (int i = 0; i < s; ++i) basis(j, i) = u();
        for (int i = 0; i < 3; ++i) a.K(o + i, o + i) = pos(), a.sign[o + i] = +1;
        for (int i = 3; i < per; ++i) a.K(o + i, o + i) = -pos();
        for (int zi = 3; zi < 8; ++zi)  // the cone rows of the term: two variables each
            for (int xi : {zi % 3, (zi + 1) % 3}) a.K(o + zi, o + xi) = a.K(o + xi, o + zi) = u();
        for (int zi = 3; zi < per; ++zi) {
            if (zi == 5) continue;  // a row without coupling
            Eigen::RowVectorXd row(s);
            if (rank == 0) {
                for (int i = 0; i < s; ++i) row(i) = u();
            } else {
                const int pick = std::min(rank - 1, static_cast<int>(rng.uniform(0, rank)));
                row = (zi >= 8 ? 1.0 : u()) * basis.row(zi >= 8 ? 0 : pick);
            }
            a.K.block(o + zi, sh, 1, s) = row;
            a.K.block(sh, o + zi, s, 1) = row.transpose();
        }
    }
    Eigen::MatrixXd Q(s, s);
    for (int i = 0; i < s; ++i)
        for (int j = 0; j < s; ++j) Q(i, j) = 0.3 * u();
    a.K.bottomRightCorner(s, s) = Q * Q.transpose() + Eigen::MatrixXd::Identity(s, s);
    for (int i = sh; i < n; ++i) a.sign[i] = +1;
    return a;
}

/// The upper triangle's pattern (CSC) and values of K.
void upperCsc(const Eigen::MatrixXd& K, std::vector<int>& colStart, std::vector<int>& rowIndex,
              std::vector<double>& values) {
    const int n = static_cast<int>(K.rows());
    colStart.assign(1, 0);
    rowIndex.clear();
    values.clear();
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i <= j; ++i)
            if (K(i, j) != 0 || i == j) rowIndex.push_back(i), values.push_back(K(i, j));
        colStart.push_back(static_cast<int>(rowIndex.size()));
    }
}

/// The largest relative error of solve() and solve2() against the dense solve; *lowRank: whether
/// the factor took the low-rank coupling.
double solveError(globalopt_test::TestRng& rng, int terms, int s, int rank, bool* lowRank) {
    SCOPED_TRACE(testing::Message() << terms << " terms, " << s << " shared, rank " << rank);
    const Arrow a = makeArrow(rng, terms, s, rank);
    std::vector<int> cp, ri;
    std::vector<double> kx;
    upperCsc(a.K, cp, ri, kx);
    const int n = static_cast<int>(a.K.rows());
    BlockLdl ldl;
    ldl.analyse(n, cp, ri, s);
    ldl.setCoupling(kx);
    EXPECT_EQ(0, ldl.factor(kx, a.sign, 1e-13, 1e-7));  // quasi-definite: no pivot replaced
    *lowRank = ldl.lowRankCoupling();
    Eigen::VectorXd b(n), b2(n);
    for (int i = 0; i < n; ++i) b(i) = rng.uniform(-1, 1), b2(i) = rng.uniform(-1, 1);
    const Eigen::VectorXd ref = a.K.partialPivLu().solve(b), ref2 = a.K.partialPivLu().solve(b2);
    Eigen::VectorXd x = b, y = b, y2 = b2;
    ldl.solve(x.data());
    ldl.solve2(y.data(), y2.data());
    // solve2 is two solves in one pass, exactly
    EXPECT_EQ(0, (x - y).lpNorm<Eigen::Infinity>());
    // the factor set aside and brought back is the same factor
    ldl.saveFactor();
    std::vector<double> other(kx);
    for (double& v : other) v *= 2;
    ldl.factor(other, a.sign, 1e-13, 1e-7);
    ldl.restoreFactor();
    Eigen::VectorXd z = b;
    ldl.solve(z.data());
    EXPECT_EQ(0, (x - z).lpNorm<Eigen::Infinity>());
    return std::max((x - ref).lpNorm<Eigen::Infinity>() / ref.lpNorm<Eigen::Infinity>(),
                    (y2 - ref2).lpNorm<Eigen::Infinity>() / ref2.lpNorm<Eigen::Infinity>());
}

TEST(SocpBlockLdl, LowRankCouplingSolvesLikeTheDenseMatrix) {
    // Each term's coupling rows are multiples of 3 rows against 11 shared unknowns (resection), so
    // the factor keeps V (3 wide) and the bases instead of W (11 wide).
    globalopt_test::TestRng rng;
    bool lowRank = false;
    for (int terms : {4, 30}) {
        EXPECT_LT(solveError(rng, terms, 11, 3, &lowRank), 1e-10);
        EXPECT_TRUE(lowRank) << terms << " terms";
        EXPECT_LT(solveError(rng, terms, 11, 0, &lowRank), 1e-10);
        EXPECT_FALSE(lowRank) << terms << " terms, generic rows";
    }
    EXPECT_LT(solveError(rng, 20, 11, 1, &lowRank), 1e-10);
    EXPECT_TRUE(lowRank);
    EXPECT_LT(solveError(rng, 20, 15, 2, &lowRank), 1e-10);
    EXPECT_TRUE(lowRank);
    EXPECT_LT(solveError(rng, 20, 3, 2, &lowRank), 1e-10);
    EXPECT_FALSE(lowRank);  // too few shared unknowns to gain
}

}  // namespace

namespace {

TEST(SocpKktOrder, ConeCouplingColumnsAreTheOnesReachingThreeConeBlocks) {
    // G (CSC) of 4 variables against 2 orthant rows and three SOC blocks of 3 rows (rows 2–4, 5–7,
    // 8–10): column 0 reaches all three blocks, column 1 two of them (twice each), column 2 one
    // block and the orthant, column 3 one block and both orthant rows (which do not count).
    const std::vector<int> colStart = {0, 3, 7, 9, 12};
    const std::vector<int> rowIndex = {2, 6, 9, 2, 3, 5, 7, 0, 4, 0, 1, 10};
    std::vector<int> socOfRow(11, -1);
    for (int i = 2; i < 11; ++i) socOfRow[i] = (i - 2) / 3;
    const std::vector<char> shared =
        cv::globalopt::conic::coneCouplingColumns(4, colStart.data(), rowIndex.data(), socOfRow, 20);
    ASSERT_EQ(20u, shared.size());
    EXPECT_EQ(1, shared[0]);
    EXPECT_EQ(0, shared[1]);
    EXPECT_EQ(0, shared[2]);
    EXPECT_EQ(0, shared[3]);
    for (int v = 4; v < 20; ++v) EXPECT_EQ(0, shared[v]) << v;
    // none at all: empty
    EXPECT_TRUE(cv::globalopt::conic::coneCouplingColumns(3, colStart.data() + 1, rowIndex.data(), socOfRow, 20)
                    .empty());
}

}  // namespace
