#include "problems/triangulate_point.hpp"

#include "bnb/branch_and_bound.hpp"
#include "polish/gauss_newton.hpp"
#include "polish/ipopt_polish.hpp"
#include "polish/ray_search.hpp"
#include "problems/linear_triangulation.hpp"
#include "problems/search.hpp"
#include "bnb/conic_builder.hpp"
#include "conic/solver.hpp"


#include <Eigen/LU>
#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>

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

}  // namespace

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

namespace {

// The centres of the cameras (Euclidean) and the scene's size seen from X (the largest distance from X
// to a centre). False when X is at infinity or a camera is affine (no centre to be near).
bool centresAround(const std::vector<Matrix34d>& P, const Eigen::Vector4d& X, std::vector<Eigen::Vector3d>& centres,
                   double& scale) {
    if (!(std::abs(X[3]) > 0))
        return false;
    const Eigen::Vector3d x = X.head<3>() / X[3];
    scale = 0;
    centres.clear();
    for (const Matrix34d& Pi : P) {
        const Eigen::Vector4d c = cameraCentre(Pi);
        if (!(std::abs(c[3]) > 0))
            return false;
        centres.push_back(c.head<3>() / c[3]);
        scale = std::max(scale, (centres.back() - x).norm());
    }
    return true;
}

// Camera k's ray through its observation, from its centre: the unit direction in front of it.
bool centreRay(const Matrix34d& Pk, const Eigen::Vector2d& uvk, Eigen::Vector3d& d) {
    d = Pk.leftCols<3>().partialPivLu().solve(Eigen::Vector3d(uvk[0], uvk[1], 1.0));
    if (!d.allFinite() || d.norm() == 0)
        return false;
    d.normalize();
    if (Pk.row(2).head<3>().dot(d) < 0)
        d = -d;
    return true;
}

Eigen::Vector4d euclidean(const Eigen::Vector3d& y) { return Eigen::Vector4d(y[0], y[1], y[2], 1.0); }

// A constrained optimum at a camera centre (the point just in front of camera k) is an infimum, not
// a minimum: along camera k's ray through its observation, camera k's residual is 0 and the others'
// cost tends to their cost of the centre. A float point that lands on the centre gets an arbitrary
// direction from camera k, so its cost can be far above the certified bound (seen: 2.18 against
// 1.46). When X is that close to a centre, points on that ray a little way out (10⁻¹⁰ to 10⁻³ of the
// scene's size) are tried and the cheapest kept: every candidate's cost is computed, none is assumed.
// Returns the (possibly) moved point.
Eigen::Vector4d pullOffCameraCentre(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv,
                                    ErrorNorm norm, const Eigen::Vector4d& X, double& cost) {
    std::vector<Eigen::Vector3d> centres;
    double scale = 0;
    if (!centresAround(P, X, centres, scale))
        return X;
    const Eigen::Vector3d x = X.head<3>() / X[3];
    Eigen::Vector4d best = X;
    Eigen::Vector3d d;
    for (size_t k = 0; k < P.size(); ++k) {
        if (!((centres[k] - x).norm() <= 1e-4 * scale) || !centreRay(P[k], uv[k], d))
            continue;
        for (double t = 1e-10; t <= 1.5e-3; t *= 10) {
            const Eigen::Vector4d Y = euclidean(centres[k] + t * scale * d);
            const double c = reprojectionCost(P, uv, norm, Y);
            if (c < cost) {
                cost = c;
                best = Y;
            }
        }
    }
    return best;
}

// The point the program is built at (its chart and its scaling: every camera's depth there is 1).
// A start at a camera centre (the constrained optimum of a camera facing away, seen) has depth ~1e-10
// in that camera, whose scaled matrix is then ~1e10 and every relaxation garbage: the program is built
// at 10⁻² of the scene's size out along that camera's ray instead — a worse but well-scaled start; the
// search finds the better points near the centre itself.
Eigen::Vector4d scalingPoint(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv, ErrorNorm norm,
                             const Eigen::Vector4d& X) {
    std::vector<Eigen::Vector3d> centres;
    double scale = 0;
    if (!centresAround(P, X, centres, scale))
        return X;
    const Eigen::Vector3d x = X.head<3>() / X[3];
    Eigen::Vector3d d;
    for (size_t k = 0; k < P.size(); ++k) {
        if (!((centres[k] - x).norm() <= 1e-3 * scale) || !centreRay(P[k], uv[k], d))
            continue;
        for (double t = 1e-2; t >= 1e-4; t /= 10) {
            const Eigen::Vector4d Y = euclidean(centres[k] + t * scale * d);
            if (std::isfinite(reprojectionCost(P, uv, norm, Y)))
                return Y;
        }
    }
    return X;
}

// Whether no point with X₄ ≥ 0 is strictly in front of every camera, certified. Those points form a
// cone, so if there is one there is one on a face ‖X‖∞ = 1 of the box [−1, 1]³ × [0, 1]: on each of
// its 7 faces (X_c = ±1, X₄ = 1) the LP max t s.t. ĝ_i(X) ≥ t (ĝ_i the normalised depths) must have a
// certified bound max t < 0. (On the whole box max t = 0, at X = 0, which no bound can separate from
// a feasible point.) socpStart's own infeasibility ray cannot be certified: its variables are
// unbounded, so any rounding in the ray's residual spoils the Farkas check.
bool certifiedNoPointInFront(const std::vector<Matrix34d>& P) {
    for (int face = 0; face < 7; ++face) {
        const int fixed = face / 2;                  // X_fixed = value: ±1 for c < 3, X₄ = 1 (face 6)
        const double value = face % 2 ? -1.0 : 1.0;
        bnb::ConicBuilder B;
        for (int c = 0; c < 4; ++c)
            B.addVariable(c < 3 ? -1.0 : 0.0, 1.0);
        const int t = B.addVariable(-1.0, 1.0, -1.0);  // minimise −t
        for (int c = 0; c < 4; ++c) {  // the box, imposed (a builder's bounds only state where it holds)
            if (c == fixed) {
                B.addEquality(bnb::AffineExpr().add(c, 1.0).plus(-value));
                continue;
            }
            B.addNonneg(bnb::AffineExpr().add(c, 1.0).plus(c == 3 ? 0.0 : 1.0));
            B.addNonneg(bnb::AffineExpr().add(c, -1.0).plus(1.0));
        }
        for (const Matrix34d& Pi : P) {
            const double s = 1.0 / Pi.row(2).norm();
            bnb::AffineExpr g;
            for (int c = 0; c < 4; ++c)
                g.add(c, s * Pi(2, c));
            B.addNonneg(g.add(t, -1.0));
        }
        conic::Solution sol;
        conic::Info info;
        conic::solve(B.finish(), sol, info);
        if (!(info.lowerBound > 0))  // min −t > 0 on this face: every X on it is behind some camera
            return false;
    }
    return true;
}

// DESIGN §5's fallback start: min Σ_i ‖ê_i(X)‖ over homogeneous X with every normalised depth
// ĝ_i = P_i.row(2)·X/‖P_i.row(2)‖ ≥ 10⁻³/n, Σ ĝ_i = 1 and X₄ ≥ 0 (ê_i the residual times ĝ_i). Returns
// false with *infeasible set when no X is in front of every camera (certified).
bool socpStart(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv, Eigen::Vector4d& X,
               bool* infeasible) {
    *infeasible = false;
    const int n = static_cast<int>(P.size());
    bnb::ConicBuilder B;
    for (int c = 0; c < 4; ++c)
        B.addVariable(-kInf, kInf);
    bnb::AffineExpr sum;
    for (int i = 0; i < n; ++i) {
        const double s = 1.0 / P[i].row(2).norm();
        bnb::AffineExpr g;
        for (int c = 0; c < 4; ++c) {
            g.add(c, s * P[i](2, c));
            sum.add(c, s * P[i](2, c));
        }
        B.addNonneg(g.plus(-1e-3 / n));
        const int t = B.addVariable(0, kInf, 1.0);
        bnb::AffineExpr e0, e1;
        for (int c = 0; c < 4; ++c) {
            e0.add(c, s * (P[i](0, c) - uv[i][0] * P[i](2, c)));
            e1.add(c, s * (P[i](1, c) - uv[i][1] * P[i](2, c)));
        }
        B.addSoc({bnb::AffineExpr().add(t, 1.0), e0, e1});
    }
    B.addNonneg(bnb::AffineExpr().add(3, 1.0));
    B.addEquality(sum.plus(-1.0));
    conic::Solution sol;
    conic::Info info;
    conic::solve(B.finish(), sol, info);
    if (info.status == conic::Status::PRIMAL_INFEASIBLE) {
        *infeasible = info.infeasibilityCertified || certifiedNoPointInFront(P);
        return false;
    }
    if (sol.x.size() < 4)
        return false;
    X = sol.x.head<4>();
    // X₄ ≥ 0 holds to the solver's tolerance: a tiny negative X₄ is the plane at infinity.
    if (X[3] < 0 && X[3] > -1e-7 * X.norm())
        X[3] = 0;
    return normaliseInFront(P, X);
}

}  // namespace

namespace {

// The linear start (DLT over all views); if it is not in front of every camera, the best in-front
// two-view DLT over all pairs, then the SOCP of socpStart (§5: "the DLT start can violate cheirality").
bool linearStart(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv, ErrorNorm norm,
                 Eigen::Vector4d& X, bool* infeasible) {
    *infeasible = false;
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
    if (std::isfinite(best))
        return true;
    return socpStart(P, uv, X, infeasible);
}

}  // namespace

bool polishProgram(const Params& params, const bnb::FractionalProgram& program, const Eigen::VectorXd& x0,
                   Eigen::VectorXd& x, double& cost, bool final) {
    if (!params.polish)
        return false;
    if (final && program.norm != bnb::Norm::L2_L2 && params.localSolver == LOCAL_AUTO) {
        Params native = params;
        native.localSolver = LOCAL_NATIVE;
        Eigen::VectorXd xn = x0;
        double cn = bnb::cost(program, x0);
        polishProgram(native, program, x0, xn, cn);
        polish::PolishResult r = polish::polishIpopt(program, xn);
        // A kink where a view's residual vanishes, which both stop short of, lies on that view's
        // ray: searched there too (ray_search.hpp).
        const polish::PolishResult onRay = polish::polishAlongRays(program, r.x);
        if (onRay.cost < r.cost)
            r = onRay;
        x = r.x;
        cost = r.cost;
        return cost < bnb::cost(program, x0);
    }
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
        if (camerasShareCentre(P)) {
            out.status = STATUS_INVALID_INPUT;
            out.message = "the cameras that see this point share one centre (no parallax)";
            out.timeTotal = std::chrono::duration<double>(Clock::now() - start).count();
            return out;
        }
        Eigen::Vector4d X;
        bool infeasible = false;
        if (!linearStart(P, uv, params.norm, X, &infeasible)) {
            out.status = infeasible ? STATUS_INFEASIBLE : STATUS_NUMERICAL_ERROR;
            out.message = infeasible ? "no point lies in front of every camera that sees it (certified)"
                                     : "no start in front of every camera (DLT, pairs and the SOCP fallback)";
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
        const Eigen::Vector4d Xlocal = X;
        X = scalingPoint(P, uv, params.norm, X);
        tp = buildTriangulationProgram(P, uv, norm, X);
        out.timeInit = std::chrono::duration<double>(Clock::now() - start).count() - out.timePolish;

        bnb::BnbResult r;
        double finalPolish = 0;
        Eigen::VectorXd xbest;
        // The rule's reference first; when its chart leaves the search without a certificate for a
        // numerical reason (an unbounded γ-region, boxes too small to split), every other view in turn.
        for (int attempt = 0; attempt < static_cast<int>(P.size()); ++attempt) {
            if (attempt > 0) {
                TriangulationProgramOptions o;
                o.reference = (tp.reference + 1) % static_cast<int>(P.size());
                tp = buildTriangulationProgram(P, uv, norm, X, o);
            }
            const double ratio = params.maxReprojError > 0 ? params.maxReprojError / tp.residualScale : kInf;
            const bnb::BnbOptions opt = searchOptions(params, tp.costScale, ratio, 0, 0);  // OBBT: measured, no gain
            xbest = runSearch(params, tp.program, tp.yIncumbent, opt, r, &finalPolish);
            copyCounts(r, finalPolish, out);
            if (r.status != STATUS_NUMERICAL_ERROR || !std::isfinite(r.cost))
                break;
        }
        if (std::isfinite(r.cost)) {
            Eigen::Vector4d Xr = pointFromChart(tp, xbest);
            if (Xr[3] < 0)
                Xr = -Xr;
            out.X = Xr.normalized();
            // Re-evaluated in the caller's frame and units at the point the user gets (Euclidean when it
            // is finite): the number the user can check.
            if (std::abs(out.X[3]) > 1e-12 * out.X.norm()) {
                const Eigen::Vector4d Xe = euclidean(out.X.head<3>() / out.X[3]);
                if (std::isfinite(reprojectionCost(P, uv, params.norm, Xe)))
                    out.X = Xe;  // exactly the (x, 1) whose x the batch form returns
            }
            out.cost = reprojectionCost(P, uv, params.norm, out.X);
            if (!std::isfinite(out.cost)) {  // rounding put it on a principal plane: keep the start
                out.X = X;
                out.cost = reprojectionCost(P, uv, params.norm, X);
            }
            if (out.localCost < out.cost) {  // never above the local solution (the search began elsewhere)
                out.X = Xlocal;
                out.cost = out.localCost;
            }
            out.X = pullOffCameraCentre(P, uv, params.norm, out.X, out.cost);
        }
        out.lowerBound = r.lowerBound == kInf ? kInf : r.lowerBound * tp.costScale;
        if (std::isfinite(out.cost) && out.lowerBound > out.cost)
            out.lowerBound = out.cost;
        if (out.status == STATUS_OPTIMAL &&
            !(out.cost - out.lowerBound <= std::max(params.absTol, params.relTol * out.cost) * (1 + 1e-9)))
        {
            out.status = STATUS_NUMERICAL_ERROR;  // the pixel re-evaluation disagrees beyond rounding
            out.message = "the cost re-evaluated at the returned point exceeds the certified bound by more "
                          "than the tolerance";
        }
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
