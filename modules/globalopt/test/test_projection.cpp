// estimateProjectionGlobal / findHomographyGlobal / solvePnPGlobal (include/opencv2/globalopt/): noise-free
// recovery, never above OpenCV's own estimators, degenerate configurations as a status, bad input.
#include "test_rng.hpp"
#include "triangulation_scenes.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/globalopt.hpp>

#include <gtest/gtest.h>

namespace {

using namespace cv::globalopt;
using namespace globalopt_test;

double homographyCost(const cv::Mat& H, const cv::Mat& src, const cv::Mat& dst) {
    double c = 0;
    for (int i = 0; i < src.rows; ++i) {
        const cv::Mat p = H * (cv::Mat_<double>(3, 1) << src.at<double>(i, 0), src.at<double>(i, 1), 1.0);
        const double du = p.at<double>(0) / p.at<double>(2) - dst.at<double>(i, 0);
        const double dv = p.at<double>(1) / p.at<double>(2) - dst.at<double>(i, 1);
        c += du * du + dv * dv;
    }
    return c;
}

TEST(Globalopt_Projection, ResectionRecoversANoiseFreeCameraAndCertifiesNoisyOnes) {
    TestRng rng;
    for (int trial = 0; trial < 10; ++trial) {
        const Scene s = randomScene(rng, 1, 0.0);
        const int N = rng.integer(6, 30);
        const double sigma = trial < 3 ? 0.0 : 1.0;
        cv::Mat X(N, 3, CV_64F), u(N, 2, CV_64F);
        for (int j = 0; j < N; ++j) {
            const Eigen::Vector4d P(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), 1.0);
            const Eigen::Vector2d x = project(s.P[0], P) + sigma * Eigen::Vector2d(rng.normal(), rng.normal());
            for (int c = 0; c < 3; ++c)
                X.at<double>(j, c) = P[c];
            u.at<double>(j, 0) = x[0];
            u.at<double>(j, 1) = x[1];
        }
        Report r;
        const cv::Mat M = estimateProjectionGlobal(X, u, Params(), r);
        ASSERT_EQ(r.status, STATUS_OPTIMAL) << r.message;
        ASSERT_EQ(M.rows, 3);
        ASSERT_EQ(M.cols, 4);
        EXPECT_LE(r.lowerBound, r.cost);
        // The truth is a feasible point: the certified cost is never above its cost.
        double truthCost = 0;
        for (int j = 0; j < N; ++j) {
            const Eigen::Vector4d P(X.at<double>(j, 0), X.at<double>(j, 1), X.at<double>(j, 2), 1.0);
            truthCost += (project(s.P[0], P) - Eigen::Vector2d(u.at<double>(j, 0), u.at<double>(j, 1))).squaredNorm();
        }
        EXPECT_LE(r.cost, truthCost * (1 + 1e-9) + 1e-12);
        if (sigma == 0)
            EXPECT_LT(r.cost, 1e-12);
    }
}

TEST(Globalopt_Projection, HomographyNeverAboveFindHomography) {
    TestRng rng;
    for (int trial = 0; trial < 20; ++trial) {
        const int N = rng.integer(4, 40);
        cv::Mat Htrue = (cv::Mat_<double>(3, 3) << 1 + 0.1 * rng.normal(), 0.1 * rng.normal(), 50 * rng.normal(),
                         0.1 * rng.normal(), 1 + 0.1 * rng.normal(), 50 * rng.normal(), 1e-4 * rng.normal(),
                         1e-4 * rng.normal(), 1.0);
        cv::Mat src(N, 2, CV_64F), dst(N, 2, CV_64F);
        for (int i = 0; i < N; ++i) {
            src.at<double>(i, 0) = rng.uniform(0, 640);
            src.at<double>(i, 1) = rng.uniform(0, 480);
            const cv::Mat p = Htrue * (cv::Mat_<double>(3, 1) << src.at<double>(i, 0), src.at<double>(i, 1), 1.0);
            dst.at<double>(i, 0) = p.at<double>(0) / p.at<double>(2) + rng.normal();
            dst.at<double>(i, 1) = p.at<double>(1) / p.at<double>(2) + rng.normal();
        }
        Report r;
        cv::Mat mask;
        const cv::Mat H = findHomographyGlobal(src, dst, 0, 3, mask, 2000, 0.995, Params(), r);
        ASSERT_FALSE(H.empty()) << r.message;
        EXPECT_EQ(r.status, STATUS_OPTIMAL) << r.message;
        EXPECT_NEAR(H.at<double>(2, 2), 1.0, 1e-12);
        EXPECT_EQ(cv::countNonZero(mask), N);
        const cv::Mat Hcv = cv::findHomography(src, dst, 0);
        EXPECT_LE(homographyCost(H, src, dst), homographyCost(Hcv, src, dst) * (1 + 1e-9) + 1e-9) << "trial " << trial;
        EXPECT_NEAR(homographyCost(H, src, dst), r.cost, 1e-6 * (1 + r.cost));
    }
}

TEST(Globalopt_Projection, DegenerateConfigurationsAreAStatus) {
    // Collinear source points for a homography; coplanar object points for a 3×4 camera.
    cv::Mat src(6, 2, CV_64F), dst(6, 2, CV_64F);
    for (int i = 0; i < 6; ++i) {
        src.at<double>(i, 0) = i;
        src.at<double>(i, 1) = 2 * i + 1;
        dst.at<double>(i, 0) = 3 * i + 0.01 * (i % 2);
        dst.at<double>(i, 1) = i * i;
    }
    Report r;
    EXPECT_TRUE(estimateProjectionGlobal(src, dst, Params(), r).empty());
    EXPECT_EQ(r.status, STATUS_INVALID_INPUT);
    EXPECT_NE(r.message.find("degenerate"), std::string::npos) << r.message;
    cv::Mat X(8, 3, CV_64F), u(8, 2, CV_64F);
    for (int i = 0; i < 8; ++i) {
        X.at<double>(i, 0) = i % 3;
        X.at<double>(i, 1) = i / 3;
        X.at<double>(i, 2) = 0;  // the plane z = 0
        u.at<double>(i, 0) = 100 + 10 * (i % 3);
        u.at<double>(i, 1) = 100 + 10 * (i / 3) + 0.1 * i;
    }
    EXPECT_TRUE(estimateProjectionGlobal(X, u, Params(), r).empty());
    EXPECT_EQ(r.status, STATUS_INVALID_INPUT);
    EXPECT_NE(r.message.find("degenerate"), std::string::npos) << r.message;
}

TEST(Globalopt_Projection, BadInputThrowsNamingTheArgument) {
    Report r;
    cv::Mat X(5, 3, CV_64F, cv::Scalar(1)), u(5, 2, CV_64F, cv::Scalar(1));
    expectThrowNaming([&] { estimateProjectionGlobal(X, u, Params(), r); }, "at least 6");
    cv::Mat X6(6, 3, CV_64F, cv::Scalar(1)), u7(7, 2, CV_64F, cv::Scalar(1));
    expectThrowNaming([&] { estimateProjectionGlobal(X6, u7, Params(), r); }, "same number");
    cv::Mat u3(6, 3, CV_64F, cv::Scalar(1)), x2(6, 2, CV_64F, cv::Scalar(1));
    cv::randu(u3, 0, 1);
    expectThrowNaming([&] { estimateProjectionGlobal(x2, u3, Params(), r); }, "dimension");
    X6.at<double>(2, 1) = std::numeric_limits<double>::quiet_NaN();
    expectThrowNaming([&] { estimateProjectionGlobal(X6, cv::Mat(6, 2, CV_64F, cv::Scalar(1)), Params(), r); }, "src");
    cv::Mat rvec, tvec;
    expectThrowNaming([&] { solvePnPGlobal(X, u, cv::Mat::eye(2, 2, CV_64F), cv::Mat(), rvec, tvec, Params(), r); },
                      "cameraMatrix");
    Params l1;
    l1.norm = NORM_L1_L1;
    cv::Mat Xp(6, 3, CV_64F), up(6, 2, CV_64F);
    cv::randu(Xp, -1, 1);
    cv::randu(up, 0, 100);
    expectThrowNaming([&] { solvePnPGlobal(Xp, up, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, l1, r); },
                      "params.norm");
}

TEST(Globalopt_Projection, PoseNeverAboveSolvePnPWithRefinement) {
    TestRng rng;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << 800, 0, 320, 0, 800, 240, 0, 0, 1);
    for (int trial = 0; trial < 4; ++trial) {
        const int N = 6 + 4 * trial;
        cv::Mat X(N, 3, CV_64F), u;
        cv::randu(X, -1, 1);
        const cv::Mat rv = (cv::Mat_<double>(3, 1) << rng.normal(), rng.normal(), rng.normal());
        const cv::Mat tv = (cv::Mat_<double>(3, 1) << 0.2 * rng.normal(), 0.2 * rng.normal(), rng.uniform(4, 8));
        cv::projectPoints(X, rv, tv, K, cv::Mat(), u);
        u = u.reshape(1, N);
        for (int j = 0; j < N; ++j)
            for (int c = 0; c < 2; ++c)
                u.at<double>(j, c) += rng.normal();
        cv::Mat rvec, tvec, r2, t2;
        Report r;
        ASSERT_TRUE(solvePnPGlobal(X, u, K, cv::Mat(), rvec, tvec, Params(), r));
        EXPECT_EQ(r.status, STATUS_OPTIMAL) << r.message;
        EXPECT_LE(r.lowerBound, r.cost);
        cv::solvePnP(X, u, K, cv::Mat(), r2, t2, false, cv::SOLVEPNP_SQPNP);
        cv::solvePnPRefineLM(X, u, K, cv::Mat(), r2, t2);
        auto cost = [&](const cv::Mat& a, const cv::Mat& b) {
            cv::Mat p;
            cv::projectPoints(X, a, b, K, cv::Mat(), p);
            return cv::norm(p.reshape(1, N), u, cv::NORM_L2SQR);
        };
        EXPECT_LE(cost(rvec, tvec), cost(r2, t2) * (1 + 1e-9) + 1e-9);
        EXPECT_NEAR(cost(rvec, tvec), r.cost, 1e-6 * (1 + r.cost));
    }
}

}  // namespace
