// γ-initialisation (DESIGN.md §5). The region {ratio_j ≤ ρ} is convex: ‖e_j‖ ≤ ρ·g_j is a second-order
// cone (L2 norms), ‖e_j‖₁ ≤ ρ·g_j the 2^m linear rows ρ·g_j − σᵀe_j ≥ 0, σ ∈ {±1}^m (L1_L1; no extra
// variables, so every variable of the problem is x and bounded by the trial box). Solved only for the
// branching set and the directions outside its span; the rest follows by propagation (§5: "for the
// branching set only … this cut the conic solves per point by 31–53 %").
#include "bnb/gamma_init.hpp"

#include "bnb/bounds_propagation.hpp"
#include "bnb/conic_builder.hpp"

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace bnb {

namespace {

const double kInf = std::numeric_limits<double>::infinity();


AffineExpr affine(const Eigen::VectorXd& coef, double c0, double k = 1.0) {
    AffineExpr r;
    for (int c = 0; c < coef.size(); ++c)
        r.add(c, k * coef[c]);
    return r.plus(k * c0);
}

// The region ∩ {lo ≤ x ≤ hi}; the objective is set per solve with updateC.
conic::Problem regionProblem(const FractionalProgram& P, double rho, const Eigen::VectorXd& lo,
                             const Eigen::VectorXd& hi) {
    ConicBuilder B;
    const int d = P.d;
    for (int c = 0; c < d; ++c) {
        B.addVariable(lo[c], hi[c]);
        B.addNonneg(AffineExpr().add(c, 1.0).plus(-lo[c]));
        B.addNonneg(AffineExpr().add(c, -1.0).plus(hi[c]));
    }
    for (const Inequality& q : P.inequalities)
        B.addNonneg(affine(q.a, q.a0));
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d);
    for (const Term& t : P.terms) {
        const int m = static_cast<int>(t.E.rows());
        const Eigen::VectorXd& a = t.convex ? zero : t.a;
        const double a0 = t.convex ? 1.0 : t.a0;
        if (P.norm == Norm::L1_L1) {
            for (int mask = 0; mask < (1 << m); ++mask) {
                AffineExpr row = affine(a, a0, rho);
                for (int j = 0; j < m; ++j) {
                    const double s = (mask >> j) & 1 ? -1.0 : 1.0;
                    for (int c = 0; c < d; ++c)
                        row.add(c, -s * t.E(j, c));
                    row.plus(-s * t.e0[j]);
                }
                B.addNonneg(row);
            }
        } else {
            std::vector<AffineExpr> cone{affine(a, a0, rho)};
            for (int j = 0; j < m; ++j)
                cone.push_back(affine(t.E.row(j).transpose(), t.e0[j]));
            B.addSoc(cone);
        }
    }
    return B.finish();
}

}  // namespace

GammaResult gammaInitialBox(const FractionalProgram& P, const BranchingSet& set, double rho,
                            const Eigen::VectorXd& centre, SolveCounters& counters) {
    GammaResult res;
    const int d = P.d, N = P.numTerms(), r = set.rank;
    if (!(rho > 0) || !std::isfinite(rho))
        CV_Error(Error::StsBadArg, cv::format("rho must be finite and > 0, got %g", rho));
    const double scale = 1.0 + centre.cwiseAbs().maxCoeff();
    NodeBox& box = res.box;
    XBoxMap& map = res.xmap;
    for (double R = 1e3 * scale; R <= 1e9 * scale; R *= 1e3) {
        const Eigen::VectorXd lo = centre.array() - R, hi = centre.array() + R;
        conic::Problem prob = regionProblem(P, rho, lo, hi);
        // A box needs valid bounds, not tight ones: the certified bound is valid at any accuracy, and a
        // depth range 1e-4 wider costs nothing downstream. Measured on 1000 dinosaur tracks: interior-
        // point iterations 45120 (1e-8) → 39701 (1e-6) → 33446 (1e-4), every point still certified at
        // the root and the summed lower bound unchanged to 4 digits.
        conic::Settings settings;
        settings.gapAbsTol = settings.gapRelTol = 1e-4;
        conic::Solver solver(prob, settings);
        bool first = true;
        // min and max of cᵀx + c0 over region ∩ trial box, certified; false (status set) on failure.
        auto range = [&](const Eigen::VectorXd& c, double c0, double& vmin, double& vmax) -> bool {
            for (int sgn = 1; sgn >= -1; sgn -= 2) {
                conic::Vector cost = conic::Vector::Zero(prob.numVariables());
                cost.head(d) = sgn * c;
                solver.updateC(cost);
                solver.solve();
                counters.add(solver.info(), first);
                first = false;
                const conic::Info& info = solver.info();
                if (info.status == conic::Status::PRIMAL_INFEASIBLE && info.infeasibilityCertified) {
                    res.status = GammaStatus::EMPTY;
                    res.message = "the γ-region is empty (certified infeasible)";
                    return false;
                }
                const double lb = info.lowerBound;
                if (!std::isfinite(lb)) {
                    res.status = GammaStatus::NUMERICAL;
                    res.message = "a γ-initialisation bound could not be certified";
                    return false;
                }
                if (sgn > 0)
                    vmin = roundedDown(lb + c0);
                else
                    vmax = roundedUp(-lb + c0);
            }
            return true;
        };
        // 1. The branching denominators (§5: the branching set only).
        box.L = Eigen::VectorXd::Constant(N, -kInf);
        box.U = Eigen::VectorXd::Constant(N, kInf);
        for (int k = 0; k < r; ++k) {
            const Term& t = P.terms[set.terms[k]];
            if (!range(t.a, t.a0, box.L[set.terms[k]], box.U[set.terms[k]]))
                return res;
            box.L[set.terms[k]] = std::max(box.L[set.terms[k]], 0.0);
        }
        // 2. The others by propagation over the trial box; their own solves where it leaves them
        //    unbounded or reaching 0.
        box.xlo = lo;
        box.xhi = hi;
        if (!propagateBounds(set, box, true)) {
            res.status = GammaStatus::EMPTY;
            res.message = "the γ-region is empty (bounds propagation)";
            return res;
        }
        for (int i = 0; i < N; ++i) {
            // A term in the span has finite bounds from propagation; only its lower bound may reach 0,
            // and that is floored below (L ≥ 1e-9·U) like every other: solving for it was measured to cost
            // up to 233 extra solves on a dinosaur camera with outlier tracks (γ ≈ 70 px) for no
            // certificate that the floor does not also give.
            if (P.terms[i].convex || set.positionInB(i) >= 0 || std::isfinite(box.U[i]))
                continue;
            double vmin = 0, vmax = 0;
            if (!range(P.terms[i].a, P.terms[i].a0, vmin, vmax))
                return res;
            box.L[i] = std::max(box.L[i], vmin);
            box.U[i] = std::min(box.U[i], vmax);
        }
        // 3. An x-box: the branching rows completed by numerator rows (ranges ±ρ·U_i), and solves for
        //    any direction they leave open.
        map = makeXBoxMap(P, set, rho, box.U);
        if (!map.valid) {
            res.status = GammaStatus::NUMERICAL;
            res.message = "no well-conditioned set of rows bounds the unknowns";
            return res;
        }
        for (int k = 0; k < d - r; ++k)
            if (map.solved[k] && !range(map.rows.row(r + k).transpose(), 0.0, map.fixedLo[k], map.fixedHi[k]))
                return res;
        Eigen::VectorXd xlo, xhi;
        xBoxFromDenominators(map, set, box.L, box.U, xlo, xhi);
        const double margin = 1e-3 * R;
        auto insideTrial = [&]() {
            bool in = true;
            for (int c = 0; c < d; ++c)
                in = in && xlo[c] > lo[c] + margin && xhi[c] < hi[c] - margin;
            return in;
        };
        if (!insideTrial()) {
            // The rows' parallelepiped can be far larger than the region when they are nearly dependent
            // (distant points over a short baseline): the coordinates' own ranges, 2d more solves.
            for (int c = 0; c < d; ++c) {
                double vmin = 0, vmax = 0;
                if (!range(Eigen::VectorXd::Unit(d, c), 0.0, vmin, vmax))
                    return res;
                xlo[c] = std::max(xlo[c], vmin);
                xhi[c] = std::min(xhi[c], vmax);
            }
            if (!insideTrial())
                continue;
        }
        // Every bound holds on region ∩ trial box and the x-box they imply lies strictly inside the
        // trial box; the region is convex and contains `centre`, so it lies inside the trial box
        // altogether and the bounds hold on all of it.
        box.xlo = xlo.cwiseMax(lo);
        box.xhi = xhi.cwiseMin(hi);
        for (int i = 0; i < N; ++i) {
            if (P.terms[i].convex) {
                box.L[i] = box.U[i] = 1.0;
                continue;
            }
            // g_i = 0 in the region only where e_i = 0 too (‖e_i‖ ≤ ρ·g_i), a degenerate point (a camera
            // centre): a depth below 1e-9 of the largest is treated as that point and left out.
            box.L[i] = std::max(box.L[i], 1e-9 * box.U[i]);
            if (!(box.U[i] > box.L[i]) || !std::isfinite(box.U[i])) {
                res.status = GammaStatus::NUMERICAL;
                res.message = cv::format("no positive depth range for term %d", i);
                return res;
            }
        }
        res.status = GammaStatus::OK;
        return res;
    }
    res.status = GammaStatus::UNBOUNDED;
    res.message = "the γ-region is not contained in any trial box up to 1e9 (unbounded?)";
    return res;
}

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
