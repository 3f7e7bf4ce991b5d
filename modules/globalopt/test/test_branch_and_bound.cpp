// The branch-and-bound core (src/bnb/branch_and_bound.hpp, gamma_init.hpp) on triangulation programs:
// the γ-box holds every point of the γ-region (dense sampling), the certified cost is never beaten by a
// multi-start local search and the bound never exceeds it, maxReprojError restricts, bad input throws.
#include "test_rng.hpp"
#include "triangulation_scenes.hpp"

#include "bnb/branch_and_bound.hpp"
#include "bnb/gamma_init.hpp"
#include "polish/gauss_newton.hpp"
#include "polish/ipopt_polish.hpp"
#include "problems/linear_triangulation.hpp"
#include "problems/triangulate_point.hpp"

#include <gtest/gtest.h>

namespace {

using namespace cv::globalopt;
using namespace cv::globalopt::problems;
using namespace globalopt_test;

double ratioNorm(Norm norm, const Eigen::VectorXd& e) { return norm == Norm::L1_L1 ? e.lpNorm<1>() : e.norm(); }

// Every term's ratio ≤ rho and the inequalities hold.
bool inRegion(const bnb::FractionalProgram& P, const Eigen::VectorXd& y, double rho) {
    if (!bnb::satisfiesInequalities(P, y))
        return false;
    for (const bnb::Term& t : P.terms) {
        const double g = bnb::denominator(t, y);
        if (!(g > 0) || !(ratioNorm(P.norm, bnb::numerator(t, y)) <= rho * g))
            return false;
    }
    return true;
}

TEST(Globalopt_BranchAndBound, GammaBoxHoldsEverySampledRegionPoint) {
    TestRng rng;
    int inside = 0;
    for (int trial = 0; trial < 24; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 8), rng.uniform(0.5, 5));
        const Norm norm = kNorms[trial % 3];
        Eigen::Vector4d X = triangulateDLT(s.P, s.uv);
        if (X[3] < 0)
            X = -X;
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, norm, X);
        const double rho = norm == Norm::L2_L2 ? 1.0 : 1.0;  // the incumbent costs 1 in program units
        Eigen::VectorXd scale(tp.program.numTerms());
        for (int i = 0; i < scale.size(); ++i)
            scale[i] = tp.program.terms[i].convex ? 1.0 : bnb::denominator(tp.program.terms[i], tp.yIncumbent);
        const bnb::BranchingSet set = bnb::chooseBranchingSet(tp.program, scale);
        bnb::SolveCounters counters;
        const bnb::GammaResult g = bnb::gammaInitialBox(tp.program, set, rho, tp.yIncumbent, counters);
        ASSERT_EQ(g.status, bnb::GammaStatus::OK) << g.message;
        // Sample around the incumbent at many scales (the region is a few units wide in the chart).
        for (int k = 0; k < 4000; ++k) {
            const double radius = std::pow(10.0, rng.uniform(-3, 1));
            const Eigen::VectorXd y = radius * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
            if (!inRegion(tp.program, y, rho))
                continue;
            ++inside;
            for (int c = 0; c < 3; ++c) {
                EXPECT_GE(y[c], g.box.xlo[c]);
                EXPECT_LE(y[c], g.box.xhi[c]);
            }
            for (int i = 0; i < tp.program.numTerms(); ++i) {
                if (tp.program.terms[i].convex)
                    continue;
                const double gi = bnb::denominator(tp.program.terms[i], y);
                EXPECT_GE(gi, g.box.L[i]) << "term " << i;
                EXPECT_LE(gi, g.box.U[i]) << "term " << i;
            }
        }
    }
    EXPECT_GT(inside, 1000);  // the sampling really probed the regions
}

// The best of `starts` local solves from random points around the truth (chart coordinates).
double multiStart(const TriangulationProgram& tp, TestRng& rng, int starts) {
    double best = bnb::cost(tp.program, tp.yIncumbent);
    for (int k = 0; k < starts; ++k) {
        const Eigen::VectorXd y0 = std::pow(10.0, rng.uniform(-2, 0.5)) *
                                   Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
        if (!std::isfinite(bnb::cost(tp.program, y0)))
            continue;
        const polish::PolishResult r = tp.program.norm == Norm::L2_L2 ? polish::polishGaussNewton(tp.program, y0)
                                                                      : polish::polishIpopt(tp.program, y0);
        best = std::min(best, r.cost);
    }
    return best * tp.costScale;
}

TEST(Globalopt_BranchAndBound, NeverBeatenByMultiStartAndBoundBelowIt) {
    TestRng rng;
    int certified = 0, total = 0;
    for (Norm norm : kNorms) {
        const int instances = norm == Norm::L2_L2 ? 20 : 6;
        for (int trial = 0; trial < instances; ++trial) {
            const Scene s = randomScene(rng, rng.integer(3, 10), rng.uniform(0.5, 8));
            Params params;
            params.norm = static_cast<ErrorNorm>(norm);
            const PointSolution sol = triangulatePoint(s.P, s.uv, params);
            ASSERT_NE(sol.status, STATUS_INVALID_INPUT) << sol.message;
            ++total;
            certified += sol.status == STATUS_OPTIMAL;
            const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, norm, sol.X);
            const double best = multiStart(tp, rng, norm == Norm::L2_L2 ? 60 : 25);
            const double tol = std::max(params.absTol, params.relTol * sol.cost);
            EXPECT_LE(sol.cost, best + tol) << "norm " << int(norm) << " trial " << trial;
            EXPECT_LE(sol.lowerBound, best * (1 + 1e-9) + 1e-12) << "norm " << int(norm) << " trial " << trial;
            EXPECT_LE(sol.lowerBound, sol.cost);
            EXPECT_NEAR(sol.cost, directCost(s, sol.X, norm), 1e-9 * (1 + sol.cost));
        }
    }
    EXPECT_EQ(certified, total);
}

TEST(Globalopt_BranchAndBound, MaxReprojErrorRestrictsTheRegion) {
    TestRng rng;
    int infeasible = 0, restricted = 0;
    for (int trial = 0; trial < 10; ++trial) {
        Scene s = randomScene(rng, 5, 0.5);
        s.uv[trial % 5] += Eigen::Vector2d(40, -30);  // one outlier
        Params params;
        params.maxReprojError = trial < 5 ? 3.0 : 80.0;
        const PointSolution sol = triangulatePoint(s.P, s.uv, params);
        if (sol.status == STATUS_INFEASIBLE) {
            ++infeasible;
            EXPECT_EQ(sol.lowerBound, std::numeric_limits<double>::infinity());
            continue;
        }
        ASSERT_EQ(sol.status, STATUS_OPTIMAL) << sol.message;
        ++restricted;
        for (size_t i = 0; i < s.P.size(); ++i)
            EXPECT_LE((project(s.P[i], sol.X) - s.uv[i]).norm(), params.maxReprojError * (1 + 1e-9));
    }
    EXPECT_GE(infeasible, 3);  // a 50 px outlier cannot be explained within 3 px
    EXPECT_GE(restricted, 5);  // within 80 px it can
}

TEST(Globalopt_BranchAndBound, BadStartThrows) {
    TestRng rng;
    const Scene s = randomScene(rng, 3, 1.0);
    const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, s.truth);
    expectThrowNaming([&] { bnb::branchAndBound(tp.program, Eigen::VectorXd::Zero(2)); }, "x0");
    Eigen::VectorXd far = Eigen::Vector3d(1e8, 1e8, 1e8);  // not in front (or X₄ < 0)
    if (!std::isfinite(bnb::cost(tp.program, far)))
        expectThrowNaming([&] { bnb::branchAndBound(tp.program, far); }, "x0");
    bnb::BnbOptions o;
    o.alpha = 0.7;
    expectThrowNaming([&] { bnb::branchAndBound(tp.program, tp.yIncumbent, o); }, "alpha");
}

TEST(Globalopt_BranchAndBound, RelaxationKindsAllCertify) {
    TestRng rng;
    for (int trial = 0; trial < 6; ++trial) {
        const Scene s = randomScene(rng, rng.integer(3, 6), 2.0);
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, triangulateDLT(s.P, s.uv).cwiseProduct(Eigen::Vector4d::Constant(triangulateDLT(s.P, s.uv)[3] < 0 ? -1.0 : 1.0)));
        double costs[3];
        int k = 0;
        for (bnb::RelaxationKind kind :
             {bnb::RelaxationKind::SECANT, bnb::RelaxationKind::ENVELOPE, bnb::RelaxationKind::LINEAR}) {
            bnb::BnbOptions o;
            o.autoKind = false;
            o.kind = kind;
            const bnb::BnbResult r = bnb::branchAndBound(tp.program, tp.yIncumbent, o);
            EXPECT_EQ(r.status, STATUS_OPTIMAL) << int(kind) << ": " << r.message;
            EXPECT_LE(r.lowerBound, r.cost);
            costs[k++] = r.cost;
        }
        // Each is within tolerance of the others' optimum.
        const double lo = std::min({costs[0], costs[1], costs[2]});
        for (double c : costs)
            EXPECT_LE(c, lo * 1.0101 + 1e-12);
    }
}

}  // namespace
