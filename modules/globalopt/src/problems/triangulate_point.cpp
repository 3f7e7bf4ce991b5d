#include "problems/triangulate_point.hpp"

#include "bnb/branch_and_bound.hpp"
#include "polish/gauss_newton.hpp"
#include "polish/ipopt_polish.hpp"
#include "problems/linear_triangulation.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace cv {
namespace globalopt {
namespace problems {

namespace {

using Clock = std::chrono::steady_clock;
const double kInf = std::numeric_limits<double>::infinity();

// X with X₄ ≥ 0 (the sign fixed so), and in front of every camera: P_i.row(2)·X > 0.
bool normaliseInFront(const std::vector<Matrix34d>& P, Eigen::Vector4d& X) {
    if (!X.allFinite() || X.norm() == 0)
        return false;
    if (X[3] < 0)
        X = -X;
    X.normalize();
    for (const Matrix34d& Pi : P)
        if (!(Pi.row(2).dot(X) > 0))
            return false;
    return true;
}

double reprojectionCost(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv,
                        ErrorNorm norm, const Eigen::Vector4d& X) {
    double c = 0;
    for (size_t i = 0; i < P.size(); ++i) {
        const Eigen::Vector3d x = P[i] * X;
        if (!(x[2] > 0))
            return kInf;
        const Eigen::Vector2d r(x[0] / x[2] - uv[i][0], x[1] / x[2] - uv[i][1]);
        c += norm == NORM_L2_L2 ? r.squaredNorm() : norm == NORM_L2_L1 ? r.norm() : r.lpNorm<1>();
    }
    return c;
}

// The linear start (DLT over all views); if it is not in front of every camera, the best in-front
// two-view DLT over all pairs (§5: "the DLT start can violate cheirality").
bool linearStart(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv, ErrorNorm norm,
                 Eigen::Vector4d& X) {
    X = triangulateDLT(P, uv);
    if (normaliseInFront(P, X))
        return true;
    double best = kInf;
    const int n = static_cast<int>(P.size());
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            Eigen::Vector4d Y = triangulateDLT({P[i], P[j]}, {uv[i], uv[j]});
            if (!normaliseInFront(P, Y))
                continue;
            const double c = reprojectionCost(P, uv, norm, Y);
            if (c < best) {
                best = c;
                X = Y;
            }
        }
    return std::isfinite(best);
}

}  // namespace

bool polishProgram(const Params& params, const bnb::FractionalProgram& program, const Eigen::VectorXd& x0,
                   Eigen::VectorXd& x, double& cost) {
    if (!params.polish)
        return false;
    // Native (LM / IRLS) by default: Ipopt's fixed cost per call (~4 ms, issue note) is 100–1000× the
    // native polish on a 3-unknown problem, and both reach the same minima (test_polish.cpp).
    const bool native = params.localSolver == LOCAL_AUTO || params.localSolver == LOCAL_NATIVE;
    polish::PolishOptions o;
    if (program.norm != bnb::Norm::L2_L2)
        o.maxIterations = 1000;  // IRLS converges linearly where a residual vanishes
    const polish::PolishResult r =
        native ? polish::polishGaussNewton(program, x0, o) : polish::polishIpopt(program, x0);
    x = r.x;
    cost = r.cost;
    return r.improved;
}

PointSolution triangulatePoint(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv,
                               const Params& params) {
    const Clock::time_point start = Clock::now();
    PointSolution out;
    const bnb::Norm norm = static_cast<bnb::Norm>(params.norm);
    try {
        Eigen::Vector4d X;
        if (!linearStart(P, uv, params.norm, X)) {
            out.status = STATUS_NUMERICAL_ERROR;
            out.message = "no linear start lies in front of every camera";
            out.timeTotal = std::chrono::duration<double>(Clock::now() - start).count();
            return out;
        }
        out.startCost = reprojectionCost(P, uv, params.norm, X);
        // Polish in the chart of the start, then rebuild the chart (and its scaling) at the polished
        // point, so that the numbers the SOCPs see are O(1) there (§2).
        TriangulationProgram tp = buildTriangulationProgram(P, uv, norm, X);
        Eigen::VectorXd y = tp.yIncumbent, yp;
        double cp = kInf;
        const Clock::time_point tPolish = Clock::now();
        if (polishProgram(params, tp.program, y, yp, cp)) {
            const Eigen::Vector4d Xp = pointFromChart(tp, yp);
            Eigen::Vector4d Xn = Xp;
            if (normaliseInFront(P, Xn))
                X = Xn;
        }
        out.timePolish = std::chrono::duration<double>(Clock::now() - tPolish).count();
        out.localCost = reprojectionCost(P, uv, params.norm, X);
        tp = buildTriangulationProgram(P, uv, norm, X);
        out.timeInit = std::chrono::duration<double>(Clock::now() - start).count() - out.timePolish;

        bnb::BnbOptions opt;
        opt.relTol = params.relTol;
        opt.absTol = params.absTol / tp.costScale;
        opt.maxIterations = params.maxIterations;
        opt.timeLimit = params.timeLimit;
        if (const char* v = std::getenv("GLOBALOPT_OBBT"))  // measurement hook: "root,child"
            std::sscanf(v, "%d,%d", &opt.obbtRootRounds, &opt.obbtChildRounds);
        if (const char* v = std::getenv("GLOBALOPT_RELAX"))  // measurement hook: 0 envelope 1 secant 2 linear
            opt.autoKind = false, opt.kind = static_cast<bnb::RelaxationKind>(std::atoi(v));
        if (params.maxReprojError > 0)
            opt.ratioBound = params.maxReprojError / tp.residualScale;
        if (params.polish)
            opt.localSolver = [&params](const bnb::FractionalProgram& p, const Eigen::VectorXd& x0,
                                        Eigen::VectorXd& x, double& c) { return polishProgram(params, p, x0, x, c); };
        const bnb::BnbResult r = bnb::branchAndBound(tp.program, tp.yIncumbent, opt);
        out.status = r.status;
        out.message = r.message;
        out.iterations = r.iterations;
        out.nodes = r.nodes;
        out.socpSolves = r.socpSolves;
        out.socpIterations = r.socpIterations;
        out.timeSocp = r.timeSocp;
        out.timePolish += r.timePolish;
        out.timeInit += r.timeInit;
        if (std::isfinite(r.cost)) {
            Eigen::Vector4d Xr = pointFromChart(tp, r.x);
            if (Xr[3] < 0)
                Xr = -Xr;
            out.X = Xr.normalized();
            // Re-evaluated in the caller's frame and units: the number the user can check.
            out.cost = reprojectionCost(P, uv, params.norm, out.X);
            if (!std::isfinite(out.cost)) {  // rounding put it on a principal plane: keep the start
                out.X = X;
                out.cost = reprojectionCost(P, uv, params.norm, X);
            }
        }
        out.lowerBound = r.lowerBound == kInf ? kInf : r.lowerBound * tp.costScale;
        if (std::isfinite(out.cost) && out.lowerBound > out.cost)
            out.lowerBound = out.cost;
        if (out.status == STATUS_OPTIMAL &&
            !(out.cost - out.lowerBound <= std::max(params.absTol, params.relTol * out.cost) * (1 + 1e-9)))
            out.status = STATUS_NUMERICAL_ERROR;  // the pixel re-evaluation disagrees beyond rounding
    } catch (const cv::Exception& e) {
        out = PointSolution();
        out.status = STATUS_INVALID_INPUT;
        out.message = e.err;
    }
    out.timeTotal = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
