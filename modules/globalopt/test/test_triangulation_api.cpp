// The public triangulatePoints (include/opencv2/globalopt/triangulation.hpp): cv::triangulatePoints'
// array conventions against OpenCV itself (always qualified: cv::triangulatePoints has the same
// signature, so an unqualified call with cv::Mat arguments is ambiguous through ADL), the N-view batch with unseen and bad points, the Report,
// progress and cancellation, and bad arrays.
#include "test_rng.hpp"
#include "triangulation_scenes.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/globalopt.hpp>

#include <gtest/gtest.h>

namespace {

using namespace cv::globalopt;
using namespace globalopt_test;

cv::Mat toMat(const Matrix34d& P) {
    cv::Mat m;
    cv::eigen2cv(Eigen::Matrix<double, 3, 4, Eigen::RowMajor>(P), m);
    return m;
}

// n views of M points (σ px noise): the cameras as cv::Mat and one 2×M array per view.
void makeBatch(TestRng& rng, int n, int M, double sigma, std::vector<cv::Mat>& P, std::vector<cv::Mat>& x,
               std::vector<Eigen::Vector4d>* truth = nullptr) {
    const Scene s0 = randomScene(rng, n, 0);
    P.clear();
    x.assign(n, cv::Mat(2, M, CV_64F));
    for (int i = 0; i < n; ++i) {
        P.push_back(toMat(s0.P[i]));
        x[i] = cv::Mat(2, M, CV_64F);
    }
    for (int j = 0; j < M; ++j) {
        const Eigen::Vector4d X(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), 1.0);
        if (truth)
            truth->push_back(X);
        for (int i = 0; i < n; ++i) {
            const Eigen::Vector2d u = project(s0.P[i], X) + sigma * Eigen::Vector2d(rng.normal(), rng.normal());
            x[i].at<double>(0, j) = u[0];
            x[i].at<double>(1, j) = u[1];
        }
    }
}

TEST(Globalopt_TriangulateApi, TwoViewMatchesOpenCVWithoutNoise) {
    TestRng rng;
    std::vector<cv::Mat> P, x;
    makeBatch(rng, 2, 20, 0.0, P, x);
    for (int depth : {CV_32F, CV_64F}) {
        cv::Mat P1, P2, x1, x2;
        P[0].convertTo(P1, depth);
        P[1].convertTo(P2, depth);
        x[0].convertTo(x1, depth);
        x[1].convertTo(x2, depth);
        cv::Mat ours, theirs;
        cv::globalopt::triangulatePoints(P1, P2, x1, x2, ours);
        cv::triangulatePoints(P1, P2, x1, x2, theirs);
        ASSERT_EQ(ours.type(), theirs.type());
        ASSERT_EQ(ours.size(), theirs.size());
        cv::Mat a, b;
        ours.convertTo(a, CV_64F);
        theirs.convertTo(b, CV_64F);
        for (int j = 0; j < a.cols; ++j) {
            const double tol = depth == CV_32F ? 1e-3 : 1e-7;
            for (int r = 0; r < 3; ++r)
                EXPECT_NEAR(a.at<double>(r, j) / a.at<double>(3, j), b.at<double>(r, j) / b.at<double>(3, j), tol);
        }
        // N×2 and N×1×2 layouts give the same points.
        cv::Mat alt;
        cv::globalopt::triangulatePoints(P1, P2, x1.t(), x2.t(), alt);
        EXPECT_EQ(cv::norm(alt, ours, cv::NORM_INF), 0.0);
        cv::globalopt::triangulatePoints(P1, P2, cv::Mat(x1.t()).reshape(2, x1.cols), cv::Mat(x2.t()).reshape(2, x2.cols), alt);
        EXPECT_EQ(cv::norm(alt, ours, cv::NORM_INF), 0.0);
    }
}

TEST(Globalopt_TriangulateApi, BatchWithUnseenAndBadPoints) {
    TestRng rng;
    std::vector<cv::Mat> P, x;
    makeBatch(rng, 4, 30, 1.0, P, x);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int i = 1; i < 4; ++i)  // point 0: seen once
        x[i].at<double>(0, 0) = x[i].at<double>(1, 0) = nan;
    x[0].at<double>(0, 1) = nan;  // point 1: half a NaN
    x[2].at<double>(1, 2) = std::numeric_limits<double>::infinity();  // point 2: Inf
    x[3].at<double>(0, 3) = x[3].at<double>(1, 3) = nan;  // point 3: three views, fine
    cv::Mat X;
    Report report;
    cv::globalopt::triangulatePoints(x, P, X, Params(), report);
    ASSERT_EQ(X.rows, 3);
    ASSERT_EQ(X.cols, 30);
    ASSERT_EQ(report.itemStatus.size(), 30u);
    for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(report.itemStatus[j], STATUS_INVALID_INPUT) << j;
        EXPECT_FALSE(report.itemMessage[j].empty());
        EXPECT_TRUE(std::isnan(X.at<double>(0, j)));
    }
    double sum = 0, lb = 0;
    for (int j = 3; j < 30; ++j) {
        EXPECT_EQ(report.itemStatus[j], STATUS_OPTIMAL) << j << " " << report.itemMessage[j];
        EXPECT_LE(report.itemLowerBound[j], report.itemCost[j]);
        // The reported cost is the reprojection cost of the returned point.
        double c = 0;
        for (int i = 0; i < 4; ++i) {
            if (std::isnan(x[i].at<double>(0, j)))
                continue;
            cv::Mat Xh = (cv::Mat_<double>(4, 1) << X.at<double>(0, j), X.at<double>(1, j), X.at<double>(2, j), 1.0);
            cv::Mat p = P[i] * Xh;
            const double du = p.at<double>(0) / p.at<double>(2) - x[i].at<double>(0, j);
            const double dv = p.at<double>(1) / p.at<double>(2) - x[i].at<double>(1, j);
            c += du * du + dv * dv;
        }
        EXPECT_NEAR(c, report.itemCost[j], 1e-6 * (1 + c));
        sum += report.itemCost[j];
        lb += report.itemLowerBound[j];
    }
    EXPECT_NE(report.status, STATUS_OPTIMAL);  // not every point is
    EXPECT_FALSE(report.brief().empty());
    EXPECT_GT(sum, 0);
    EXPECT_LE(lb, sum);
}

TEST(Globalopt_TriangulateApi, ThreadsGiveTheSameAnswersAndProgressCancels) {
    TestRng rng;
    std::vector<cv::Mat> P, x;
    makeBatch(rng, 3, 200, 1.0, P, x);
    Params p1, p2;
    p2.numThreads = 2;
    cv::Mat X1, X2;
    Report r1, r2;
    cv::globalopt::triangulatePoints(x, P, X1, p1, r1);
    int calls = 0, lastDone = -1;
    cv::globalopt::triangulatePoints(x, P, X2, p2, r2, [&](int done, int total) {
        ++calls;
        EXPECT_EQ(total, 200);
        EXPECT_GE(done, lastDone);
        lastDone = done;
        return true;
    });
    EXPECT_GE(calls, 1);
    EXPECT_EQ(lastDone, 200);
    EXPECT_EQ(cv::norm(X1, X2, cv::NORM_INF), 0.0);  // per point, the same deterministic computation
    Report r3;
    cv::Mat X3;
    cv::globalopt::triangulatePoints(x, P, X3, p2, r3, [](int, int) { return false; });
    int cancelled = 0;
    for (size_t j = 0; j < r3.itemMessage.size(); ++j)
        cancelled += r3.itemMessage[j] == "cancelled";
    EXPECT_GT(cancelled, 0);
    EXPECT_THROW(cv::globalopt::triangulatePoints(x, P, X3, p2, r3, [](int, int) -> bool { throw std::runtime_error("boom"); }),
                 std::runtime_error);
}

TEST(Globalopt_TriangulateApi, BadArraysThrowNamingTheArgument) {
    TestRng rng;
    std::vector<cv::Mat> P, x;
    makeBatch(rng, 3, 5, 1.0, P, x);
    cv::Mat X;
    Report r;
    auto batch = [&](std::vector<cv::Mat> xs, std::vector<cv::Mat> Ps, Params p = Params()) {
        cv::globalopt::triangulatePoints(xs, Ps, X, p, r);
    };
    std::vector<cv::Mat> badP = P;
    badP[1] = cv::Mat::eye(3, 3, CV_64F);
    expectThrowNaming([&] { batch(x, badP); }, "projectionMatrices[1]");
    badP = P;
    badP[2] = P[2].clone();
    badP[2].at<double>(1, 1) = std::numeric_limits<double>::quiet_NaN();
    expectThrowNaming([&] { batch(x, badP); }, "projectionMatrices[2]");
    std::vector<cv::Mat> badX = x;
    badX[1] = x[1].colRange(0, 4).clone();
    expectThrowNaming([&] { batch(badX, P); }, "points2d[1]");
    badX = x;
    badX[0] = cv::Mat(3, 5, CV_64F, cv::Scalar(1));
    expectThrowNaming([&] { batch(badX, P); }, "points2d[0]");
    expectThrowNaming([&] { batch(std::vector<cv::Mat>(x.begin(), x.begin() + 2), P); }, "points2d");
    Params bad;
    bad.relTol = -1;
    expectThrowNaming([&] { batch(x, P, bad); }, "relTol");
    cv::Mat out;
    expectThrowNaming([&] { cv::globalopt::triangulatePoints(P[0], P[1], x[0], x[1].colRange(0, 3), out); }, "projPoints");
    expectThrowNaming([&] { cv::globalopt::triangulatePoints(P[0].rowRange(0, 2), P[1], x[0], x[1], out); }, "projMatr1");
}

TEST(Globalopt_TriangulateApi, DegeneratePointsGetAStatusNotACrash) {
    TestRng rng;
    std::vector<cv::Mat> P, x;
    makeBatch(rng, 2, 4, 1.0, P, x);
    // Coincident centres: the second camera is the first one rotated about its own centre.
    std::vector<cv::Mat> same{P[0], P[0].clone()};
    cv::Mat X;
    Report r;
    cv::globalopt::triangulatePoints(x, same, X, Params(), r);
    for (int j = 0; j < 4; ++j)
        EXPECT_EQ(r.itemStatus[j], STATUS_INVALID_INPUT) << r.itemMessage[j];
    // Huge coordinates (1e6 px) and identical observations: an honest status, never a crash.
    std::vector<cv::Mat> xh{x[0] * 0 + 1e6, x[1] * 0 + 1e6};
    cv::globalopt::triangulatePoints(xh, P, X, Params(), r);
    for (int j = 0; j < 4; ++j) {
        if (r.itemStatus[j] == STATUS_OPTIMAL) {
            EXPECT_LE(r.itemLowerBound[j], r.itemCost[j]);
            EXPECT_TRUE(std::isfinite(r.itemCost[j]));
        }
    }
}

}  // namespace
