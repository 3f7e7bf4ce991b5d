// Triangulates every track of the Oxford dinosaur (36 views, 4983 tracks; data/oxford_dinosaur, see
// data/README.md) three ways and compares them under the usual reprojection error Σ‖r‖² (px²):
//   (a) DLT            a normalised N-view DLT (each view conditioned by the Hartley similarity of its
//                      observations, unit rows, cv::SVD), written here;
//   (b) DLT + LM       (a) refined by Levenberg–Marquardt (cv::LMSolver) on Σ‖r‖²: the local answer;
//   (c) certified      cv::globalopt::triangulatePoints with the default Params (NORM_L2_L2, relTol 1 %),
//                      numThreads = 0 (all cores): every point comes with a certified lower bound.
// Only the public API is used (#include <opencv2/globalopt.hpp>).
//
// Usage: triangulate_dinosaur [DATA_DIR]
//   DATA_DIR holds oxford_dinosaur/ (default: the source tree's data/, compiled in).
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/globalopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#ifndef GLOBALOPT_DATA_DIR
#define GLOBALOPT_DATA_DIR "data"
#endif

namespace go = cv::globalopt;

namespace {

const double NaN = std::numeric_limits<double>::quiet_NaN();

struct Observation {
    int view;
    cv::Vec2d x;
};

struct Dinosaur {
    std::vector<cv::Matx34d> P;                    // one camera per view
    std::vector<std::vector<Observation>> tracks;  // one list of observations per track
    int observations = 0;
};

// Every non-comment line of a whitespace-separated text file, as numbers.
std::vector<std::vector<double>> readNumbers(const std::string& path) {
    std::ifstream in(path);
    if (!in)
        CV_Error(cv::Error::StsError, "cannot open " + path);
    std::vector<std::vector<double>> rows;
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream s(line);
        std::vector<double> row;
        for (double v; s >> v;)
            row.push_back(v);
        if (!row.empty())
            rows.push_back(row);
    }
    return rows;
}

// P_stacked.txt: 108×4, rows 3i..3i+2 = P_i; observations.txt: `point_id view_id x y`, 0-based.
Dinosaur readDinosaur(const std::string& dir) {
    Dinosaur d;
    const auto P = readNumbers(dir + "/P_stacked.txt");
    CV_Assert(!P.empty() && P.size() % 3 == 0);
    for (size_t v = 0; v < P.size(); v += 3) {
        cv::Matx34d Pv;
        for (int r = 0; r < 3; ++r) {
            CV_Assert(P[v + r].size() == 4);
            for (int c = 0; c < 4; ++c)
                Pv(r, c) = P[v + r][c];
        }
        d.P.push_back(Pv);
    }
    for (const auto& o : readNumbers(dir + "/observations.txt")) {
        CV_Assert(o.size() == 4 && o[0] >= 0 && o[1] >= 0 && o[1] < d.P.size());
        const size_t id = static_cast<size_t>(o[0]);
        if (id >= d.tracks.size())
            d.tracks.resize(id + 1);
        d.tracks[id].push_back({static_cast<int>(o[1]), cv::Vec2d(o[2], o[3])});
        ++d.observations;
    }
    return d;
}

// Residuals of X under the track's cameras; false if X is behind one of them (depth P³·[X;1] ≤ 0:
// the data's convention, data/README.md) or not finite.
bool residuals(const Dinosaur& d, const std::vector<Observation>& t, const cv::Vec3d& X, double* cost) {
    *cost = 0;
    bool front = std::isfinite(X[0]) && std::isfinite(X[1]) && std::isfinite(X[2]);
    for (const auto& o : t) {
        const cv::Vec3d y = d.P[o.view] * cv::Vec4d(X[0], X[1], X[2], 1);
        front = front && y[2] > 0;
        const double ru = y[0] / y[2] - o.x[0], rv = y[1] / y[2] - o.x[1];
        *cost += ru * ru + rv * rv;
    }
    return front;
}

// The Hartley conditioning of each view: centroid to 0, mean distance to √2.
std::vector<cv::Matx33d> conditioners(const Dinosaur& d) {
    std::vector<cv::Vec2d> sum(d.P.size(), cv::Vec2d(0, 0));
    std::vector<double> dist(d.P.size(), 0);
    std::vector<int> n(d.P.size(), 0);
    for (const auto& t : d.tracks)
        for (const auto& o : t)
            sum[o.view] += o.x, ++n[o.view];
    for (const auto& t : d.tracks)
        for (const auto& o : t)
            dist[o.view] += cv::norm(o.x - sum[o.view] / std::max(1, n[o.view]));
    std::vector<cv::Matx33d> T(d.P.size());
    for (size_t v = 0; v < T.size(); ++v) {
        const cv::Vec2d c = sum[v] / std::max(1, n[v]);
        const double s = n[v] ? std::sqrt(2.0) * n[v] / std::max(dist[v], 1e-12) : 1.0;
        T[v] = cv::Matx33d(s, 0, -s * c[0], 0, s, -s * c[1], 0, 0, 1);
    }
    return T;
}

// (a) The normalised N-view DLT: the null vector of the stacked rows u·p³ − p¹, v·p³ − p².
cv::Vec3d dlt(const Dinosaur& d, const std::vector<cv::Matx33d>& T, const std::vector<Observation>& t) {
    cv::Mat A(2 * static_cast<int>(t.size()), 4, CV_64F);
    for (size_t i = 0; i < t.size(); ++i) {
        const cv::Matx34d P = T[t[i].view] * d.P[t[i].view];
        const cv::Vec3d x = T[t[i].view] * cv::Vec3d(t[i].x[0], t[i].x[1], 1);
        for (int c = 0; c < 2; ++c) {
            double* a = A.ptr<double>(2 * static_cast<int>(i) + c);
            for (int j = 0; j < 4; ++j)
                a[j] = x[c] * P(2, j) - P(c, j);
            const double s = 1 / std::max(std::hypot(std::hypot(a[0], a[1]), std::hypot(a[2], a[3])), 1e-300);
            for (int j = 0; j < 4; ++j)
                a[j] *= s;
        }
    }
    cv::Mat X;
    cv::SVD::solveZ(A, X);
    const double w = X.at<double>(3);
    if (std::abs(w) < 1e-12 * cv::norm(X))
        return cv::Vec3d(NaN, NaN, NaN);  // at infinity
    return cv::Vec3d(X.at<double>(0) / w, X.at<double>(1) / w, X.at<double>(2) / w);
}

// (b) The reprojection residuals and their Jacobian, for cv::LMSolver.
class Reprojection : public cv::LMSolver::Callback {
public:
    Reprojection(const Dinosaur& d, const std::vector<Observation>& t) : d_(d), t_(t) {}
    bool compute(cv::InputArray param, cv::OutputArray err, cv::OutputArray J) const override {
        const cv::Mat X = param.getMat();
        const cv::Vec4d Xh(X.at<double>(0), X.at<double>(1), X.at<double>(2), 1);
        const int m = 2 * static_cast<int>(t_.size());
        err.create(m, 1, CV_64F);
        cv::Mat e = err.getMat(), Jm;
        if (J.needed()) {
            J.create(m, 3, CV_64F);
            Jm = J.getMat();
        }
        for (size_t i = 0; i < t_.size(); ++i) {
            const cv::Matx34d& P = d_.P[t_[i].view];
            const cv::Vec3d y = P * Xh;
            for (int c = 0; c < 2; ++c) {
                const int r = 2 * static_cast<int>(i) + c;
                e.at<double>(r) = y[c] / y[2] - t_[i].x[c];
                if (!Jm.empty())
                    for (int j = 0; j < 3; ++j)
                        Jm.at<double>(r, j) = (P(c, j) - y[c] / y[2] * P(2, j)) / y[2];
            }
        }
        return true;
    }

private:
    const Dinosaur& d_;
    const std::vector<Observation>& t_;
};

cv::Vec3d refine(const Dinosaur& d, const std::vector<Observation>& t, const cv::Vec3d& X0) {
    if (!std::isfinite(X0[0]))
        return X0;
    cv::Mat X = (cv::Mat_<double>(3, 1) << X0[0], X0[1], X0[2]);
    cv::LMSolver::create(cv::makePtr<Reprojection>(d, t), 200, 1e-12)->run(X);
    return cv::Vec3d(X.at<double>(0), X.at<double>(1), X.at<double>(2));
}

double seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double medianOf(std::vector<double> v) {
    if (v.empty())
        return NaN;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

double meanOf(const std::vector<double>& v) {
    double s = 0;
    for (double x : v)
        s += x;
    return v.empty() ? NaN : s / v.size();
}

const char* statusName(int s) {
    static const char* names[] = {"OPTIMAL",    "ITERATION_LIMIT", "TIME_LIMIT",
                                  "INFEASIBLE", "NUMERICAL_ERROR", "INVALID_INPUT"};
    return s >= 0 && s < 6 ? names[s] : "?";
}

struct Method {
    explicit Method(const char* n) : name(n) {}
    const char* name;
    std::vector<double> cost, time;  // per track; time in s
    int behind = 0;                  // tracks whose point is behind a camera (or not finite)
    double wall = 0;
};

void printRow(const Method& m, int observations) {
    double total = 0;
    int n = 0;
    for (double c : m.cost)
        if (std::isfinite(c))
            total += c, ++n;
    std::printf("%-26s %6d %6d %14.3f %10.4f %8.4f %10.3f %10.3f %9.3f\n", m.name, n, m.behind, total,
                total / std::max(1, n), std::sqrt(total / observations), 1e3 * medianOf(m.time),
                1e3 * meanOf(m.time), m.wall);
}

}  // namespace

int main(int argc, char** argv) {
    const std::string dir = std::string(argc > 1 ? argv[1] : GLOBALOPT_DATA_DIR) + "/oxford_dinosaur";
    Dinosaur d;
    try {
        d = readDinosaur(dir);
    } catch (const cv::Exception& e) {
        std::fprintf(stderr, "triangulate_dinosaur: %s\nusage: triangulate_dinosaur [DATA_DIR]\n",
                     e.err.c_str());
        return 2;
    }
    const int M = static_cast<int>(d.tracks.size()), V = static_cast<int>(d.P.size());
    std::printf("triangulate_dinosaur: %s: %d views, %d tracks, %d observations\n\n", dir.c_str(), V, M,
                d.observations);

    // (a) and (b), one track after the other on this thread.
    const std::vector<cv::Matx33d> T = conditioners(d);
    Method a("DLT"), b("DLT + LM (cv::LMSolver)"), c("certified (globalopt)");
    std::vector<cv::Vec3d> Xa(M), Xb(M);
    for (Method* m : {&a, &b}) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < M; ++i) {
            const auto ti = std::chrono::steady_clock::now();
            if (m == &a)
                Xa[i] = dlt(d, T, d.tracks[i]);
            else
                Xb[i] = refine(d, d.tracks[i], Xa[i]);
            m->time.push_back(seconds(ti) + (m == &b ? a.time[i] : 0));  // (b) includes its DLT start
            double cost;
            m->behind += !residuals(d, d.tracks[i], m == &a ? Xa[i] : Xb[i], &cost);
            m->cost.push_back(cost);
        }
        m->wall = seconds(t0) + (m == &b ? a.wall : 0);
    }

    // (c) The certified method: one 2×M array per view, NaN where the track is not seen.
    std::vector<cv::Mat> points2d(V, cv::Mat(2, M, CV_64F, cv::Scalar(NaN)));
    for (auto& x : points2d)
        x = x.clone();
    for (int i = 0; i < M; ++i)
        for (const auto& o : d.tracks[i])
            points2d[o.view].at<double>(0, i) = o.x[0], points2d[o.view].at<double>(1, i) = o.x[1];
    std::vector<cv::Mat> Ps;
    for (const auto& P : d.P)
        Ps.push_back(cv::Mat(P).clone());
    go::Params params;  // NORM_L2_L2, relTol 0.01
    params.numThreads = 0;
    go::Report report;
    cv::Mat X3;
    const auto t0 = std::chrono::steady_clock::now();
    go::triangulatePoints(points2d, Ps, X3, params, report);
    c.wall = seconds(t0);
    c.time = report.itemTime;
    std::map<int, int> statuses;
    double recost = 0;  // largest |itemCost − cost recomputed here from the returned point|, relative
    for (int i = 0; i < M; ++i) {
        const cv::Vec3d X(X3.at<double>(0, i), X3.at<double>(1, i), X3.at<double>(2, i));
        double cost;
        c.behind += !residuals(d, d.tracks[i], X, &cost);
        c.cost.push_back(report.itemCost[i]);
        ++statuses[report.itemStatus[i]];
        if (std::isfinite(cost))
            recost = std::max(recost, std::abs(cost - report.itemCost[i]) / (1 + cost));
    }

    std::printf("%-26s %6s %6s %14s %10s %8s %10s %10s %9s\n", "method", "points", "behind", "total (px^2)",
                "mean", "RMS px", "median ms", "mean ms", "wall s");
    for (const Method* m : {&a, &b, &c})
        printRow(*m, d.observations);
    std::printf("(DLT, DLT + LM: one thread; certified: numThreads = 0, %d threads; its per-point times are\n"
                " report.itemTime. RMS over all %d observations.)\n\n",
                cv::getNumThreads(), d.observations);

    const int optimal = statuses[go::STATUS_OPTIMAL];
    std::printf("certified: %d of %d points STATUS_OPTIMAL (%.1f %%)", optimal, M, 100.0 * optimal / M);
    for (const auto& s : statuses)
        if (s.first != go::STATUS_OPTIMAL)
            std::printf(", %d %s", s.second, statusName(s.first));
    std::printf("\n  sum of certified lower bounds %.3f px^2: no triangulation of these tracks costs less\n",
                report.lowerBound);
    std::printf("  itemCost vs the cost of the returned points recomputed here: max rel. difference %.1e\n",
                recost);

    // Compare (c) with (b) point by point, where both points are in front of their cameras.
    int below = 0, above = 0, same = 0;
    std::vector<std::pair<double, int>> gains;
    for (int i = 0; i < M; ++i) {
        const double cb = b.cost[i], cc = c.cost[i];
        double dummy;
        if (!std::isfinite(cb) || !std::isfinite(cc) || !residuals(d, d.tracks[i], Xb[i], &dummy))
            continue;
        const double tol = 1e-6 * (1 + cb);
        if (cc < cb - tol)
            ++below, gains.push_back({cb - cc, i});
        else if (cc > cb + tol)
            ++above;
        else
            ++same;
    }
    std::printf("certified vs DLT + LM, per point (difference > 1e-6·(1 + cost)): %d below, %d above, "
                "%d equal\n",
                below, above, same);
    std::sort(gains.rbegin(), gains.rend());
    for (size_t k = 0; k < std::min<size_t>(3, gains.size()); ++k) {
        const int i = gains[k].second;
        std::printf(
            "  track %d (%zu views): DLT + LM stopped at %.4f px^2, the global optimum is %.4f px^2\n", i,
            d.tracks[i].size(), b.cost[i], c.cost[i]);
    }
    std::printf("\n%s\n", report.brief().c_str());
    return 0;
}
