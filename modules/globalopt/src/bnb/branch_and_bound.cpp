// The search loop of DESIGN.md §3–5. Invariants:
//  - every pruned or discarded box carries a certified lower bound (the solver's Info::lowerBound,
//    weak duality in floating point), +inf only with a checked infeasibility certificate or a
//    propagation that proves the box empty; a box the solver could not classify keeps its parent's
//    bound and is split, never pruned on its own say;
//  - the incumbent is only ever replaced by a point whose true cost (bnb::cost) is lower;
//  - the reported lower bound is the minimum over all leaves (open or pruned) of their bounds.
#include "bnb/branch_and_bound.hpp"

#include "bnb/bounds_propagation.hpp"
#include "bnb/branching_set.hpp"
#include "bnb/gamma_init.hpp"
#include "conic/solver.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <queue>
#include <vector>

namespace cv {
namespace globalopt {
namespace bnb {

namespace {

const double kInf = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Each term's ratio ‖e‖₂/g (‖e‖₁/g for L1_L1) ≤ rho (true when rho is +inf).
bool withinRatio(const FractionalProgram& P, const Eigen::VectorXd& x, double rho) {
    if (!std::isfinite(rho))
        return true;
    for (const Term& t : P.terms) {
        const Eigen::VectorXd e = numerator(t, x);
        const double g = denominator(t, x);
        const double n = P.norm == Norm::L1_L1 ? e.lpNorm<1>() : e.norm();
        if (!(n <= rho * g))
            return false;
    }
    return true;
}

// The per-term ratio bound implied by a cost bound: any point with cost ≤ ub has every term ≤ ub.
double ratioFromCost(Norm norm, double ub) { return norm == Norm::L2_L2 ? std::sqrt(ub) : ub; }
double costFromRatio(Norm norm, double rho) { return norm == Norm::L2_L2 ? rho * rho : rho; }

struct Node {
    NodeBox box;
    double lb = 0;
    Eigen::VectorXd xr;  ///< the relaxation's minimiser (empty if none)
};

struct NodeOrder {
    const std::vector<Node>* nodes;
    bool operator()(int a, int b) const { return (*nodes)[a].lb > (*nodes)[b].lb; }
};

class Search {
public:
    Search(const FractionalProgram& P, const BnbOptions& o, BnbResult& r) : P_(P), opt_(o), res_(r) {}

    void run(const Eigen::VectorXd& x0);

private:
    const FractionalProgram& P_;
    const BnbOptions& opt_;
    BnbResult& res_;
    Clock::time_point start_ = Clock::now();
    SolveCounters counters_;
    BranchingSet set_;
    XBoxMap xmap_;
    Eigen::VectorXd rootXlo_, rootXhi_;
    RelaxationKind kind_ = RelaxationKind::SECANT;
    NodeRelaxationOptions relOpt_;
    std::unique_ptr<conic::Solver> solver_, obbtSolver_;
    conic::Settings settings_;
    double userRho_ = kInf;
    bool bestPolished_ = false;  ///< the incumbent is a local solver's output (or the caller's start)
    double tau_ = kInf;  ///< per-term cost bound used for the numerator bounds u_i

    double tolerance(double ub) const { return std::max(opt_.absTol, opt_.relTol * ub); }
    // Prune at a hair inside the tolerance, so that a bound equal to the threshold (a box emptied by the
    // objective cut) still certifies UB − LB ≤ tolerance after rounding.
    double threshold() const {
        return std::isfinite(res_.cost) ? res_.cost - (1 - 1e-9) * tolerance(res_.cost) : kInf;
    }
    bool outOfTime() const { return opt_.timeLimit > 0 && secondsSince(start_) > opt_.timeLimit; }

    /// force: polish x even when the budget is spent or x costs more than the incumbent.
    void offer(const Eigen::VectorXd& x, bool force = false);
    void setNumeratorBounds(NodeBox& box) const;
    void setXBox(NodeBox& box) const;
    void evaluate(Node& node);
    bool tighten(Node& node, int rounds);
};

// OBBT (§4): returns false when no point of the node is better than the threshold (the cut's value) —
// then the threshold is the node's lower bound. Bounds only ever shrink, and only by certified values.
bool Search::tighten(Node& node, int rounds) {
    const double thr = threshold();
    if (!std::isfinite(thr) || set_.rank == 0)
        return true;
    for (int round = 0; round < rounds; ++round) {
        setNumeratorBounds(node.box);
        NodeRelaxationOptions o = relOpt_;
        o.objectiveCut = true;
        o.cutValue = thr;
        const NodeRelaxation rel = buildNodeRelaxation(P_, node.box, kind_, o);
        conic::Settings st;
        st.gapAbsTol = st.gapRelTol = 1e-4;  // valid, not tight, bounds (as in γ-initialisation)
        bool first = !obbtSolver_;
        if (!obbtSolver_) {
            obbtSolver_.reset(new conic::Solver(rel.problem, st));
        } else {
            obbtSolver_->updateH(rel.problem.h);
            obbtSolver_->updateGValues(
                Eigen::Map<const conic::Vector>(rel.problem.G.valuePtr(), rel.problem.G.nonZeros()));
            obbtSolver_->updateBounds(rel.problem.xlo, rel.problem.xhi);
        }
        conic::Vector c = conic::Vector::Zero(rel.problem.numVariables());
        bool changed = false;
        for (int k = 0; k < set_.rank; ++k) {
            const int b = set_.terms[k];
            const Term& t = P_.terms[b];
            for (int sgn = 1; sgn >= -1; sgn -= 2) {
                c.head(P_.d) = sgn * t.a;
                obbtSolver_->updateC(c);
                obbtSolver_->solve();
                const conic::Info& info = obbtSolver_->info();
                counters_.add(info, first);
                first = false;
                ++res_.obbtSolves;
                if (info.status == conic::Status::PRIMAL_INFEASIBLE && info.infeasibilityCertified)
                    return false;
                if (!std::isfinite(info.lowerBound))
                    continue;
                if (sgn > 0) {
                    const double L = info.lowerBound + t.a0 - 4e-16 * (1 + std::abs(info.lowerBound) + std::abs(t.a0));
                    if (L > node.box.L[b]) {
                        node.box.L[b] = L;
                        changed = true;
                    }
                } else {
                    const double U = -info.lowerBound + t.a0 + 4e-16 * (1 + std::abs(info.lowerBound) + std::abs(t.a0));
                    if (U < node.box.U[b]) {
                        node.box.U[b] = U;
                        changed = true;
                    }
                }
                if (!(node.box.L[b] < node.box.U[b]))
                    return false;
            }
        }
        if (!changed)
            break;
        if (!propagateBounds(set_, node.box))
            return false;
        setXBox(node.box);
    }
    return true;
}

// A candidate point: kept if it is better by the true cost (and within the user's ratio bound),
// polished first while polishes remain.
void Search::offer(const Eigen::VectorXd& xin, bool force) {
    if (xin.size() != P_.d || !xin.allFinite())
        return;
    // A relaxation minimiser on an inequality's boundary (a point at infinity: X₄ = 0) violates it by
    // the solver's tolerance, and its true cost would be +inf: move it onto the boundary's right side.
    Eigen::VectorXd x = xin;
    for (const Inequality& q : P_.inequalities) {
        const double v = q.a.dot(x) + q.a0, n2 = q.a.squaredNorm();
        if (v < 0 && n2 > 0)
            x -= (v - 1e-12 * (1 + std::abs(q.a0))) / n2 * q.a;
    }
    double c = cost(P_, x);
    // Forced: polished whatever its cost (the root's relaxation minimiser may sit in a better basin than
    // the incumbent although it costs more itself), or the final polish of the incumbent.
    if (!(c < res_.cost || force) || !withinRatio(P_, x, userRho_))
        return;
    Eigen::VectorXd best = x;
    bool polished = false;
    if (opt_.localSolver && (res_.polishes < opt_.maxPolishes || force)) {
        const Clock::time_point t0 = Clock::now();
        Eigen::VectorXd xp;
        double cp = kInf;
        ++res_.polishes;
        polished = true;
        if (opt_.localSolver(P_, x, xp, cp) && cp < c && withinRatio(P_, xp, userRho_)) {
            best = xp;
            c = cost(P_, xp);
        }
        res_.timePolish += secondsSince(t0);
    }
    if (c < res_.cost) {
        res_.cost = c;
        res_.x = best;
        bestPolished_ = polished;
    }
}

void Search::setNumeratorBounds(NodeBox& box) const {
    const int N = P_.numTerms();
    box.l = Eigen::VectorXd::Zero(N);
    box.u.resize(N);
    // f_i ≤ τ·g_i ≤ τ·U_i at every point whose terms are all ≤ τ (§3: u_i = UB·U_i). The margin keeps
    // u > l = 0 when τ = 0 and covers the rounding of the product.
    for (int i = 0; i < N; ++i) {
        const double U = P_.terms[i].convex ? 1.0 : box.U[i];
        box.u[i] = tau_ * U * (1 + 1e-12) + 1e-14;
    }
}

void Search::setXBox(NodeBox& box) const {
    Eigen::VectorXd lo, hi;
    xBoxFromDenominators(xmap_, set_, box.L, box.U, lo, hi);
    box.xlo = lo.cwiseMax(rootXlo_);
    box.xhi = hi.cwiseMin(rootXhi_);
    for (int c = 0; c < P_.d; ++c)
        if (!(box.xlo[c] < box.xhi[c])) {  // degenerate: keep the root's, which is valid
            box.xlo[c] = rootXlo_[c];
            box.xhi[c] = rootXhi_[c];
        }
}

void Search::evaluate(Node& node) {
    setNumeratorBounds(node.box);
    const NodeRelaxation rel = buildNodeRelaxation(P_, node.box, kind_, relOpt_);
    settings_.earlyExitBound = threshold();
    const bool first = !solver_;
    if (!solver_) {
        solver_.reset(new conic::Solver(rel.problem, settings_));
    } else {
        solver_->updateC(rel.problem.c);
        solver_->updateH(rel.problem.h);
        solver_->updateGValues(Eigen::Map<const conic::Vector>(rel.problem.G.valuePtr(), rel.problem.G.nonZeros()));
        solver_->updateBounds(rel.problem.xlo, rel.problem.xhi);
        solver_->setSettings(settings_);
    }
    solver_->solve();
    const conic::Info& info = solver_->info();
    counters_.add(info, first);
    if (info.status == conic::Status::PRIMAL_INFEASIBLE && info.infeasibilityCertified) {
        node.lb = kInf;
        node.xr.resize(0);
        return;
    }
    if (std::isfinite(info.lowerBound) || info.lowerBound == kInf)
        node.lb = std::max(node.lb, info.lowerBound);
    const bool usable = info.status == conic::Status::OPTIMAL || info.status == conic::Status::EARLY_EXIT ||
                        info.status == conic::Status::MAX_ITERATIONS;
    node.xr.resize(0);
    if (usable) {
        node.xr = nodeUnknowns(rel, solver_->solution().x);
        if (!node.xr.allFinite())
            node.xr.resize(0);
        else
            offer(node.xr);
    }
}

void Search::run(const Eigen::VectorXd& x0) {
    const int N = P_.numTerms();
    res_.x = x0;
    res_.cost = cost(P_, x0);
    bestPolished_ = true;  // the caller's start: polished by the caller if it wanted
    userRho_ = opt_.ratioBound;
    if (!withinRatio(P_, x0, userRho_))
        res_.cost = kInf;  // the start is outside the user's region: not an incumbent
    auto finish = [&](Status s, double lb, const std::string& msg) {
        res_.status = s;
        res_.lowerBound = std::isfinite(res_.cost) ? std::min(lb, res_.cost) : lb;
        res_.message = msg;
        res_.socpSolves = counters_.solves;
        res_.socpIterations = counters_.iterations;
        res_.timeSocp = counters_.seconds;
        res_.timeTotal = secondsSince(start_);
    };
    // Every cost is ≥ 0: an incumbent within tolerance of 0 is optimal.
    if (std::isfinite(res_.cost) && res_.cost <= tolerance(res_.cost))
        return finish(STATUS_OPTIMAL, 0.0, "the start is optimal (cost within tolerance of 0)");

    // Branching set, scaled by the depths at the start (§4).
    Eigen::VectorXd scale(N);
    for (int i = 0; i < N; ++i)
        scale[i] = P_.terms[i].convex ? 1.0 : std::max(denominator(P_.terms[i], x0), 1e-300);
    set_ = chooseBranchingSet(P_, scale, opt_.rankTol);
    res_.rank = set_.rank;

    // The initial box (§5).
    const Clock::time_point t0 = Clock::now();
    const double rho = std::min(ratioFromCost(P_.norm, res_.cost), userRho_);
    if (!std::isfinite(rho) || !(rho > 0))
        return finish(STATUS_NUMERICAL_ERROR, 0.0, "no finite γ for the initial box");
    tau_ = std::min(res_.cost, costFromRatio(P_.norm, rho));
    const GammaResult gam = gammaInitialBox(P_, set_, rho, x0, counters_);
    res_.timeInit = secondsSince(t0);
    if (gam.status == GammaStatus::EMPTY) {
        if (std::isfinite(res_.cost))  // the start is in the region: the solver contradicted itself
            return finish(STATUS_NUMERICAL_ERROR, 0.0, "γ-region reported empty around a feasible start");
        return finish(STATUS_INFEASIBLE, kInf, "no point has every residual within maxReprojError");
    }
    res_.unboundedRegion = gam.status == GammaStatus::UNBOUNDED;
    if (gam.status != GammaStatus::OK)
        return finish(STATUS_NUMERICAL_ERROR, 0.0, gam.message);

    rootXlo_ = gam.box.xlo;
    rootXhi_ = gam.box.xhi;
    xmap_ = gam.xmap;
    // Solved directions keep the range found over the region; per node, only the a_B rows change.

    kind_ = opt_.autoKind ? (P_.norm == Norm::L2_L2 ? RelaxationKind::SECANT : RelaxationKind::ENVELOPE)
                          : opt_.kind;
    relOpt_.lowerCones = false;
    settings_.warmStart = false;


    std::vector<Node> nodes;
    nodes.reserve(64);
    NodeOrder order{&nodes};
    std::priority_queue<int, std::vector<int>, NodeOrder> open(order);
    double prunedMin = kInf;

    nodes.emplace_back();
    nodes[0].box = gam.box;
    nodes[0].lb = 0.0;
    evaluate(nodes[0]);
    if (nodes[0].xr.size() == P_.d)
        offer(nodes[0].xr, true);
    res_.nodes = 1;
    if (opt_.obbtRootRounds > 0 && nodes[0].lb < threshold()) {
        // Empty under the cut: no point better than the threshold, which is then the bound (not +inf).
        const double thr = threshold();
        if (!tighten(nodes[0], opt_.obbtRootRounds))
            nodes[0].lb = std::max(nodes[0].lb, thr);
        else
            evaluate(nodes[0]);
    }
    if (nodes[0].lb >= threshold())
        prunedMin = nodes[0].lb;
    else
        open.push(0);

    Status status = STATUS_OPTIMAL;
    std::string message;
    while (!open.empty()) {
        const int top = open.top();
        if (nodes[top].lb >= threshold())
            break;  // every open box is at or above the threshold
        if (res_.iterations >= opt_.maxIterations) {
            status = STATUS_ITERATION_LIMIT;
            message = "maxIterations reached";
            break;
        }
        if (outOfTime()) {
            status = STATUS_TIME_LIMIT;
            message = "timeLimit reached";
            break;
        }
        const int b = chooseSplit(set_, nodes[top].box);
        if (b < 0) {
            status = STATUS_NUMERICAL_ERROR;
            message = "the relaxation of an unbranchable (convex) problem did not close the gap";
            break;
        }
        const double L = nodes[top].box.L[b], U = nodes[top].box.U[b];
        if (!((U - L) > 1e-12 * U)) {
            status = STATUS_NUMERICAL_ERROR;
            message = "a box became too small to split without closing its gap";
            break;
        }
        open.pop();
        ++res_.iterations;
        const double value = nodes[top].xr.size() == P_.d ? denominator(P_.terms[b], nodes[top].xr) : 0.5 * (L + U);
        const double v = splitPoint(L, U, std::isfinite(value) ? value : 0.5 * (L + U), opt_.alpha);
        for (int side = 0; side < 2; ++side) {
            Node child;
            child.box = nodes[top].box;
            child.lb = nodes[top].lb;
            (side == 0 ? child.box.U[b] : child.box.L[b]) = v;
            ++res_.nodes;
            if (!propagateBounds(set_, child.box))
                continue;  // proven empty: bound +inf
            setXBox(child.box);
            const double thr = threshold();
            if (opt_.obbtChildRounds > 0 && !tighten(child, opt_.obbtChildRounds)) {
                // No point better than the threshold: that is its bound (the cut's, not +inf).
                prunedMin = std::min(prunedMin, std::max(child.lb, thr));
                continue;
            }
            evaluate(child);
            if (child.lb >= threshold()) {
                prunedMin = std::min(prunedMin, child.lb);
                continue;
            }
            nodes.push_back(std::move(child));
            open.push(static_cast<int>(nodes.size()) - 1);
        }
    }
    // The incumbent ends at a local minimum: never above what the local solver alone reaches from it.
    if (!bestPolished_ && std::isfinite(res_.cost)) {
        const Eigen::VectorXd xb = res_.x;
        offer(xb, true);
    }
    double lb = prunedMin;
    // Open boxes: the heap's minimum is the smallest bound among them (pruned-by-threshold ones included).
    if (!open.empty())
        lb = std::min(lb, nodes[open.top()].lb);
    if (!std::isfinite(res_.cost) && lb == kInf) {
        if (status == STATUS_OPTIMAL)
            return finish(STATUS_INFEASIBLE, kInf, "every box was proven empty");
    }
    if (status == STATUS_OPTIMAL && !(res_.cost - lb <= tolerance(res_.cost)))
        status = STATUS_NUMERICAL_ERROR;
    finish(status, lb, message);
}

}  // namespace

BnbResult branchAndBound(const FractionalProgram& program, const Eigen::VectorXd& x0, const BnbOptions& options) {
    program.validate();
    if (x0.size() != program.d || !x0.allFinite())
        CV_Error(Error::StsBadArg, cv::format("x0 must be %d finite numbers", program.d));
    if (!std::isfinite(cost(program, x0)))
        CV_Error(Error::StsBadArg, "x0 must have a finite cost (in front of every camera, inequalities held)");
    if (!(options.alpha > 0 && options.alpha <= 0.5))
        CV_Error(Error::StsBadArg, cv::format("options.alpha must be in (0, 0.5], got %g", options.alpha));
    BnbResult result;
    Search(program, options, result).run(x0);
    return result;
}

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
