// cv::globalopt::triangulatePoints (include/opencv2/globalopt/triangulation.hpp): array conventions,
// the batch over points (threads, progress, cancellation) and the Report.
#include "opencv2/globalopt/triangulation.hpp"

#include "problems/triangulate_point.hpp"

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

namespace cv {
namespace globalopt {

namespace {

using problems::Matrix34d;
using problems::PointSolution;

Matrix34d cameraFrom(InputArray a, const std::string& name) {
    const Mat m = a.getMat();
    if (m.empty() || m.dims != 2 || m.rows != 3 || m.cols != 4 || m.channels() != 1)
        CV_Error(Error::StsBadArg, cv::format("%s must be a 3x4 single-channel matrix, got %dx%d with %d channel(s)",
                                              name.c_str(), m.rows, m.cols, m.channels()));
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error(Error::StsBadArg, cv::format("%s must be CV_32F or CV_64F, got depth %d", name.c_str(), m.depth()));
    Mat d;
    m.convertTo(d, CV_64F);
    Matrix34d P;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            P(r, c) = d.at<double>(r, c);
    if (!P.allFinite())
        CV_Error(Error::StsBadArg, cv::format("%s has a non-finite entry", name.c_str()));
    if (Eigen::FullPivLU<Eigen::MatrixXd>(P).rank() < 3)
        CV_Error(Error::StsBadArg, cv::format("%s has rank < 3", name.c_str()));
    return P;
}

// 2×N, N×2 (single channel) or N×1×2 / 1×N×2 (two channels), CV_32F or CV_64F → 2×N CV_64F. A 2×2
// single-channel array is read as 2×N (cv::triangulatePoints' layout).
Mat pointsFrom(InputArray a, const std::string& name) {
    Mat m = a.getMat();
    if (m.total() == 0)
        return Mat(2, 0, CV_64F);  // no points
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error(Error::StsBadArg, cv::format("%s must be CV_32F or CV_64F, got depth %d", name.c_str(), m.depth()));
    if (m.channels() == 2 && (m.rows == 1 || m.cols == 1) && m.dims == 2)
        m = m.reshape(1, static_cast<int>(m.total())).t();
    else if (m.channels() == 2 && m.dims == 3 && m.size[1] == 1)
        m = m.reshape(1, m.size[0]).t();
    else if (m.channels() != 1 || m.dims != 2)
        CV_Error(Error::StsBadArg, cv::format("%s must be 2xN, Nx2 or Nx1x2, got %d dims with %d channel(s)",
                                              name.c_str(), m.dims, m.channels()));
    else if (m.rows != 2 && m.cols == 2)
        m = m.t();
    else if (m.rows != 2)
        CV_Error(Error::StsBadArg, cv::format("%s must be 2xN, Nx2 or Nx1x2, got %dx%d", name.c_str(), m.rows, m.cols));
    Mat d;
    m.convertTo(d, CV_64F);
    return d;
}

struct Batch {
    std::vector<Matrix34d> P;
    std::vector<Mat> x;  // 2×M CV_64F per view
    int M = 0;
};

// The views that see point j (both coordinates finite) → cameras and observations. A view with one
// coordinate NaN and the other not, or an Inf, is bad input for that point (message).
bool gatherPoint(const Batch& b, int j, std::vector<Matrix34d>& P, std::vector<Eigen::Vector2d>& uv,
                 std::string& why) {
    P.clear();
    uv.clear();
    for (size_t v = 0; v < b.P.size(); ++v) {
        const double u = b.x[v].at<double>(0, j), w = b.x[v].at<double>(1, j);
        if (std::isnan(u) && std::isnan(w))
            continue;
        if (!std::isfinite(u) || !std::isfinite(w)) {
            why = cv::format("view %d: observation (%g, %g) is not finite (NaN in both coordinates = unseen)",
                             int(v), u, w);
            return false;
        }
        P.push_back(b.P[v]);
        uv.emplace_back(u, w);
    }
    if (P.size() < 2) {
        why = cv::format("seen in %d view(s); at least 2 are needed", int(P.size()));
        return false;
    }
    return true;
}

void fillReport(const std::vector<PointSolution>& sol, const std::vector<char>& done, double wall,
                Report& report) {
    const int M = static_cast<int>(sol.size());
    report = Report();
    report.itemStatus.resize(M);
    report.itemCost.resize(M);
    report.itemLowerBound.resize(M);
    report.itemGap.resize(M);
    report.itemTime.resize(M);
    report.itemIterations.resize(M);
    report.itemNodes.resize(M);
    report.itemSocpSolves.resize(M);
    report.itemSocpIterations.resize(M);
    report.itemMessage.resize(M);
    report.status = STATUS_OPTIMAL;
    report.cost = 0;
    report.lowerBound = 0;
    int optimal = 0;
    for (int j = 0; j < M; ++j) {
        const PointSolution& s = sol[j];
        report.itemStatus[j] = done[j] ? s.status : STATUS_INVALID_INPUT;
        report.itemMessage[j] = done[j] ? s.message : "cancelled";
        report.itemCost[j] = s.cost;
        report.itemLowerBound[j] = s.lowerBound;
        report.itemGap[j] = std::isfinite(s.cost) ? s.cost - s.lowerBound : std::numeric_limits<double>::infinity();
        report.itemTime[j] = s.timeTotal;
        report.itemIterations[j] = s.iterations;
        report.itemNodes[j] = s.nodes;
        report.itemSocpSolves[j] = s.socpSolves;
        report.itemSocpIterations[j] = s.socpIterations;
        if (report.itemStatus[j] == STATUS_OPTIMAL)
            ++optimal;
        else if (report.status == STATUS_OPTIMAL)
            report.status = static_cast<Status>(report.itemStatus[j]);
        report.cost += s.cost;
        report.lowerBound += s.lowerBound;
        report.iterations += s.iterations;
        report.nodes += s.nodes;
        report.socpSolves += s.socpSolves;
        report.socpIterations += s.socpIterations;
        report.timeSocp += s.timeSocp;
        report.timePolish += s.timePolish;
        report.timeInit += s.timeInit;
    }
    if (M == 0)
        report.cost = report.lowerBound = 0;
    report.gap = report.cost - report.lowerBound;
    report.timeTotal = wall;
    report.message = cv::format("%d of %d points certified", optimal, M);
}

}  // namespace

void triangulatePoints(const std::vector<Mat>& points2d, const std::vector<Mat>& projectionMatrices,
                       OutputArray points3d, const Params& params, Report& report,
                       const ProgressCallback& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string why;
    if (!params.isValid(&why))
        CV_Error(Error::StsBadArg, why);
    if (points2d.size() != projectionMatrices.size())
        CV_Error(Error::StsBadArg, cv::format("points2d and projectionMatrices must have the same length, got %d and %d",
                                              int(points2d.size()), int(projectionMatrices.size())));
    if (points2d.size() < 2)
        CV_Error(Error::StsBadArg, cv::format("points2d must hold at least 2 views, got %d", int(points2d.size())));
    Batch b;
    for (size_t v = 0; v < points2d.size(); ++v) {
        b.P.push_back(cameraFrom(projectionMatrices[v], cv::format("projectionMatrices[%d]", int(v))));
        b.x.push_back(pointsFrom(points2d[v], cv::format("points2d[%d]", int(v))));
        if (v > 0 && b.x[v].cols != b.x[0].cols)
            CV_Error(Error::StsBadArg, cv::format("points2d[%d] has %d points, points2d[0] has %d", int(v),
                                                  b.x[v].cols, b.x[0].cols));
    }
    b.M = b.x[0].cols;

    std::vector<PointSolution> sol(b.M);
    std::vector<char> finished(b.M, 0);
    std::atomic<int> next(0), doneCount(0);
    std::atomic<bool> cancel(false);
    std::mutex mu;
    std::condition_variable cv;
    auto work = [&]() {
        std::vector<Matrix34d> P;
        std::vector<Eigen::Vector2d> uv;
        std::string bad;
        for (int j; !cancel.load() && (j = next.fetch_add(1)) < b.M;) {
            if (gatherPoint(b, j, P, uv, bad)) {
                sol[j] = problems::triangulatePoint(P, uv, params);
            } else {
                sol[j].status = STATUS_INVALID_INPUT;
                sol[j].message = bad;
            }
            finished[j] = 1;
            if (doneCount.fetch_add(1) + 1 == b.M) {
                std::lock_guard<std::mutex> lock(mu);
                cv.notify_all();
            }
        }
    };
    int threads = params.numThreads == 0 ? cv::getNumThreads() : params.numThreads;
    threads = std::max(1, std::min(threads, std::max(1, b.M)));
    std::vector<std::thread> pool;
    if (threads > 1 || progress) {
        for (int t = 0; t < threads; ++t)
            pool.emplace_back(work);
        std::exception_ptr failure;
        bool stop = false;
        auto finishedCount = [&]() { return doneCount.load(); };
        // Progress first (done = 0), then about every 0.1 s, and once at the end.
        while (!stop) {
            stop = finishedCount() >= b.M;
            if (progress && !cancel.load()) {
                try {
                    if (!progress(finishedCount(), b.M))
                        cancel = true;
                } catch (...) {
                    failure = std::current_exception();
                    cancel = true;
                }
            }
            if (cancel.load() || stop)
                break;
            std::unique_lock<std::mutex> lock(mu);
            cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return finishedCount() >= b.M; });
        }
        for (std::thread& t : pool)
            t.join();
        if (failure)
            std::rethrow_exception(failure);
    } else {
        work();
    }

    Mat out(3, b.M, CV_64F, Scalar(std::numeric_limits<double>::quiet_NaN()));
    for (int j = 0; j < b.M; ++j) {
        PointSolution& s = sol[j];
        if (!finished[j] || !std::isfinite(s.cost) || s.status == STATUS_INVALID_INPUT ||
            s.status == STATUS_INFEASIBLE)
            continue;
        if (!(std::abs(s.X[3]) > 1e-12 * s.X.norm())) {  // at infinity: no Euclidean point
            s.message += std::string(s.message.empty() ? "" : "; ") +
                         "the optimum is a point at infinity (X4 = 0, a direction): points3d holds NaN";
            continue;
        }
        for (int r = 0; r < 3; ++r)
            out.at<double>(r, j) = s.X[3] == 1.0 ? s.X[r] : s.X[r] / s.X[3];
    }
    out.copyTo(points3d);
    fillReport(sol, finished, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), report);
}

void triangulatePoints(InputArray projMatr1, InputArray projMatr2, InputArray projPoints1, InputArray projPoints2,
                       OutputArray points4D) {
    const Matrix34d P1 = cameraFrom(projMatr1, "projMatr1"), P2 = cameraFrom(projMatr2, "projMatr2");
    const Mat x1 = pointsFrom(projPoints1, "projPoints1"), x2 = pointsFrom(projPoints2, "projPoints2");
    if (x1.cols != x2.cols)
        CV_Error(Error::StsBadArg, cv::format("projPoints1 and projPoints2 must hold the same number of points, got %d and %d",
                                              x1.cols, x2.cols));
    const int depth = projPoints1.depth() == CV_64F ? CV_64F : CV_32F;  // cv::triangulatePoints: points1's type
    const Params params;
    std::vector<PointSolution> sol(x1.cols);
    std::vector<Matrix34d> P{P1, P2};
    std::vector<Eigen::Vector2d> uv(2);
    Mat out(4, x1.cols, CV_64F, Scalar(0));
    for (int j = 0; j < x1.cols; ++j) {
        uv[0] = Eigen::Vector2d(x1.at<double>(0, j), x1.at<double>(1, j));
        uv[1] = Eigen::Vector2d(x2.at<double>(0, j), x2.at<double>(1, j));
        if (!uv[0].allFinite() || !uv[1].allFinite())
            continue;
        const PointSolution s = problems::triangulatePoint(P, uv, params);
        if (!std::isfinite(s.cost) || s.status == STATUS_INVALID_INPUT || s.status == STATUS_INFEASIBLE)
            continue;
        for (int r = 0; r < 4; ++r)
            out.at<double>(r, j) = s.X[r];
    }
    out.convertTo(points4D, depth);
}

}  // namespace globalopt
}  // namespace cv
