// The local polish of DESIGN.md §8 (src/polish/): finite-difference checks of the derivatives handed to
// Ipopt, Ipopt and the native Levenberg–Marquardt polish on random N-view triangulation programs
// (never worse than the start, the same local minimum, cheirality kept, a start at the optimum stays),
// the fallback to the start, bad input, and concurrent calls.
#include "test_rng.hpp"

#include "bnb/fractional_program.hpp"
#include "polish/cost_derivatives.hpp"
#include "polish/fractional_nlp.hpp"
#include "polish/gauss_newton.hpp"
#include "polish/ipopt_polish.hpp"
#include "polish/ray_search.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace cv::globalopt;
using namespace cv::globalopt::polish;
using bnb::FractionalProgram;
using bnb::Norm;
using globalopt_test::TestRng;

const Norm kNorms[] = {Norm::L2_L2, Norm::L2_L1, Norm::L1_L1};

Eigen::VectorXd randomVector(TestRng& rng, int n, double scale = 1.0) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i)
        v[i] = scale * rng.normal();
    return v;
}

// A generic program with d unknowns, a convex first term and random others, every g > 0 at `x`.
FractionalProgram randomProgram(TestRng& rng, Norm norm, const Eigen::VectorXd& x) {
    FractionalProgram p;
    p.d = static_cast<int>(x.size());
    p.norm = norm;
    const int n = rng.integer(2, 6);
    for (int i = 0; i < n; ++i) {
        bnb::Term t;
        const int m = rng.integer(1, 3);
        t.E = Eigen::MatrixXd(m, p.d);
        for (int r = 0; r < m; ++r)
            t.E.row(r) = randomVector(rng, p.d).transpose();
        t.e0 = randomVector(rng, m);
        t.convex = i == 0;
        if (!t.convex) {
            t.a = randomVector(rng, p.d, 0.3);
            t.a0 = rng.uniform(0.5, 2.0) - t.a.dot(x);  // g(x) ∈ [0.5, 2]
        }
        p.terms.push_back(t);
    }
    return p;
}

struct Triangulation {
    FractionalProgram program;
    Eigen::Vector3d truth;
    double pixel = 0;  ///< world distance that moves the point's projection by about one pixel
};

// n random cameras P = K[R|t] around the origin looking at it, a point near the origin, projections
// with 1 px noise; terms as in DESIGN.md §2 with X = (x, 1): e = (p1 − u p3, p2 − v p3)ᵀX, g = p3ᵀX.
Triangulation randomTriangulation(TestRng& rng, int n, Norm norm = Norm::L2_L2) {
    Triangulation tri;
    tri.truth = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    tri.program.d = 3;
    tri.program.norm = norm;
    double depthSum = 0, focalSum = 0;
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d C = Eigen::Vector3d(randomVector(rng, 3)).normalized() * rng.uniform(4, 8);
        const Eigen::Vector3d target(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
        const Eigen::Vector3d z = (target - C).normalized();
        const Eigen::Vector3d x = z.cross(Eigen::Vector3d(randomVector(rng, 3))).normalized();
        Eigen::Matrix3d R;
        R.row(0) = x.transpose();
        R.row(1) = z.cross(x).transpose();
        R.row(2) = z.transpose();
        const double f = rng.uniform(500, 1000);
        Eigen::Matrix3d K;
        K << f, 0, 320, 0, f, 240, 0, 0, 1;
        Eigen::Matrix<double, 3, 4> P;
        P.leftCols<3>() = K * R;
        P.col(3) = -K * R * C;
        const Eigen::Vector3d proj = P * tri.truth.homogeneous();
        const double u = proj[0] / proj[2] + rng.normal(), v = proj[1] / proj[2] + rng.normal();
        bnb::Term t;
        t.E.resize(2, 3);
        t.e0.resize(2);
        t.E.row(0) = P.block<1, 3>(0, 0) - u * P.block<1, 3>(2, 0);
        t.E.row(1) = P.block<1, 3>(1, 0) - v * P.block<1, 3>(2, 0);
        t.e0 << P(0, 3) - u * P(2, 3), P(1, 3) - v * P(2, 3);
        t.a = P.block<1, 3>(2, 0).transpose();
        t.a0 = P(2, 3);
        tri.program.terms.push_back(t);
        depthSum += proj[2];
        focalSum += f;
    }
    tri.pixel = depthSum / focalSum;
    return tri;
}

// A start about `pixels` px-equivalent from the true point.
Eigen::VectorXd perturbed(TestRng& rng, const Triangulation& tri, double pixels) {
    return tri.truth + Eigen::Vector3d(randomVector(rng, 3)).normalized() * (pixels * tri.pixel);
}

bool cheiral(const FractionalProgram& p, const Eigen::VectorXd& x) {
    for (const bnb::Term& t : p.terms)
        if (!t.convex && !(bnb::denominator(t, x) > 0))
            return false;
    return true;
}

void expectThrowsNaming(const std::function<void()>& f, const std::string& what) {
    try {
        f();
        ADD_FAILURE() << "no exception; expected one naming " << what;
    } catch (const cv::Exception& e) {
        EXPECT_NE(e.msg.find(what), std::string::npos) << e.msg;
    }
}

// ---- derivatives ------------------------------------------------------------------------------------

TEST(Globalopt_Polish, CostDerivativesMatchFiniteDifferences) {
    TestRng rng;
    for (Norm norm : kNorms)
        for (int trial = 0; trial < 40; ++trial) {
            const Eigen::VectorXd x = randomVector(rng, rng.integer(1, 6));
            const FractionalProgram p = randomProgram(rng, norm, x);
            const double eps = norm == Norm::L2_L2 ? 0.0 : 0.05;
            double f;
            Eigen::VectorXd grad;
            Eigen::MatrixXd hess;
            ASSERT_TRUE(evaluateCost(p, x, eps, &f, &grad, &hess));
            if (norm == Norm::L2_L2)
                EXPECT_NEAR(f, bnb::cost(p, x), 1e-12 * (1 + f));
            else  // smoothing adds at most ε per residual component / g
                EXPECT_GE(f, bnb::cost(p, x) - 1e-12 * (1 + f));
            EXPECT_LT((hess - hess.transpose()).norm(), 1e-12 * (1 + hess.norm()));
            const double h = 1e-6;
            for (int c = 0; c < p.d; ++c) {
                Eigen::VectorXd xp = x, xm = x;
                xp[c] += h;
                xm[c] -= h;
                double fp, fm;
                Eigen::VectorXd gp, gm;
                ASSERT_TRUE(evaluateCost(p, xp, eps, &fp, &gp, nullptr));
                ASSERT_TRUE(evaluateCost(p, xm, eps, &fm, &gm, nullptr));
                EXPECT_NEAR(grad[c], (fp - fm) / (2 * h), 1e-6 * (1 + std::abs(grad[c])))
                    << "norm " << int(norm) << " trial " << trial << " coordinate " << c;
                const Eigen::VectorXd column = (gp - gm) / (2 * h);
                EXPECT_LT((hess.col(c) - column).norm(), 1e-5 * (1 + hess.col(c).norm()))
                    << "norm " << int(norm) << " trial " << trial << " column " << c;
            }
        }
}

TEST(Globalopt_Polish, CostIsInfeasibleBehindACamera) {
    TestRng rng;
    const Eigen::VectorXd x = randomVector(rng, 3);
    FractionalProgram p = randomProgram(rng, Norm::L2_L2, x);
    p.terms.back().a0 -= bnb::denominator(p.terms.back(), x) + 0.1;  // g = −0.1 at x
    double f;
    EXPECT_FALSE(evaluateCost(p, x, 0.0, &f, nullptr, nullptr));
}

// What Ipopt actually receives: the TNLP's gradient, packed lower-triangular Hessian (times obj_factor)
// and sparse constraint Jacobian, against finite differences of its own eval_f, eval_grad_f and eval_g;
// for L1_L1 in the lifted unknowns (x, w).
TEST(Globalopt_Polish, IpoptProblemDerivativesMatchFiniteDifferences) {
    TestRng rng;
    for (Norm norm : kNorms)
        for (int trial = 0; trial < 20; ++trial) {
            const Eigen::VectorXd x = randomVector(rng, rng.integer(1, 5));
            const FractionalProgram p = randomProgram(rng, norm, x);
            Ipopt::SmartPtr<FractionalNlp> nlp = new FractionalNlp();
            const int mc = p.numTerms() - 1;  // the first term is convex
            nlp->reset(p, x, std::vector<double>(mc, 1e-6), norm == Norm::L2_L1 ? 0.05 : 0.0);
            Ipopt::Index n, m, nnzJ, nnzH;
            Ipopt::TNLP::IndexStyleEnum style;
            ASSERT_TRUE(nlp->get_nlp_info(n, m, nnzJ, nnzH, style));
            ASSERT_EQ(n, nlp->numVariables());
            ASSERT_EQ(m, nlp->numConstraints());
            ASSERT_EQ(n > p.d, norm == Norm::L1_L1);
            Eigen::VectorXd z(n);
            ASSERT_TRUE(nlp->get_starting_point(n, true, z.data(), false, nullptr, nullptr, m, false, nullptr));
            ASSERT_EQ(z.head(p.d), x);
            for (int c = p.d; c < n; ++c)
                z[c] += rng.uniform(0.1, 1.0);
            std::vector<Ipopt::Index> hr(nnzH), hc(nnzH), jr(nnzJ), jc(nnzJ);
            ASSERT_TRUE(nlp->eval_h(n, z.data(), true, 1.0, m, nullptr, true, nnzH, hr.data(), hc.data(), nullptr));
            ASSERT_TRUE(nlp->eval_jac_g(n, z.data(), true, m, nnzJ, jr.data(), jc.data(), nullptr));
            const double sigma = rng.uniform(0.5, 2.0);
            std::vector<double> hv(nnzH), jv(nnzJ), grad(n), lambda(m, 0.0);
            ASSERT_TRUE(nlp->eval_grad_f(n, z.data(), true, grad.data()));
            ASSERT_TRUE(nlp->eval_h(n, z.data(), false, sigma, m, lambda.data(), true, nnzH, nullptr, nullptr,
                                    hv.data()));
            ASSERT_TRUE(nlp->eval_jac_g(n, z.data(), false, m, nnzJ, nullptr, nullptr, jv.data()));
            Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n), J = Eigen::MatrixXd::Zero(m, n);
            for (int k = 0; k < nnzH; ++k) {
                ASSERT_GE(hr[k], hc[k]) << "Ipopt wants the lower triangle";
                ASSERT_EQ(H(hr[k], hc[k]), 0.0) << "duplicate Hessian entry";
                H(hr[k], hc[k]) = H(hc[k], hr[k]) = hv[k] / sigma;
            }
            for (int k = 0; k < nnzJ; ++k)
                J(jr[k], jc[k]) += jv[k];
            if (norm != Norm::L1_L1) {  // the objective is evaluateCost's
                double f;
                ASSERT_TRUE(nlp->eval_f(n, z.data(), true, f));
                double f2;
                ASSERT_TRUE(evaluateCost(p, x, norm == Norm::L2_L1 ? 0.05 : 0.0, &f2, nullptr, nullptr));
                EXPECT_EQ(f, f2);
            }
            const double h = 1e-6;
            for (int c = 0; c < n; ++c) {
                Eigen::VectorXd zp = z, zm = z;
                zp[c] += h;
                zm[c] -= h;
                double fp, fm;
                std::vector<double> gp(n), gm(n), cp(m), cm(m);
                ASSERT_TRUE(nlp->eval_f(n, zp.data(), true, fp));
                ASSERT_TRUE(nlp->eval_grad_f(n, zp.data(), false, gp.data()));
                ASSERT_TRUE(nlp->eval_g(n, zp.data(), false, m, cp.data()));
                ASSERT_TRUE(nlp->eval_f(n, zm.data(), true, fm));
                ASSERT_TRUE(nlp->eval_grad_f(n, zm.data(), false, gm.data()));
                ASSERT_TRUE(nlp->eval_g(n, zm.data(), false, m, cm.data()));
                EXPECT_NEAR(grad[c], (fp - fm) / (2 * h), 1e-6 * (1 + std::abs(grad[c])))
                    << "norm " << int(norm) << " trial " << trial << " coordinate " << c;
                for (int r = 0; r < n; ++r)
                    EXPECT_NEAR(H(r, c), (gp[r] - gm[r]) / (2 * h), 1e-5 * (1 + std::abs(H(r, c))))
                        << "norm " << int(norm) << " trial " << trial << " entry " << r << "," << c;
                for (int j = 0; j < m; ++j)
                    EXPECT_NEAR(J(j, c), (cp[j] - cm[j]) / (2 * h), 1e-7 * (1 + std::abs(J(j, c))))
                        << "norm " << int(norm) << " trial " << trial << " row " << j << " column " << c;
            }
        }
}

// ---- polish on triangulation ------------------------------------------------------------------------

TEST(Globalopt_Polish, BothPolishesReachTheSameMinimumOnTriangulation) {
    TestRng rng;
    for (int trial = 0; trial < 60; ++trial) {
        const int n = rng.integer(2, 10);
        const Triangulation tri = randomTriangulation(rng, n);
        const Eigen::VectorXd x0 = perturbed(rng, tri, rng.uniform(0.5, 3.0));
        const double c0 = bnb::cost(tri.program, x0);
        const PolishResult a = polishIpopt(tri.program, x0);
        const PolishResult b = polishGaussNewton(tri.program, x0);
        SCOPED_TRACE("trial " + std::to_string(trial) + ", " + std::to_string(n) + " views");
        for (const PolishResult* r : {&a, &b}) {
            EXPECT_TRUE(r->improved) << "status " << r->status;
            EXPECT_LE(r->cost, c0);
            EXPECT_EQ(r->cost, bnb::cost(tri.program, r->x));
            EXPECT_TRUE(cheiral(tri.program, r->x));
            EXPECT_GT(r->iterations, 0);
            EXPECT_GE(r->seconds, 0.0);
        }
        EXPECT_EQ(a.status, status::SOLVE_SUCCEEDED);
        EXPECT_NE(b.status, status::MAXIMUM_ITERATIONS_EXCEEDED);
        EXPECT_LE(std::abs(a.cost - b.cost), 1e-8 * std::max(a.cost, b.cost)) << a.cost << " vs " << b.cost;
        EXPECT_LT((a.x - b.x).norm(), 1e-4 * tri.pixel);
    }
}

// The native polish on the L1 norms (IRLS) reaches Ipopt's minimum (Ipopt: exact epigraph for L1_L1,
// ε-smoothed for L2_L1), judged by the true cost.
TEST(Globalopt_Polish, NativeIrlsReachesIpoptsMinimumOnL1Norms) {
    TestRng rng;
    for (Norm norm : {Norm::L2_L1, Norm::L1_L1})
        for (int trial = 0; trial < 40; ++trial) {
            const Triangulation tri = randomTriangulation(rng, rng.integer(2, 10), norm);
            const Eigen::VectorXd x0 = perturbed(rng, tri, rng.uniform(0.5, 3.0));
            const PolishResult a = polishIpopt(tri.program, x0);
            PolishOptions o;
            o.maxIterations = 1000;  // IRLS converges linearly at the kinks (measured: up to ~750 steps)
            const PolishResult b = polishGaussNewton(tri.program, x0, o);
            SCOPED_TRACE("norm " + std::to_string(int(norm)) + " trial " + std::to_string(trial));
            EXPECT_LE(b.cost, bnb::cost(tri.program, x0));
            EXPECT_EQ(b.cost, bnb::cost(tri.program, b.x));
            EXPECT_TRUE(cheiral(tri.program, b.x));
            EXPECT_LE(b.cost, a.cost * (1 + 1e-5) + 1e-12) << "IRLS " << b.cost << " vs Ipopt " << a.cost;
        }
}

// The least cost on the rays of a two-view program, by a scan of each whole ray (20 001 depths over
// ±50 around the point of the ray nearest the origin, the scene being within ~10) refined by golden
// section around the best sample — independent of where a polish starts.
double bestOnTheRays(const FractionalProgram& p) {
    double best = std::numeric_limits<double>::infinity();
    for (const bnb::Term& t : p.terms) {
        const Eigen::Vector3d dir = Eigen::Vector3d(t.E.row(0)).cross(Eigen::Vector3d(t.E.row(1))).normalized();
        const Eigen::Vector3d base = t.E.transpose() * (t.E * t.E.transpose()).inverse() * (-t.e0);
        auto at = [&](double s) { return bnb::cost(p, Eigen::VectorXd(base + s * dir)); };
        const int n = 20000;
        const double span = 50, step = 2 * span / n;
        int kBest = 0;
        double fBest = std::numeric_limits<double>::infinity();
        for (int k = 0; k <= n; ++k) {
            const double f = at(-span + step * k);
            if (f < fBest) fBest = f, kBest = k;
        }
        double lo = -span + step * (kBest - 1), hi = -span + step * (kBest + 1);
        const double phi = 0.5 * (std::sqrt(5.0) - 1);
        for (int it = 0; it < 200; ++it) {
            const double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
            if (at(a) < at(b))
                hi = b;
            else
                lo = a;
        }
        best = std::min({best, fBest, at(0.5 * (lo + hi))});
    }
    return best;
}

// Two views under L2_L1 or L1_L1: the minimum is a kink on one of the rays (one view's residual
// zero; the cost is a sum of two residual norms that move together along the epipolar geometry).
// From where IRLS stops short, the ray search reaches the scan's minimum; IRLS alone does not (so
// the test can tell).
TEST(Globalopt_Polish, RaySearchReachesTheKinkOfTwoViews) {
    TestRng rng;
    int irlsShort = 0;
    for (Norm norm : {Norm::L2_L1, Norm::L1_L1})
        for (int trial = 0; trial < 20; ++trial) {
            const Triangulation tri = randomTriangulation(rng, 2, norm);
            const Eigen::VectorXd x0 = perturbed(rng, tri, rng.uniform(0.5, 3.0));
            PolishOptions o;
            o.maxIterations = 20;
            const PolishResult a = polishGaussNewton(tri.program, x0, o);
            const PolishResult b = polishAlongRays(tri.program, a.x);
            const double oracle = bestOnTheRays(tri.program);
            SCOPED_TRACE("norm " + std::to_string(int(norm)) + " trial " + std::to_string(trial));
            EXPECT_LE(b.cost, a.cost);
            EXPECT_EQ(b.cost, bnb::cost(tri.program, b.x));
            EXPECT_TRUE(cheiral(tri.program, b.x));
            EXPECT_EQ(b.status, status::SOLVE_SUCCEEDED);
            EXPECT_LE(b.cost, oracle * (1 + 1e-10)) << "ray search " << b.cost << " vs scan " << oracle;
            irlsShort += a.cost > oracle * (1 + 1e-6);
        }
    EXPECT_GT(irlsShort, 0) << "IRLS stopped after 20 steps reached every kink: the test cannot tell";
}

// L2_L2 is smooth (no kink to look for), and only 3-unknown programs of 2-row terms have rays:
// anything else comes back as it went in.
TEST(Globalopt_Polish, RaySearchLeavesWhatHasNoRays) {
    TestRng rng;
    const Triangulation tri = randomTriangulation(rng, 3, Norm::L2_L2);
    const Eigen::VectorXd x0 = perturbed(rng, tri, 2.0);
    const PolishResult a = polishAlongRays(tri.program, x0);
    EXPECT_FALSE(a.improved);
    EXPECT_EQ(a.x, x0);
    const Eigen::VectorXd y(Eigen::VectorXd::Constant(4, 0.1));
    const FractionalProgram q = randomProgram(rng, Norm::L2_L1, y);
    const PolishResult b = polishAlongRays(q, y);
    EXPECT_FALSE(b.improved);
    EXPECT_EQ(b.x, y);
}

TEST(Globalopt_Polish, StartAtTheOptimumStaysThere) {
    TestRng rng;
    for (int trial = 0; trial < 30; ++trial) {
        const Triangulation tri = randomTriangulation(rng, rng.integer(2, 10));
        const PolishResult opt = polishGaussNewton(tri.program, perturbed(rng, tri, 1.0));
        ASSERT_TRUE(opt.improved);
        for (const PolishResult& r : {polishIpopt(tri.program, opt.x), polishGaussNewton(tri.program, opt.x)}) {
            EXPECT_LE(r.cost, opt.cost);
            EXPECT_GE(r.cost, opt.cost * (1 - 1e-10));
            EXPECT_LT((r.x - opt.x).norm(), 1e-5 * tri.pixel) << "trial " << trial;
            if (!r.improved)
                EXPECT_EQ(r.x, opt.x);
        }
    }
}

// The L1 norms are nonsmooth; Ipopt on the smoothed cost must still never end worse and should
// normally improve a start 1–3 px off.
TEST(Globalopt_Polish, IpoptImprovesTheL1NormsOnTriangulation) {
    TestRng rng;
    for (Norm norm : {Norm::L2_L1, Norm::L1_L1}) {
        int improved = 0;
        const int trials = 40;
        for (int trial = 0; trial < trials; ++trial) {
            const Triangulation tri = randomTriangulation(rng, rng.integer(2, 10), norm);
            const Eigen::VectorXd x0 = perturbed(rng, tri, rng.uniform(1.0, 3.0));
            const double c0 = bnb::cost(tri.program, x0);
            PolishOptions o;
            o.maxIterations = 200;  // L2_L1: Ipopt crosses the smoothed kink slowly (1 of 40 needs > 50)
            const PolishResult r = polishIpopt(tri.program, x0, o);
            EXPECT_LE(r.cost, c0);
            EXPECT_TRUE(cheiral(tri.program, r.x));
            EXPECT_EQ(r.cost, bnb::cost(tri.program, r.x));
            if (r.improved) {
                ++improved;
                // and it really is a local minimum: no coordinate step of a thousandth of a pixel helps
                for (int c = 0; c < 3; ++c)
                    for (double s : {-1e-3, 1e-3}) {
                        Eigen::VectorXd y = r.x;
                        y[c] += s * tri.pixel;
                        EXPECT_GE(bnb::cost(tri.program, y), r.cost * (1 - 1e-6)) << "status " << r.status << " it " << r.iterations
                            << "norm " << int(norm) << " trial " << trial;
                    }
            } else {
                EXPECT_EQ(r.x, x0);
            }
        }
        EXPECT_GE(improved, trials * 9 / 10) << "norm " << int(norm);
    }
}

// An iteration limit of 1 leaves both solvers far from converged: whatever they end at, the result is
// never worse than the start, and is the start itself when not improved.
TEST(Globalopt_Polish, NeverWorseThanTheStartWhenStoppedEarly) {
    TestRng rng;
    PolishOptions o;
    o.maxIterations = 1;
    int fallbacks = 0;
    for (Norm norm : kNorms)
        for (int trial = 0; trial < 30; ++trial) {
            const Triangulation tri = randomTriangulation(rng, rng.integer(2, 10), norm);
            const Eigen::VectorXd x0 = perturbed(rng, tri, rng.uniform(1.0, 20.0));
            const double c0 = bnb::cost(tri.program, x0);
            std::vector<PolishResult> results{polishIpopt(tri.program, x0, o), polishGaussNewton(tri.program, x0, o)};
            for (const PolishResult& r : results) {
                EXPECT_LE(r.cost, c0);
                EXPECT_EQ(r.improved, r.cost < c0);
                if (!r.improved) {
                    EXPECT_EQ(r.x, x0);
                    ++fallbacks;
                }
            }
        }
    RecordProperty("fallbacks", fallbacks);
}

TEST(Globalopt_Polish, KeepsCheiralityMarginOfTheStart) {
    // One unknown: the convex term pulls x to −5, the ratio term (g = x) to +∞ with cost 1/x²; the
    // constraint x ≥ b = minDenominator·(1 + |x0|) is what keeps the polish off g ≤ 0.
    FractionalProgram p;
    p.d = 1;
    p.norm = Norm::L2_L2;
    bnb::Term pull;
    pull.E = Eigen::MatrixXd::Constant(1, 1, 1.0);
    pull.e0 = Eigen::VectorXd::Constant(1, 5.0);
    pull.convex = true;
    bnb::Term ratio;
    ratio.E = Eigen::MatrixXd::Zero(1, 1);
    ratio.e0 = Eigen::VectorXd::Constant(1, 1e-3);
    ratio.a = Eigen::VectorXd::Constant(1, 1.0);
    ratio.a0 = 0;
    p.terms = {pull, ratio};
    PolishOptions o;
    o.minDenominator = 0.05;
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(1, 1.0);
    const double bound = o.minDenominator * 2;
    // cost(x) = (x+5)² + 1e-6/x² has its minimum on x > 0 near x ≈ 0.0139, below the bound 0.1.
    for (const PolishResult& r : {polishIpopt(p, x0, o), polishGaussNewton(p, x0, o)}) {
        EXPECT_TRUE(r.improved);
        EXPECT_GE(r.x[0], bound * (1 - 1e-6));
        EXPECT_NEAR(r.x[0], bound, 1e-3 * bound) << "status " << r.status << " it " << r.iterations;
        EXPECT_LT(r.cost, bnb::cost(p, x0));
    }
}

// ---- bad input, infeasible starts ---------------------------------------------------------------------

TEST(Globalopt_Polish, RejectsBadInput) {
    TestRng rng;
    const Triangulation tri = randomTriangulation(rng, 3);
    const Eigen::VectorXd good = perturbed(rng, tri, 1.0);
    using Fn = PolishResult (*)(const FractionalProgram&, const Eigen::VectorXd&, const PolishOptions&);
    for (Fn polishFn : {Fn(&polishIpopt), Fn(&polishGaussNewton)}) {
        expectThrowsNaming([&] { polishFn(tri.program, Eigen::VectorXd::Zero(2), {}); }, "x0");
        expectThrowsNaming([&] { polishFn(tri.program, Eigen::VectorXd::Zero(4), {}); }, "x0");
        for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
            Eigen::VectorXd x = good;
            x[1] = bad;
            expectThrowsNaming([&] { polishFn(tri.program, x, {}); }, "x0");
        }
        FractionalProgram broken = tri.program;
        broken.terms[1].a = Eigen::VectorXd::Zero(2);
        expectThrowsNaming([&] { polishFn(broken, good, {}); }, "program.terms[1]");
        PolishOptions o;
        o.maxIterations = 0;
        expectThrowsNaming([&] { polishFn(tri.program, good, o); }, "options.maxIterations");
        o = PolishOptions();
        o.tolerance = 0;
        expectThrowsNaming([&] { polishFn(tri.program, good, o); }, "options.tolerance");
        o = PolishOptions();
        o.minDenominator = -1;
        expectThrowsNaming([&] { polishFn(tri.program, good, o); }, "options.minDenominator");
    }
}

TEST(Globalopt_Polish, StartBehindACameraIsReturnedUnpolished) {
    TestRng rng;
    const Triangulation tri = randomTriangulation(rng, 4);
    const bnb::Term& t = tri.program.terms[2];
    // Reflect the true point through camera 2's principal plane: g < 0 there.
    const Eigen::Vector3d a = t.a;
    const Eigen::VectorXd x0 = tri.truth - 2 * (a.dot(tri.truth) + t.a0) / a.squaredNorm() * a;
    ASSERT_LT(bnb::denominator(t, x0), 0);
    for (const PolishResult& r : {polishIpopt(tri.program, x0), polishGaussNewton(tri.program, x0)}) {
        EXPECT_FALSE(r.improved);
        EXPECT_EQ(r.status, status::INVALID_PROBLEM_DEFINITION);
        EXPECT_EQ(r.x, x0);
        EXPECT_TRUE(std::isinf(r.cost));
    }
}

// ---- threads ---------------------------------------------------------------------------------------

TEST(Globalopt_Polish, ConcurrentIpoptCallsMatchSerial) {
    TestRng rng;
    std::vector<Triangulation> problems;
    std::vector<Eigen::VectorXd> starts;
    for (int k = 0; k < 60; ++k) {
        problems.push_back(randomTriangulation(rng, rng.integer(2, 10), kNorms[k % 3]));
        starts.push_back(perturbed(rng, problems.back(), 2.0));
    }
    std::vector<PolishResult> serial;
    for (size_t k = 0; k < problems.size(); ++k)
        serial.push_back(polishIpopt(problems[k].program, starts[k]));

    const int numThreads = 2;
    std::vector<std::vector<PolishResult>> parallel(numThreads);
    std::vector<std::thread> threads;
    for (int w = 0; w < numThreads; ++w)
        threads.emplace_back([&, w] {
            for (int round = 0; round < 3; ++round)
                for (size_t k = 0; k < problems.size(); ++k)
                    parallel[w].push_back(polishIpopt(problems[k].program, starts[k]));
        });
    for (std::thread& th : threads)
        th.join();
    for (int w = 0; w < numThreads; ++w) {
        ASSERT_EQ(parallel[w].size(), 3 * problems.size());
        for (size_t j = 0; j < parallel[w].size(); ++j) {
            const PolishResult& s = serial[j % problems.size()];
            const PolishResult& r = parallel[w][j];
            EXPECT_EQ(r.status, s.status) << "thread " << w << " call " << j;
            EXPECT_EQ(r.iterations, s.iterations) << "thread " << w << " call " << j;
            EXPECT_EQ(r.x, s.x) << "thread " << w << " call " << j;
            EXPECT_EQ(r.cost, s.cost) << "thread " << w << " call " << j;
        }
    }
}

}  // namespace
