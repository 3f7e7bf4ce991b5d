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

// A few ulps below/above, so that adding an offset in floating point never cuts a point.
double down(double v) { return v - 4e-16 * (1.0 + std::abs(v)); }
double up(double v) { return v + 4e-16 * (1.0 + std::abs(v)); }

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

XBoxMap makeXBoxMap(const FractionalProgram& P, const BranchingSet& set, double rho) {
    XBoxMap map;
    const int d = P.d, r = set.rank;
    map.rows.resize(d, d);
    map.q0.resize(r);
    for (int k = 0; k < r; ++k) {
        map.rows.row(k) = P.terms[set.terms[k]].a.transpose();
        map.q0[k] = P.terms[set.terms[k]].a0;
    }
    map.fixedLo = Eigen::VectorXd::Constant(d - r, -kInf);
    map.fixedHi = Eigen::VectorXd::Constant(d - r, kInf);
    map.solved.assign(d - r, 1);
    int filled = r;
    // Orthonormal basis of the rows so far, to measure what a candidate row adds.
    auto residualNorm = [&](const Eigen::VectorXd& v, Eigen::VectorXd* rest) {
        Eigen::VectorXd w = v;
        if (filled > 0) {
            const Eigen::HouseholderQR<Eigen::MatrixXd> qr(map.rows.topRows(filled).transpose());
            const Eigen::MatrixXd Qb = qr.householderQ() * Eigen::MatrixXd::Identity(d, filled);
            w -= Qb * (Qb.transpose() * w);
        }
        if (rest)
            *rest = w;
        return w.norm();
    };
    for (const Term& t : P.terms) {
        if (!t.convex)
            continue;
        for (int j = 0; j < t.E.rows() && filled < d; ++j) {
            const Eigen::VectorXd row = t.E.row(j).transpose();
            if (!(residualNorm(row, nullptr) > 1e-6 * row.norm()))
                continue;
            map.rows.row(filled) = row.transpose();
            // |e_j| ≤ ‖e‖ ≤ ρ (L2) or ≤ ‖e‖₁ ≤ ρ (L1_L1), g ≡ 1: e_j = rowᵀx + e0_j.
            map.fixedLo[filled - r] = down(-rho - t.e0[j]);
            map.fixedHi[filled - r] = up(rho - t.e0[j]);
            map.solved[filled - r] = 0;
            ++filled;
        }
    }
    for (int c = 0; c < d && filled < d; ++c) {
        Eigen::VectorXd rest;
        if (residualNorm(Eigen::VectorXd::Unit(d, c), &rest) > 1e-3) {
            map.rows.row(filled) = rest.normalized().transpose();
            ++filled;
        }
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(map.rows);
    map.valid = filled == d && lu.isInvertible();
    if (map.valid)
        map.Qinv = lu.inverse();
    return map;
}

void xBoxFromDenominators(const XBoxMap& map, const BranchingSet& set, const Eigen::VectorXd& L,
                          const Eigen::VectorXd& U, Eigen::VectorXd& xlo, Eigen::VectorXd& xhi) {
    const int d = static_cast<int>(map.Qinv.rows()), r = set.rank;
    Eigen::VectorXd vlo(d), vhi(d);
    for (int k = 0; k < r; ++k) {
        vlo[k] = down(L[set.terms[k]] - map.q0[k]);
        vhi[k] = up(U[set.terms[k]] - map.q0[k]);
    }
    for (int k = r; k < d; ++k) {
        vlo[k] = map.fixedLo[k - r];
        vhi[k] = map.fixedHi[k - r];
    }
    // x = Qinv·v holds exactly only for the exact inverse: widen by a relative 1e-13 of the terms, far
    // above the rounding of an inverse of these well-conditioned (QR-chosen, O(1)) rows.
    xlo.resize(d);
    xhi.resize(d);
    for (int j = 0; j < d; ++j) {
        double lo = 0, hi = 0, mag = 0;
        for (int k = 0; k < d; ++k) {
            const double q = map.Qinv(j, k);
            if (q == 0)
                continue;
            lo += q >= 0 ? q * vlo[k] : q * vhi[k];
            hi += q >= 0 ? q * vhi[k] : q * vlo[k];
            mag += std::abs(q) * std::max(std::abs(vlo[k]), std::abs(vhi[k]));
        }
        const double slack = 1e-13 * mag + 1e-300;
        xlo[j] = lo - slack;
        xhi[j] = hi + slack;
    }
}

GammaResult gammaInitialBox(const FractionalProgram& P, const BranchingSet& set, double rho,
                            const Eigen::VectorXd& centre, SolveCounters& counters) {
    GammaResult res;
    const int d = P.d, N = P.numTerms(), r = set.rank;
    if (!(rho > 0) || !std::isfinite(rho))
        CV_Error(Error::StsBadArg, cv::format("rho must be finite and > 0, got %g", rho));
    XBoxMap& map = res.xmap;
    map = makeXBoxMap(P, set, rho);
    if (!map.valid) {
        res.message = "the branching denominators and their complement are not independent";
        return res;
    }
    const double scale = 1.0 + centre.cwiseAbs().maxCoeff();
    NodeBox& box = res.box;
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
        bool certified = true;
        // min and max of cᵀx + c0 over region ∩ trial box, certified.
        auto range = [&](const Eigen::VectorXd& c, double c0, double& vmin, double& vmax) -> bool {
            for (int sgn = 1; sgn >= -1; sgn -= 2) {
                conic::Vector cost = conic::Vector::Zero(prob.numVariables());
                cost.head(d) = sgn * c;
                solver.updateC(cost);
                solver.solve();
                counters.add(solver.info());
                const conic::Info& info = solver.info();
                if (info.status == conic::Status::PRIMAL_INFEASIBLE && info.infeasibilityCertified) {
                    res.status = GammaStatus::EMPTY;
                    res.message = "the γ-region is empty (certified infeasible)";
                    return false;
                }
                const double lb = info.lowerBound;
                if (!std::isfinite(lb)) {
                    certified = false;
                    return false;
                }
                if (sgn > 0)
                    vmin = down(lb + c0);
                else
                    vmax = up(-lb + c0);
            }
            return true;
        };
        box.L = Eigen::VectorXd::Constant(N, -kInf);
        box.U = Eigen::VectorXd::Constant(N, kInf);
        for (int k = 0; k < r && certified; ++k) {
            const Term& t = P.terms[set.terms[k]];
            if (!range(t.a, t.a0, box.L[set.terms[k]], box.U[set.terms[k]]))
                break;
        }
        if (res.status == GammaStatus::EMPTY)
            return res;
        for (int k = 0; k < d - r && certified; ++k)
            if (map.solved[k] && !range(map.rows.row(r + k).transpose(), 0.0, map.fixedLo[k], map.fixedHi[k]))
                break;
        if (res.status == GammaStatus::EMPTY)
            return res;
        if (!certified) {
            res.status = GammaStatus::NUMERICAL;
            res.message = "a γ-initialisation bound could not be certified";
            return res;
        }
        xBoxFromDenominators(map, set, box.L, box.U, box.xlo, box.xhi);
        const double margin = 1e-3 * R;
        bool inside = true;
        for (int c = 0; c < d; ++c)
            inside = inside && box.xlo[c] > lo[c] + margin && box.xhi[c] < hi[c] - margin;
        if (!inside)
            continue;
        // The region lies in the trial box (convexity), so the bounds hold on all of it. Intersect
        // the x-box with the trial box (both hold) and propagate to the other denominators.
        box.xlo = box.xlo.cwiseMax(lo);
        box.xhi = box.xhi.cwiseMin(hi);
        for (int k = 0; k < r; ++k) {
            const int b = set.terms[k];
            box.L[b] = std::max(box.L[b], 0.0);
        }
        if (!propagateBounds(set, box, true)) {
            res.status = GammaStatus::EMPTY;
            res.message = "the γ-region is empty (bounds propagation)";
            return res;
        }
        // Terms the propagation left unbounded or reaching 0: their own solves (over the same region).
        for (int i = 0; i < N; ++i) {
            if (P.terms[i].convex || set.positionInB(i) >= 0)
                continue;
            if (std::isfinite(box.U[i]) && box.L[i] > 0)
                continue;
            double vmin = 0, vmax = 0;
            if (!range(P.terms[i].a, P.terms[i].a0, vmin, vmax)) {
                if (res.status != GammaStatus::EMPTY) {
                    res.status = GammaStatus::NUMERICAL;
                    res.message = "a γ-initialisation bound could not be certified";
                }
                return res;
            }
            box.L[i] = std::max(box.L[i], vmin);
            box.U[i] = std::min(box.U[i], vmax);
        }
        for (int i = 0; i < N; ++i) {
            if (P.terms[i].convex) {
                box.L[i] = box.U[i] = 1.0;
                continue;
            }
            // g_i = 0 in the region only at camera i's centre (‖e_i‖ ≤ ρ·g_i forces e_i = 0): a depth
            // below 1e-9 of the largest is treated as that degenerate point and left out.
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
