// The triangulation program of DESIGN.md §2 (src/problems/triangulation_program.hpp): the projective
// chart against direct reprojection, the reference term (g ≡ 1), the O(1) scaling (camera depths and
// the incumbent's cost), the choice of reference in forward motion, the DLT start, an LM polish on the
// chart, and bad input.
#include "test_rng.hpp"
#include "triangulation_scenes.hpp"

#include "bnb/fractional_program.hpp"
#include "polish/gauss_newton.hpp"
#include "problems/linear_triangulation.hpp"
#include "problems/triangulation_program.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace cv::globalopt;
using namespace cv::globalopt::problems;
using bnb::Norm;
using namespace globalopt_test;

TEST(Globalopt_TriangulationProgram, PixelCostMatchesDirectReprojection) {
    TestRng rng;
    int finiteChecks = 0, infiniteChecks = 0;
    for (int trial = 0; trial < 30; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 10), 1.0, trial % 2 ? 1000.0 : 0.0);
        for (Norm norm : kNorms) {
            const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, norm, s.truth);
            const double expectedScale =
                norm == Norm::L2_L2 ? tp.residualScale * tp.residualScale : tp.residualScale;
            EXPECT_DOUBLE_EQ(tp.costScale, expectedScale);
            for (int k = 0; k < 10; ++k) {
                const double step = k < 7 ? 0.01 : 1.0;  // the last ones often leave the front of a camera
                const Eigen::Vector3d y =
                    tp.yIncumbent + step * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
                // Cheirality in the caller's frame: in front of every camera and on the incumbent's side
                // of the plane at infinity (σ·X₄ ≥ 0, program.inequalities).
                const Eigen::Vector4d X = pointFromChart(tp, y);
                const bool sideOk = tp.w.dot(y) + tp.w0 >= 0;
                const double direct = sideOk ? directCost(s, X, norm) : kInf;
                const double viaChart = pixelCost(tp, y);
                const double programUnits = bnb::cost(tp.program, Eigen::VectorXd(y));
                if (std::isinf(direct)) {
                    EXPECT_TRUE(std::isinf(viaChart));
                    ++infiniteChecks;
                    continue;
                }
                ++finiteChecks;
                EXPECT_NEAR(viaChart, direct, 1e-10 * direct) << "norm " << int(norm) << " trial " << trial;
                EXPECT_NEAR(programUnits * tp.costScale, direct, 1e-10 * direct);
            }
        }
    }
    EXPECT_GT(finiteChecks, 500);
    EXPECT_GT(infiniteChecks, 0);
}

TEST(Globalopt_TriangulationProgram, ChartRoundTrip) {
    TestRng rng;
    for (int trial = 0; trial < 20; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 10), 1.0, trial % 2 ? 1000.0 : 0.0);
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, s.truth);
        const Eigen::Vector3d y = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.1;
        Eigen::Vector3d back(9, 9, 9);
        ASSERT_TRUE(chartFromPoint(tp, 3.7 * pointFromChart(tp, y), &back));
        EXPECT_LT((back - y).norm(), 1e-10 * (1 + y.norm()));
        // −X is behind the reference camera: not in the chart.
        EXPECT_FALSE(chartFromPoint(tp, -pointFromChart(tp, y), &back));
        // The incumbent is y = 0 and satisfies the X₄ constraint, which is σ·X₄ of the caller's frame.
        ASSERT_TRUE(chartFromPoint(tp, s.truth, &back));
        EXPECT_LT((back - tp.yIncumbent).norm(), 1e-10);
        EXPECT_GE(tp.w.dot(tp.yIncumbent) + tp.w0, 0.0);
        const Eigen::Vector4d X = pointFromChart(tp, y);
        EXPECT_NEAR(tp.w.dot(y) + tp.w0, X[3], 1e-12 * X.norm());
    }
}

TEST(Globalopt_TriangulationProgram, ReferenceTermHasUnitDenominator) {
    TestRng rng;
    for (int trial = 0; trial < 20; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 10), 1.0, trial % 2 ? 1000.0 : 0.0);
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, kNorms[trial % 3], s.truth);
        ASSERT_GE(tp.reference, 0);
        ASSERT_LT(tp.reference, int(s.P.size()));
        for (int i = 0; i < tp.program.numTerms(); ++i)
            EXPECT_EQ(tp.program.terms[i].convex, i == tp.reference);
        const bnb::Term& ref = tp.program.terms[tp.reference];
        EXPECT_EQ(ref.a, Eigen::VectorXd::Zero(3));
        EXPECT_EQ(ref.a0, 1.0);
        // The chart's promise, checked on the camera itself: s_ref·P_ref.row(2)·T·(y, 1) ≡ 1.
        for (int k = 0; k < 10; ++k) {
            const Eigen::Vector3d y(rng.normal() * 10, rng.normal() * 10, rng.normal() * 10);
            const double g =
                tp.cameraScale[tp.reference] * s.P[tp.reference].row(2).dot(pointFromChart(tp, y));
            EXPECT_NEAR(g, 1.0, 1e-12 * (1 + y.norm()));
        }
    }
}

TEST(Globalopt_TriangulationProgram, IncumbentCostsOneInProgramUnits) {
    TestRng rng;
    for (int trial = 0; trial < 20; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 10), 1.0);
        for (Norm norm : kNorms) {
            const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, norm, s.truth);
            const double ub = directCost(s, s.truth, norm);
            EXPECT_NEAR(tp.incumbentCost, ub, 1e-10 * ub);
            EXPECT_NEAR(tp.residualScale, norm == Norm::L2_L2 ? std::sqrt(ub) : ub, 1e-10 * tp.residualScale);
            EXPECT_NEAR(bnb::cost(tp.program, Eigen::VectorXd(tp.yIncumbent)), 1.0, 1e-10);
        }
    }
}

TEST(Globalopt_TriangulationProgram, ExactFitUsesTheFloor) {
    TestRng rng;
    for (int trial = 0; trial < 10; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 10), 0.0);
        double imageScale = 1;
        for (const auto& p : s.uv)
            imageScale = std::max(imageScale, p.cwiseAbs().maxCoeff());
        for (Norm norm : kNorms) {
            const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, norm, s.truth);
            EXPECT_DOUBLE_EQ(tp.residualFloor, 1e-9 * imageScale);
            EXPECT_EQ(tp.residualScale, tp.residualFloor);
            const double programCost = bnb::cost(tp.program, Eigen::VectorXd(tp.yIncumbent));
            EXPECT_LT(programCost, 1e-2);  // residuals ~1e-13 px against a floor of ~1e-7 px
            EXPECT_NEAR(pixelCost(tp, tp.yIncumbent), tp.incumbentCost, 1e-10 * tp.incumbentCost + 1e-300);
        }
    }
}

TEST(Globalopt_TriangulationProgram, EveryDepthIsOneAtTheIncumbent) {
    TestRng rng;
    for (int trial = 0; trial < 20; ++trial) {
        Scene s = randomScene(rng, rng.integer(2, 10), 1.0, trial % 2 ? 1000.0 : 0.0);
        const Eigen::Vector4d incumbent = s.truth * rng.uniform(0.01, 100.0);  // any positive scale
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, incumbent);
        const Eigen::Vector4d X = pointFromChart(tp, tp.yIncumbent);
        for (int i = 0; i < int(s.P.size()); ++i) {
            EXPECT_GT(tp.cameraScale[i], 0);
            EXPECT_NEAR(tp.cameraScale[i] * s.P[i].row(2).dot(X), 1.0, 1e-12);
            EXPECT_NEAR(bnb::denominator(tp.program.terms[i], Eigen::VectorXd(tp.yIncumbent)), 1.0, 1e-12);
        }
    }
}

// Is the (finite) centre of camera r behind camera j? (Points with X₄ > 0, P_j·X > 0 are in front.)
bool centreBehind(const std::vector<Matrix34d>& P, int r, int j) {
    Eigen::Vector4d C = centreOf(P[r]);
    C /= C[3];
    return P[j].row(2).dot(C) < 0;
}

// DESIGN §2 / paper §6.1: three cameras on a line at 5, 6, 7 units from the point, all looking at it.
// The nearest camera's centre is in front of both others: as reference its γ-region is unbounded.
TEST(Globalopt_TriangulationProgram, ForwardMotionReferenceIsBehindAnotherCamera) {
    TestRng rng;
    for (int trial = 0; trial < 10; ++trial) {
        const Eigen::Vector3d axis = randomUnit(rng), up = randomUnit(rng);
        const Eigen::Vector3d X(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01));
        std::vector<double> dist = {5, 6, 7};
        std::shuffle(dist.begin(), dist.end(), std::mt19937(trial));
        Scene s;
        s.truth << X, 1;
        for (double d : dist) {
            s.P.push_back(lookAt(-d * axis, Eigen::Vector3d::Zero(), 500, up));
            s.uv.push_back(project(s.P.back(), s.truth) + Eigen::Vector2d(rng.normal(), rng.normal()));
        }
        const int nearest = int(std::min_element(dist.begin(), dist.end()) - dist.begin());
        const int farthest = int(std::max_element(dist.begin(), dist.end()) - dist.begin());
        // The wrong choice exists: the nearest centre is behind no camera.
        for (int j = 0; j < 3; ++j)
            if (j != nearest)
                ASSERT_FALSE(centreBehind(s.P, nearest, j));
        for (Norm norm : kNorms) {
            const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, norm, s.truth);
            EXPECT_TRUE(tp.referenceCentreBehind);
            EXPECT_NE(tp.reference, nearest);
            EXPECT_EQ(tp.reference, farthest);  // the most behind, in units of the point's depth
            bool behindSome = false;
            for (int j = 0; j < 3; ++j)
                behindSome |= j != tp.reference && centreBehind(s.P, tp.reference, j);
            EXPECT_TRUE(behindSome);
        }
    }
}

// Cameras on a ring around the point, facing it: no centre is behind any camera; the fallback picks the
// view whose centre costs most in the other views.
TEST(Globalopt_TriangulationProgram, RingOfCamerasUsesTheFallback) {
    TestRng rng;
    for (int trial = 0; trial < 10; ++trial) {
        const int n = rng.integer(3, 8);
        Scene s;
        s.truth << rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 1;
        for (int i = 0; i < n; ++i) {
            const double a = 6.283185307179586 * (i + rng.uniform(-0.2, 0.2)) / n;
            const Eigen::Vector3d C(5 * std::cos(a), 5 * std::sin(a), rng.uniform(-0.5, 0.5));
            s.P.push_back(
                lookAt(C, Eigen::Vector3d::Zero(), rng.uniform(450, 550), Eigen::Vector3d::UnitZ()));
            s.uv.push_back(project(s.P.back(), s.truth) + Eigen::Vector2d(rng.normal(), rng.normal()));
        }
        for (int r = 0; r < n; ++r)
            for (int j = 0; j < n; ++j)
                if (j != r)
                    ASSERT_FALSE(centreBehind(s.P, r, j));
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, s.truth);
        EXPECT_FALSE(tp.referenceCentreBehind);
        std::vector<double> centreCost(n, 0);
        for (int r = 0; r < n; ++r) {
            const Eigen::Vector4d C = centreOf(s.P[r]);
            for (int j = 0; j < n; ++j)
                if (j != r)
                    centreCost[r] += (project(s.P[j], C) - s.uv[j]).squaredNorm();
        }
        EXPECT_EQ(tp.reference,
                  int(std::max_element(centreCost.begin(), centreCost.end()) - centreCost.begin()));
    }
}

TEST(Globalopt_TriangulationProgram, DltRecoversNoiseFreePoint) {
    TestRng rng;
    for (int trial = 0; trial < 30; ++trial) {
        const Scene s = randomScene(rng, rng.integer(2, 10), 0.0, trial % 2 ? 1000.0 : 0.0);
        const Eigen::Vector4d X = triangulateDLT(s.P, s.uv);
        EXPECT_NEAR(X.norm(), 1.0, 1e-12);
        ASSERT_GT(std::abs(X[3]), 0);
        const Eigen::Vector3d x = X.head<3>() / X[3];
        EXPECT_LT((x - s.truth.head<3>()).norm(), 1e-9 * (1 + s.truth.head<3>().norm())) << "trial " << trial;
        for (const auto& P : s.P)
            EXPECT_GT(P.row(2).dot(X), 0);
    }
}

TEST(Globalopt_TriangulationProgram, DltSignFollowsTheMajorityOfCameras) {
    TestRng rng;
    for (int trial = 0; trial < 10; ++trial) {
        Scene s = randomScene(rng, 3, 1.0);
        // −P is the same projective camera with the opposite notion of "front": no sign of X is in front
        // of all three; the DLT point is in front of the two unchanged ones.
        const int flipped = trial % 3;
        s.P[flipped] *= -1;
        const Eigen::Vector4d X = triangulateDLT(s.P, s.uv);
        for (int i = 0; i < 3; ++i)
            EXPECT_EQ(s.P[i].row(2).dot(X) > 0, i != flipped);
        expectThrowNaming([&] { buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, X); }, "incumbent");

        // Every camera negated: X is in front of all of them with X₄ < 0, and the program keeps that side.
        for (int i = 0; i < 3; ++i)
            if (i != flipped)
                s.P[i] *= -1;
        const Eigen::Vector4d Xn = triangulateDLT(s.P, s.uv);
        for (const auto& P : s.P)
            EXPECT_GT(P.row(2).dot(Xn), 0);
        EXPECT_LT(Xn[3], 0);
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, Xn);
        EXPECT_GE(tp.w.dot(tp.yIncumbent) + tp.w0, 0.0);
        const Eigen::Vector3d y(0.1, 0.2, 0.3);
        EXPECT_NEAR(tp.w.dot(y) + tp.w0, -pointFromChart(tp, y)[3], 1e-12);
    }
}

TEST(Globalopt_TriangulationProgram, PolishFromDltIsNoWorse) {
    TestRng rng;
    for (int trial = 0; trial < 20; ++trial) {
        const Scene s = randomScene(rng, 2, 1.0);
        const Eigen::Vector4d dlt = triangulateDLT(s.P, s.uv);
        const TriangulationProgram tp = buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, dlt);
        const double dltCost = pixelCost(tp, tp.yIncumbent);
        EXPECT_NEAR(dltCost, directCost(s, dlt, Norm::L2_L2), 1e-10 * dltCost);
        const polish::PolishResult res = polish::polishGaussNewton(tp.program, tp.yIncumbent);
        const Eigen::Vector3d y = res.x;
        const double polished = pixelCost(tp, y);
        EXPECT_NEAR(polished, directCost(s, pointFromChart(tp, y), Norm::L2_L2), 1e-10 * polished);
        EXPECT_LE(polished, dltCost * (1 + 1e-12));
        EXPECT_LE(polished, directCost(s, s.truth, Norm::L2_L2) * (1 + 1e-9) + 1e-12) << "trial " << trial;
        EXPECT_GE(tp.w.dot(y) + tp.w0, 0.0);
    }
}

TEST(Globalopt_TriangulationProgram, BadInput) {
    TestRng rng;
    Scene s = randomScene(rng, 3, 1.0);
    const auto build = [](const Scene& sc, const Eigen::Vector4d& X) {
        buildTriangulationProgram(sc.P, sc.uv, Norm::L2_L2, X);
    };
    // Fewer than two views.
    Scene one = s;
    one.P.resize(1);
    one.uv.resize(1);
    expectThrowNaming([&] { build(one, one.truth); }, "P must hold at least 2");
    expectThrowNaming([&] { triangulateDLT(one.P, one.uv); }, "P must hold at least 2");
    // Sizes.
    Scene mismatch = s;
    mismatch.uv.pop_back();
    expectThrowNaming([&] { build(mismatch, s.truth); }, "uv must hold one observation per camera");
    expectThrowNaming([&] { triangulateDLT(mismatch.P, mismatch.uv); }, "uv must hold");
    // Non-finite P and uv.
    Scene nan = s;
    nan.P[1](2, 3) = std::numeric_limits<double>::quiet_NaN();
    expectThrowNaming([&] { build(nan, s.truth); }, "P[1]");
    expectThrowNaming([&] { triangulateDLT(nan.P, nan.uv); }, "P[1]");
    Scene inf = s;
    inf.uv[2][0] = kInf;
    expectThrowNaming([&] { build(inf, s.truth); }, "uv[2]");
    // Rank-deficient camera.
    Scene rank = s;
    rank.P[0].row(2) = rank.P[0].row(1);
    expectThrowNaming([&] { build(rank, s.truth); }, "P[0] must have rank 3");
    // Incumbent: behind the cameras, at a camera centre, not finite, zero.
    expectThrowNaming([&] { build(s, -s.truth); }, "incumbent must be strictly in front");
    expectThrowNaming([&] { build(s, centreOf(s.P[1])); }, "view 1");
    expectThrowNaming([&] { build(s, Eigen::Vector4d(1, 2, std::nan(""), 1)); }, "incumbent");
    expectThrowNaming([&] { build(s, Eigen::Vector4d::Zero()); }, "incumbent");
    // Options and norm.
    TriangulationProgramOptions bad;
    bad.residualFloor = 0;
    expectThrowNaming([&] { buildTriangulationProgram(s.P, s.uv, Norm::L2_L2, s.truth, bad); },
                      "residualFloor");
    expectThrowNaming([&] { buildTriangulationProgram(s.P, s.uv, static_cast<Norm>(7), s.truth); }, "norm");
    // Coincident centres (cameras rotated about one centre) with coincident observations: no parallax,
    // the depth is not observable.
    Scene rot;
    const Eigen::Vector3d C(4, 1, -3);
    rot.P.push_back(lookAt(C, Eigen::Vector3d::Zero(), 500, Eigen::Vector3d::UnitZ()));
    rot.P.push_back(lookAt(C, Eigen::Vector3d(0.1, 0, 0), 520, Eigen::Vector3d::UnitY()));
    rot.P.push_back(rot.P[0]);
    for (int i = 0; i < 3; ++i)
        rot.uv.push_back(project(rot.P[i], Eigen::Vector4d(0, 0, 0, 1)));
    rot.uv[2] = rot.uv[0];  // the same camera twice, the same observation
    expectThrowNaming([&] { build(rot, Eigen::Vector4d(0, 0, 0, 1)); }, "camera centres coincide");
    // The DLT of that degenerate case is well-formed and documented: a finite unit vector, in front of
    // the majority of cameras (any point of the common ray fits; the SVD picks one).
    const Eigen::Vector4d Xd = triangulateDLT(rot.P, rot.uv);
    EXPECT_TRUE(Xd.allFinite());
    EXPECT_NEAR(Xd.norm(), 1.0, 1e-12);
    int front = 0;
    for (const auto& P : rot.P)
        front += P.row(2).dot(Xd) > 0;
    EXPECT_GE(front, 2);
}

}  // namespace
