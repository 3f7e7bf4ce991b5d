#include "problems/estimate_projection.hpp"

#include "bnb/branch_and_bound.hpp"
#include "bnb/conic_builder.hpp"
#include "conic/solver.hpp"
#include "problems/search.hpp"
#include "problems/triangulate_point.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>

namespace cv {
namespace globalopt {
namespace problems {

namespace {

using Clock = std::chrono::steady_clock;
const double kInf = std::numeric_limits<double>::infinity();

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// DESIGN §5's fallback when the DLT puts a point behind: min Σ‖e_j‖ s.t. g_j ≥ 10⁻³ (frame units,
// where the reference depth is 1). Any finite-cost point it returns is a valid start.
bool fallbackStart(const bnb::FractionalProgram& P, Eigen::VectorXd& x) {
    bnb::ConicBuilder B;
    const int d = P.d;
    for (int c = 0; c < d; ++c)
        B.addVariable(-kInf, kInf);
    for (const bnb::Term& t : P.terms) {
        const int tv = B.addVariable(0, kInf, 1.0);
        std::vector<bnb::AffineExpr> cone{bnb::AffineExpr().add(tv, 1.0)};
        for (int k = 0; k < t.E.rows(); ++k) {
            bnb::AffineExpr e;
            for (int c = 0; c < d; ++c)
                if (t.E(k, c) != 0)
                    e.add(c, t.E(k, c));
            cone.push_back(e.plus(t.e0[k]));
        }
        B.addSoc(cone);
        if (!t.convex) {
            bnb::AffineExpr g;
            for (int c = 0; c < d; ++c)
                if (t.a[c] != 0)
                    g.add(c, t.a[c]);
            B.addNonneg(g.plus(t.a0 - 1e-3));
        }
    }
    conic::Solution sol;
    conic::Info info;
    conic::solve(B.finish(), sol, info);
    if (sol.x.size() < d)
        return false;
    x = sol.x.head(d);
    return x.allFinite() && std::isfinite(bnb::cost(P, x));
}

}  // namespace

int minimalPoints(int n, int m) { return ((m + 1) * (n + 1) - 1 + m - 1) / m; }

ProjectionSolution estimateProjection(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, const Params& params) {
    const Clock::time_point start = Clock::now();
    ProjectionSolution out;
    const ProjectionFrame f = makeProjectionFrame(src, dst);
    const int need = minimalPoints(f.n, f.m);
    if (src.rows() < need)
        CV_Error(Error::StsBadArg, cv::format("src must hold at least %d points for a P^%d → P^%d map, got %d", need,
                                              f.n, f.m, int(src.rows())));
    const bnb::Norm norm = static_cast<bnb::Norm>(params.norm);
    auto done = [&]() -> ProjectionSolution {
        out.timeTotal = since(start);
        return out;
    };
    int nullity = 0;
    const Eigen::MatrixXd Hd = frameDLT(f, &nullity);
    if (nullity > 1) {
        out.message = cv::format("degenerate configuration: the correspondences leave a %d-dimensional family of "
                                 "maps (e.g. collinear points for a homography, coplanar points for a 3x4 camera)",
                                 nullity);
        return done();
    }
    const bnb::FractionalProgram unit = frameProgram(f, norm);
    Eigen::VectorXd x;
    bool ok = false;
    if (Hd(f.m, f.n) > 0) {
        x.resize(f.numUnknowns());
        for (int r = 0, k = 0; r <= f.m; ++r)
            for (int c = 0; c <= f.n; ++c)
                if (!(r == f.m && c == f.n))
                    x[k++] = Hd(r, c) / Hd(f.m, f.n);
        ok = std::isfinite(bnb::cost(unit, x));
    }
    if (!ok && !fallbackStart(unit, x)) {
        out.status = STATUS_NUMERICAL_ERROR;
        out.message = "no start with every point at a positive depth (DLT and its SOCP fallback)";
        return done();
    }
    out.startCost = callerCost(f, norm, x);
    const Clock::time_point tPolish = Clock::now();
    Eigen::VectorXd xp;
    double cp = kInf;
    if (polishProgram(params, unit, x, xp, cp))
        x = xp;
    out.timePolish = since(tPolish);
    out.localCost = callerCost(f, norm, x);
    const ProjectionProgram pp = buildProjectionProgram(f, norm, x);
    out.timeInit = since(start) - out.timePolish;

    // ‖r‖ ≤ γ px  ⇔  ‖e‖/g ≤ γ·targetScale/residualScale. OBBT: DESIGN §4, what makes projections fast.
    // Rounds (root, per child), measured with bench/projection.py (60 / 10 trials per size, and every
    // dinosaur and corridor camera): L2_L2 1, 0 — an OBBT solve carries the objective cut, a row over
    // every term, so it costs more than a node's; one root round still certifies at the root (dinosaur
    // 1 split in 36 cameras) and the mean per camera fell 0.179 → 0.137 s (dinosaur), 0.131 → 0.065 s
    // (corridor), 10.9 → 8.4 ms at 100 points. The L1 norms need 2, 1: with 1, 0 they split far more
    // (dinosaur L2_L1 1 → 54 splits, mean 0.82 → 1.09 s; 100 points 141 → 183 ms).
    const double ratio = params.maxReprojError > 0 ? params.maxReprojError * f.targetScale / pp.residualScale : kInf;
    const bool l2 = norm == bnb::Norm::L2_L2;
    const bnb::BnbOptions opt = searchOptions(params, pp.costScale, ratio, l2 ? 1 : 2, l2 ? 0 : 1);
    bnb::BnbResult r;
    double finalPolish = 0;
    const Eigen::VectorXd xbest = runSearch(params, pp.program, pp.xIncumbent, opt, r, &finalPolish);
    copyCounts(r, finalPolish, out);
    if (r.unboundedRegion)  // measured on 6-point resections at 8–10 px noise (samples/paper_experiments.py)
        out.message += "; with few points, maps converging to a degenerate one (a data point in its null space, "
                       "e.g. a camera centred on it) can fit the others as well, and the infimum is then not attained";
    if (std::isfinite(r.cost)) {
        out.H = callerMatrix(f, xbest);
        out.cost = callerCost(f, norm, xbest);
    }
    out.lowerBound = r.lowerBound == kInf ? kInf : r.lowerBound * pp.costScale;
    if (std::isfinite(out.cost) && out.lowerBound > out.cost)
        out.lowerBound = out.cost;
    if (out.status == STATUS_OPTIMAL &&
        !(out.cost - out.lowerBound <= std::max(params.absTol, params.relTol * out.cost) * (1 + 1e-9))) {
        out.status = STATUS_NUMERICAL_ERROR;
        out.message = cv::format("the gap recomputed in the caller's coordinates, %.6g of cost %.6g, is above the tolerance",
                                 out.cost - out.lowerBound, out.cost);
    }
    return done();
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
