// The pose B&B of DESIGN.md §6. Frame: object points centred (Y_j = R·X_j, t the centroid in the
// camera frame), lengths divided by the start's centroid depth, residuals in units of the start's
// γ = √UB — every number the SOCPs see is O(1). A node is an angle-axis box w0 ± h (per axis) and a
// depth interval [Tlo, Thi] on t₃; its SOCP relaxes every pose in it with cost ≤ UB (see nodeProblem).
#include "problems/pnp.hpp"

#include "bnb/conic_builder.hpp"
#include "conic/solver.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <queue>
#include <vector>

namespace cv {
namespace globalopt {
namespace problems {

namespace {

using Clock = std::chrono::steady_clock;
using bnb::AffineExpr;
const double kInf = std::numeric_limits<double>::infinity();
const double kPi = 3.14159265358979323846;
const double kInvSqrt2 = 0.70710678118654752440;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d S;
    S << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
    return S;
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
    cv::Mat R;
    cv::Rodrigues(cv::Vec3d(w[0], w[1], w[2]), R);
    Eigen::Matrix3d E;
    cv::cv2eigen(R, E);
    return E;
}

// h(a) = √((a − sin a)² + (1 − cos a)²): ‖exp[d]X − X − d×X‖ ≤ ‖X‖·h(‖d‖) (DESIGN §6).
double remainder(double a) { return std::hypot(a - std::sin(a), 1 - std::cos(a)); }

struct Data {
    Eigen::Matrix3Xd X;  ///< centred, scaled object points
    Eigen::Matrix2Xd m;  ///< normalised image points
    Eigen::VectorXd r;   ///< ‖X_j‖
    Eigen::Matrix2d A;   ///< pixels per normalised unit
    int N = 0;
};

// Σ‖A(p_j − m_j)‖², p_j the projection of R·X_j + t; +inf if a depth is ≤ 0.
double poseCost(const Data& D, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
    double c = 0;
    for (int j = 0; j < D.N; ++j) {
        const Eigen::Vector3d p = R * D.X.col(j) + t;
        if (!(p[2] > 0))
            return kInf;
        c += (D.A * (p.head<2>() / p[2] - D.m.col(j))).squaredNorm();
    }
    return c;
}

// Levenberg–Marquardt on (ω, t), R ← exp[ω]·R; depths kept positive; never worse than the start.
void polishPose(const Data& D, Eigen::Matrix3d& R, Eigen::Vector3d& t, double& cost, int maxIt = 50) {
    double lambda = 1e-3;
    Eigen::Matrix<double, 6, 6> JtJ;
    Eigen::Matrix<double, 6, 1> Jtr;
    for (int it = 0; it < maxIt; ++it) {
        JtJ.setZero();
        Jtr.setZero();
        for (int j = 0; j < D.N; ++j) {
            const Eigen::Vector3d Y = R * D.X.col(j), p = Y + t;
            Eigen::Matrix<double, 2, 3> dp;
            dp << 1 / p[2], 0, -p[0] / (p[2] * p[2]), 0, 1 / p[2], -p[1] / (p[2] * p[2]);
            Eigen::Matrix<double, 3, 6> dq;
            dq.leftCols<3>() = -skew(Y);
            dq.rightCols<3>().setIdentity();
            const Eigen::Matrix<double, 2, 6> J = D.A * dp * dq;
            const Eigen::Vector2d res = D.A * (p.head<2>() / p[2] - D.m.col(j));
            JtJ += J.transpose() * J;
            Jtr += J.transpose() * res;
        }
        if (Jtr.lpNorm<Eigen::Infinity>() <= 1e-12 * (1 + cost))
            break;
        bool accepted = false;
        while (lambda < 1e12) {
            Eigen::Matrix<double, 6, 6> M = JtJ;
            for (int k = 0; k < 6; ++k)
                M(k, k) += lambda * std::max(JtJ(k, k), 1e-12);
            const Eigen::Matrix<double, 6, 1> delta = M.ldlt().solve(-Jtr);
            const Eigen::Matrix3d R2 = expSO3(delta.head<3>()) * R;
            const Eigen::Vector3d t2 = t + delta.tail<3>();
            const double c2 = poseCost(D, R2, t2);
            if (c2 < cost) {
                const double gain = cost - c2;
                R = R2;
                t = t2;
                cost = c2;
                lambda = std::max(lambda / 10, 1e-12);
                accepted = true;
                if (gain <= 1e-14 * (1 + cost))
                    return;
                break;
            }
            lambda *= 10;
        }
        if (!accepted)
            return;
    }
}

Eigen::Matrix3d kabsch(const Eigen::Matrix3Xd& X, const Eigen::Matrix3Xd& Y) {
    const Eigen::Matrix3d M = Y * X.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0)
        S(2, 2) = -1;
    return svd.matrixU() * S * svd.matrixV().transpose();
}

// nodeProblem's variables: t, d, N (row-major), then ρ_j per point.
const int kT = 0, kD = 3, kN = 6, kVars = 15;

struct Node {
    Eigen::Vector3d w0, h;
    double Tlo = 0, Thi = 0, lb = 0;
    Eigen::Vector3d tStar = Eigen::Vector3d::Zero();
    bool hasStar = false;
    /// Of the gap between the true cost at the relaxed point's pose and the bound, the part the
    /// secant leaves at the relaxed point (Σ ‖e_j‖²/g_j² − ρ_j: a depth effect) and the rest (rotation).
    double depthGap = 0, rotationGap = 0;
};

struct NodeOrder {
    const std::vector<Node>* nodes;
    bool operator()(int a, int b) const { return (*nodes)[a].lb > (*nodes)[b].lb; }
};

class PoseSearch {
public:
    PoseSearch(const Data& D, const Params& p, double gamma, PoseSolution& out) : D_(D), p_(p), gamma_(gamma), out_(out) {}
    void run(const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0, double ub);

private:
    const Data& D_;
    const Params& p_;
    const double gamma_;  ///< residual unit (px)
    PoseSolution& out_;
    Eigen::Vector3d tlo_, thi_;  ///< root box of t (t₃ from the depth solves, t₁₂ from the cut)
    /// One per node-problem pattern: coarse boxes on the subset, on every point (N ≤ kSubset), fine boxes.
    std::unique_ptr<conic::Solver> solverSub_, solverCoarse_, solverFine_;
    std::vector<int> all_, subset_;  ///< point indices: every point, and a spread-out subset
    int polishes_ = 0;
    Clock::time_point start_ = Clock::now();

    double tau() const { return out_.cost / (gamma_ * gamma_); }  ///< UB in γ units
    double tolerance() const { return std::max(p_.absTol, p_.relTol * out_.cost); }
    double threshold() const { return out_.cost - (1 - 1e-9) * tolerance(); }

    conic::Problem nodeProblem(const Node& node, const std::vector<int>& points, bool fine, bool* empty) const;
    void chooseSubset();
    void offer(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
    bool depthRange(double& Tlo, double& Thi);
    void evaluate(Node& node);
    void evaluateOn(Node& node, bool subset, bool fine);
};

// e_j = A·[(Y_j + t)₁₂ − m_j·(Y_j + t)₃]/γ: row k of the 2-vector, as an affine expression of (t, Y_j).
AffineExpr residualRow(const Data& D, int j, int k, int tVar, int yVar, double gamma) {
    AffineExpr e;
    const Eigen::Vector2d m = D.m.col(j);
    // A·[q₁, q₂] with q_c = (Y+t)_c − m_c·(Y+t)₃
    const double a1 = D.A(k, 0) / gamma, a2 = D.A(k, 1) / gamma;
    const double a3 = -(D.A(k, 0) * m[0] + D.A(k, 1) * m[1]) / gamma;
    e.add(tVar + 0, a1).add(tVar + 1, a2).add(tVar + 2, a3);
    e.add(yVar + 0, a1).add(yVar + 1, a2).add(yVar + 2, a3);
    return e;
}

// The relaxation of a node: every pose (exp[w], t), w ∈ w0 ± h, t₃ ∈ [Tlo, Thi], with every term ≤ UB,
// maps to a feasible point of it, so its optimum bounds their cost from below. With θ = ‖h‖ (≥ ‖d‖
// for the d with R = R0·exp[d]), exp[d] = I + [d]ₓ + M with M = α[d]ₓ + β[d]ₓ², α = sin s/s − 1,
// β = (1 − cos s)/s², s = ‖d‖ — one 3×3 M shared by every point, so Y_j = R·X_j = R0(X_j + d×X_j) +
// N·X_j exactly, with N = R0·M an unknown (9 numbers; sparser rows than M itself). What is known of M
// at ‖d‖ ≤ θ, as convex constraints:
//   ‖M‖_F = √2·h(s) ≤ √2·h(θ) (singular values h(s), h(s), 0);
//   M's diagonal ≤ 0 and −tr M = 2(1 − cos s) ≤ 2(1 − cos θ), with 2β(θ)·‖d‖² ≤ −tr M (β decreasing);
//   the skew part α[d]ₓ: ‖vee(M − Mᵀ)‖ = 2(s − sin s) ≤ 2(θ − sin θ).
// Sharing M is what makes this tight at many points: independent per-point remainders ‖δ_j‖ ≤ r_j·h(θ)
// (DESIGN §6's relaxation, with a Y_j per point) let every point absorb its own noise. Measured against
// it (6cb12b6, bench/pnp.py's first 6 instances of each set): nodes 100 points 5094 → 3372, 20 points
// 5278 → 3488, hard set 5 points 32706 → 6528, 6 points 20100 → 5080; IPM iterations 1.7–4.8× fewer
// (the M constraints beyond ‖M‖_F cost little and save 2–5 %; a per-point ‖M X_j‖ ≤ r_j·h(θ) on top
// saved nothing and cost time). Per point:
//   ‖Y_j‖ ≤ r_j, â_jᵀY_j ≥ r_j cos θ (the cap hull, coarse boxes only: ∠(R·X_j, R0·X_j) ≤ θ,
//   Hartley–Kahl), the cut ‖e_j‖ ≤ √τ·g_j (coarse boxes only), g_j = Y_j₃ + t₃,
//   and the secant bound ρ_j·((U + L)g_j − UL) ≥ ‖e_j‖², g_j ∈ [L, U] = [max(Tlo + zlo_j, 0), Thi + zhi_j]
//   from the cap's exact z-range, with cost Σρ_j (§3; ρ_j ≤ ‖e_j‖²/g_j² ≤ τ at every pose better than UB).
// Every variable has finite bounds (certificate). The pattern depends on N only.
// Up to kSubset points by farthest-point sampling in the object (a subset's terms are part of the sum,
// so its relaxation is still a valid, if weaker, lower bound — DESIGN §6: coarse boxes on 20 points).
void PoseSearch::chooseSubset() {
    const int kSubset = 12;
    all_.resize(D_.N);
    for (int j = 0; j < D_.N; ++j)
        all_[j] = j;
    if (D_.N <= kSubset)
        return;
    std::vector<double> dist(D_.N, kInf);
    int next = 0;
    D_.r.maxCoeff(&next);
    for (int k = 0; k < kSubset; ++k) {
        subset_.push_back(next);
        int far = 0;
        for (int j = 0; j < D_.N; ++j) {
            dist[j] = std::min(dist[j], (D_.X.col(j) - D_.X.col(next)).squaredNorm());
            if (dist[j] > dist[far])
                far = j;
        }
        next = far;
    }
}

conic::Problem PoseSearch::nodeProblem(const Node& node, const std::vector<int>& points, bool fine,
                                       bool* empty) const {
    *empty = false;
    const double theta = std::min(node.h.norm(), kPi), ht = remainder(theta), ta = tau();
    const Eigen::Matrix3d R0 = expSO3(node.w0);
    bnb::ConicBuilder B;
    for (int k = 0; k < 3; ++k) {
        const double lo = k == 2 ? node.Tlo : tlo_[k], hi = k == 2 ? node.Thi : thi_[k];
        B.addVariable(lo, hi);
    }
    // Rows only for t₃'s interval (a constraint of the node); every other bound below holds on the whole
    // feasible set (t₁₂: the root's cut box; d: ‖d‖ ≤ θ; N: |N_ab| ≤ ‖M‖₂ = h(s); ρ: ρ_j ≤ ‖e_j‖²/g_j² ≤ τ
    // at the optimum), so it is a variable bound for the certificate only (conic::Problem::xlo/xhi).
    B.addNonneg(AffineExpr().add(kT + 2, 1.0).plus(-node.Tlo));
    B.addNonneg(AffineExpr().add(kT + 2, -1.0).plus(node.Thi));
    std::vector<AffineExpr> ball{AffineExpr().plus(theta)}, fro{AffineExpr().plus(std::sqrt(2.0) * ht)};
    for (int k = 0; k < 3; ++k) {
        B.addVariable(-theta, theta);
        ball.push_back(AffineExpr().add(kD + k, 1.0));
    }
    B.addSoc(ball);
    for (int k = 0; k < 9; ++k) {
        B.addVariable(-ht, ht);
        fro.push_back(AffineExpr().add(kN + k, 1.0));
    }
    B.addSoc(fro);
    // M = R0ᵀN: M_kl = Σ_a R0_ak·N_al.
    auto mEntry = [&](AffineExpr& e, int k, int l, double coef) {
        for (int a = 0; a < 3; ++a)
            e.add(kN + 3 * a + l, coef * R0(a, k));
    };
    const double bmin = theta > 1e-6 ? (1 - std::cos(theta)) / (theta * theta) : 0.5;
    AffineExpr trace, negTrace;  // tr M, and −tr M/(4βmin)
    for (int k = 0; k < 3; ++k) {
        AffineExpr diag;
        mEntry(diag, k, k, -1.0);
        B.addNonneg(diag);
        mEntry(trace, k, k, 1.0);
        mEntry(negTrace, k, k, -1.0 / (4 * bmin));
    }
    B.addNonneg(trace.plus(2 * (1 - std::cos(theta))));
    B.addRsoc({negTrace, AffineExpr().plus(1.0), AffineExpr().add(kD, 1.0), AffineExpr().add(kD + 1, 1.0),
               AffineExpr().add(kD + 2, 1.0)});
    std::vector<AffineExpr> skewPart{AffineExpr().plus(2 * (theta - std::sin(theta)))};
    for (int l = 2; l >= 0; --l) {  // (M₁₂ − M₂₁, M₀₂ − M₂₀, M₀₁ − M₁₀)
        const int a = l == 0 ? 1 : 0, b = l == 2 ? 1 : 2;
        AffineExpr e;
        mEntry(e, a, b, 1.0);
        mEntry(e, b, a, -1.0);
        skewPart.push_back(e);
    }
    B.addSoc(skewPart);

    // t + Y_j = (t + R0X_j) + (−R0[X_j]ₓ)d + N X_j: coefficients P over (t, d, N) per point, and which
    // of them can be nonzero (Pm: the same for every point and node, so that the pattern is).
    Eigen::Matrix<double, 3, kVars> Pm = Eigen::Matrix<double, 3, kVars>::Zero();
    Pm.block<3, 3>(0, kT).setIdentity();
    Pm.block<3, 3>(0, kD).setOnes();
    for (int k = 0; k < 3; ++k)
        Pm.block<1, 3>(k, kN + 3 * k).setOnes();
    for (int j : points) {
        const double r = D_.r[j];
        const Eigen::Vector3d X = D_.X.col(j), RX = R0 * X;
        const Eigen::Vector3d ahat = r > 0 ? Eigen::Vector3d(RX / r) : Eigen::Vector3d::UnitZ();
        const double alpha = std::acos(std::max(-1.0, std::min(1.0, ahat[2])));
        const double zlo = r * std::cos(std::min(kPi, alpha + theta)), zhi = r * std::cos(std::max(0.0, alpha - theta));
        double L = std::max(node.Tlo + zlo, 0.0), U = node.Thi + zhi;
        if (!(U > 0)) {  // this point is behind the camera for every pose of the node
            *empty = true;
            U = 1.0;
        }
        if (!(U > L))
            U = L + 1e-12 * (1 + std::abs(L));
        const int rho = B.addVariable(0.0, ta * (1 + 1e-12) + 1e-14, 1.0);
        Eigen::Matrix<double, 3, kVars> P = Eigen::Matrix<double, 3, kVars>::Zero();
        P.block<3, 3>(0, kT).setIdentity();
        P.block<3, 3>(0, kD) = -R0 * skew(X);
        for (int k = 0; k < 3; ++k)
            P.block<1, 3>(k, kN + 3 * k) = X.transpose();
        // The row Σ_i a_i·(t + Y_j)_i + c0, without t if !withT; `varies`: a changes between nodes
        // (otherwise it is fixed for the search, and its zeros are structural).
        auto row = [&](const Eigen::RowVector3d& a, double c0, bool withT, bool varies) {
            const Eigen::Matrix<double, 1, kVars> coef = a * P;
            Eigen::Matrix<double, 1, kVars> mask = Eigen::Matrix<double, 1, kVars>::Zero();
            for (int i = 0; i < 3; ++i)
                if (varies || a[i] != 0)
                    mask += Pm.row(i);
            if (!withT)
                mask.segment<3>(kT).setZero();
            AffineExpr e;
            for (int v = 0; v < kVars; ++v)
                if (mask[v] != 0)
                    e.add(v, coef[v]);
            return e.plus(c0);
        };
        const Eigen::Vector2d m = D_.m.col(j);
        AffineExpr e[2];
        for (int k = 0; k < 2; ++k) {  // e_j = A·[(t + Y_j)₁₂ − m_j·(t + Y_j)₃]/γ
            const Eigen::RowVector3d a(D_.A(k, 0), D_.A(k, 1), -(D_.A(k, 0) * m[0] + D_.A(k, 1) * m[1]));
            e[k] = row(a / gamma_, a.dot(RX) / gamma_, true, false);
        }
        const Eigen::RowVector3d z3(0, 0, 1);
        // A fine box leaves the cap hull and the cut out: the shared coupling already holds Y_j within
        // ~r·θ of R0X_j, the secant needs no rows for g_j ∈ [L, U] to stay valid (every pose of the node
        // has g_j there), and dropping rows only enlarges the relaxation. The variable bounds stay valid
        // without the cut: ρ_j ≤ τ holds at every pose that could beat UB, the only ones the certified
        // bound (min over the relaxation within the bounds) has to stay below.
        if (!fine) {
            std::vector<AffineExpr> cap{AffineExpr().plus(r)};
            for (int k = 0; k < 3; ++k)
                cap.push_back(row(Eigen::RowVector3d::Unit(k), RX[k], false, false));
            B.addSoc(cap);
            B.addNonneg(row(ahat.transpose(), r - r * std::cos(theta), false, true));
            const double cut = std::sqrt(ta);
            B.addSoc({row(cut * z3, cut * RX[2], true, false), e[0], e[1]});
        }
        const double sc = (U + L) * kInvSqrt2;
        B.addRsoc({AffineExpr().add(rho, kInvSqrt2), row(sc * z3, sc * RX[2] - U * L * kInvSqrt2, true, false), e[0], e[1]});
    }
    return B.finish();
}

// Y_j of nodeProblem's solution z: R0(X_j + d×X_j) + N X_j.
Eigen::Vector3d relaxedY(const conic::Vector& z, const Eigen::Matrix3d& R0, const Eigen::Vector3d& X) {
    const Eigen::Vector3d d = z.segment<3>(kD);
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> N = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(z.data() + kN);
    return R0 * (X + d.cross(X)) + N * X;
}

void PoseSearch::offer(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
    double c = poseCost(D_, R, t);
    if (!std::isfinite(c))
        return;
    Eigen::Matrix3d Rp = R;
    Eigen::Vector3d tp = t;
    if (c < out_.cost * 1.5 && polishes_ < 20) {
        ++polishes_;
        const Clock::time_point t0 = Clock::now();
        polishPose(D_, Rp, tp, c);
        out_.timePolish += since(t0);
    }
    if (c < out_.cost) {
        out_.cost = c;
        out_.R = Rp;
        out_.t = tp;
    }
}

void PoseSearch::evaluate(Node& node) {
    // Coarse boxes (θ > 0.2) on the subset, fine ones on every point. Measured with per-point Y_j
    // variables (DESIGN §6; before the shared M of nodeProblem), 8 instances, median time: 50 points
    // 1.31 s → 0.70 s; "subset first, then all points if not pruned" was slower.
    // Fine boxes without the cap hull (5 of a point's 16 cone rows): measured on the bench's
    // instances, 4 % (100 points) to 12 % (20) more nodes but 1.5× less time (20 points, 6 trials:
    // 3.7 → 2.6 s; 100 points, 3 trials: 5.7 → 3.8 s); neutral on the hard set (5–6 points). And
    // without the cut (3 rows more): the same nodes, 9–11 % fewer IPM iterations, 25–30 % less time
    // (30 points, 10 trials: 5.7 → 4.3 s; 100 points, 4 trials: 7.6 → 5.4 s).
    const bool fine = std::min(node.h.norm(), kPi) <= 0.2;
    evaluateOn(node, !subset_.empty() && !fine, fine);
}

void PoseSearch::evaluateOn(Node& node, bool sub, bool fine) {
    bool empty = false;
    const std::vector<int>& pts = sub ? subset_ : all_;
    std::unique_ptr<conic::Solver>& solver_ = sub ? solverSub_ : (fine ? solverFine_ : solverCoarse_);
    const conic::Problem prob = nodeProblem(node, pts, fine, &empty);
    node.hasStar = false;
    if (empty) {
        node.lb = kInf;
        return;
    }
    conic::Settings st;
    st.earlyExitBound = threshold() / (gamma_ * gamma_);
    // From the last solve on this solver (a sibling, usually). Measured on the bench's instances:
    // hard set (20 + 20 trials) nodes 109508 → 71946 and 85566 → 52728, IPM iterations halved,
    // certified 36/40 → 40/40 (the cold solves that stopped at their iteration limit left weak
    // bounds); 30 and 100 points: same nodes, 8–9 % fewer iterations.
    st.warmStart = true;
    // A node's bound needs ~1e-5 relative, far inside relTol; its certificate is exact whatever the gap.
    // Measured (4 trials each of 100 and 20 points and the hard set's 5): the same nodes, 7–10 % fewer
    // IPM iterations than at 1e-8; 1e-4 gains nothing more.
    st.gapAbsTol = st.gapRelTol = 1e-5;
    const bool first = !solver_;
    if (!solver_) {
        solver_.reset(new conic::Solver(prob, st));
    } else {
        solver_->updateC(prob.c);
        solver_->updateH(prob.h);
        solver_->updateGValues(Eigen::Map<const conic::Vector>(prob.G.valuePtr(), prob.G.nonZeros()));
        solver_->updateBounds(prob.xlo, prob.xhi);
        solver_->setSettings(st);
    }
    solver_->solve();
    const conic::Info& info = solver_->info();
    ++out_.socpSolves;
    out_.socpIterations += info.iterations;
    out_.timeSocp += info.timeTotal + (first ? info.timeSetup : 0.0);
    if (info.status == conic::Status::PRIMAL_INFEASIBLE && info.infeasibilityCertified) {
        node.lb = kInf;
        return;
    }
    if (std::isfinite(info.lowerBound) || info.lowerBound == kInf)
        node.lb = std::max(node.lb, info.lowerBound * gamma_ * gamma_);
    if (info.status == conic::Status::OPTIMAL || info.status == conic::Status::EARLY_EXIT ||
        info.status == conic::Status::MAX_ITERATIONS) {
        const conic::Vector& z = solver_->solution().x;
        if (!z.allFinite())
            return;
        node.tStar = z.head<3>();
        node.hasStar = true;
        const int n = static_cast<int>(pts.size());
        Eigen::Matrix3Xd Y(3, n), Xs(3, n);
        const Eigen::Matrix3d R0 = expSO3(node.w0);
        for (int k = 0; k < n; ++k) {
            Xs.col(k) = D_.X.col(pts[k]);
            Y.col(k) = relaxedY(z, R0, Xs.col(k));
        }
        const Eigen::Matrix3d Ra = kabsch(Xs, Y);
        double slack = 0;
        for (int k = 0; k < n; ++k) {
            const Eigen::Vector3d p = Y.col(k) + node.tStar;
            if (!(p[2] > 0)) {
                slack = kInf;
                break;
            }
            const Eigen::Vector2d e = D_.A * (p.head<2>() / p[2] - D_.m.col(pts[k])) / gamma_;
            slack += std::max(0.0, e.squaredNorm() - z[kVars + k]);
        }
        const double trueCost = std::min(poseCost(D_, Ra, node.tStar), poseCost(D_, R0, node.tStar));
        const double gap = std::max(0.0, trueCost - node.lb);
        node.depthGap = std::min(gap, slack * gamma_ * gamma_);
        node.rotationGap = gap - node.depthGap;
        offer(Ra, node.tStar);
        offer(R0, node.tStar);
    }
}

// Root range of t₃ (and a box on t₁₂): min/max t₃ over {‖Y_j‖ ≤ r_j, ‖e_j‖ ≤ √τ·g_j} — every pose with
// every term ≤ UB is in it — with t₁₂ in a trial box; certified, and kept only when the t₁₂-box the cut
// then implies lies strictly inside the trial box (the set is convex and contains the start: as in
// γ-initialisation, it then lies inside the trial box altogether).
bool PoseSearch::depthRange(double& Tlo, double& Thi) {
    const double cut = std::sqrt(tau());
    const Eigen::Vector3d tc = out_.t;
    for (double Rb = 1e3 * (1 + tc.norm()); Rb <= 1e9 * (1 + tc.norm()); Rb *= 1e3) {
        bnb::ConicBuilder B;
        for (int k = 0; k < 3; ++k) {
            const double lo = k == 2 ? -D_.r.maxCoeff() : tc[k] - Rb, hi = tc[k] + Rb;
            B.addVariable(lo, hi);
            B.addNonneg(AffineExpr().add(k, 1.0).plus(-lo));
            B.addNonneg(AffineExpr().add(k, -1.0).plus(hi));
        }
        for (int j = 0; j < D_.N; ++j) {
            const double r = D_.r[j];
            const int yv = B.addVariable(-r, r);
            B.addVariable(-r, r);
            B.addVariable(-r, r);
            for (int k = 0; k < 3; ++k) {
                B.addNonneg(AffineExpr().add(yv + k, 1.0).plus(r));
                B.addNonneg(AffineExpr().add(yv + k, -1.0).plus(r));
            }
            B.addSoc({AffineExpr().plus(r), AffineExpr().add(yv, 1.0), AffineExpr().add(yv + 1, 1.0),
                      AffineExpr().add(yv + 2, 1.0)});
            B.addSoc({AffineExpr().add(yv + 2, cut).add(2, cut), residualRow(D_, j, 0, 0, yv, gamma_),
                      residualRow(D_, j, 1, 0, yv, gamma_)});
        }
        const conic::Problem prob = B.finish();
        conic::Settings st;
        st.gapAbsTol = st.gapRelTol = 1e-6;
        conic::Solver solver(prob, st);
        double v[2];
        for (int s = 0; s < 2; ++s) {
            conic::Vector c = conic::Vector::Zero(prob.numVariables());
            c[2] = s == 0 ? 1.0 : -1.0;
            solver.updateC(c);
            solver.solve();
            ++out_.socpSolves;
            out_.socpIterations += solver.info().iterations;
            out_.timeSocp += solver.info().timeTotal + (s == 0 ? solver.info().timeSetup : 0.0);
            if (!std::isfinite(solver.info().lowerBound))
                return false;
            v[s] = s == 0 ? solver.info().lowerBound : -solver.info().lowerBound;
        }
        Tlo = v[0] - 1e-12 * (1 + std::abs(v[0]));
        Thi = v[1] + 1e-12 * (1 + std::abs(v[1]));
        // t₁₂ from any one point's cut: q = (Y+t)₁₂ − m·g with ‖A q‖ ≤ γ·√τ·g, g ∈ [0, Thi + r_j].
        const Eigen::Matrix2d Ainv = D_.A.inverse();
        tlo_ = Eigen::Vector3d::Constant(-kInf);
        thi_ = Eigen::Vector3d::Constant(kInf);
        for (int j = 0; j < D_.N; ++j) {
            const double gmax = Thi + D_.r[j];
            for (int k = 0; k < 2; ++k) {
                const double qmax = Ainv.row(k).norm() * gamma_ * cut * gmax;
                const double mg0 = std::min(0.0, D_.m(k, j) * gmax), mg1 = std::max(0.0, D_.m(k, j) * gmax);
                const double lo = mg0 - qmax - D_.r[j], hi = mg1 + qmax + D_.r[j];
                tlo_[k] = std::max(tlo_[k], lo - 1e-12 * (1 + std::abs(lo)));
                thi_[k] = std::min(thi_[k], hi + 1e-12 * (1 + std::abs(hi)));
            }
        }
        tlo_[2] = Tlo;
        thi_[2] = Thi;
        const double margin = 1e-3 * Rb;
        if (tlo_[0] > tc[0] - Rb + margin && thi_[0] < tc[0] + Rb - margin && tlo_[1] > tc[1] - Rb + margin &&
            thi_[1] < tc[1] + Rb - margin && Thi < tc[2] + Rb - margin)
            return true;
    }
    return false;
}

void PoseSearch::run(const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0, double ub) {
    out_.R = R0;
    out_.t = t0;
    out_.cost = ub;
    auto finish = [&](Status s, double lb, const std::string& msg) {
        out_.status = s;
        out_.lowerBound = std::min(lb, out_.cost);
        out_.message = msg;
    };
    if (out_.cost <= tolerance())
        return finish(STATUS_OPTIMAL, 0.0, "the start is optimal (cost within tolerance of 0)");
    chooseSubset();
    double Tlo = 0, Thi = 0;
    const Clock::time_point t0c = Clock::now();
    if (!depthRange(Tlo, Thi))
        return finish(STATUS_NUMERICAL_ERROR, 0.0, "no certified range for the depth of the centroid");
    out_.timeInit += since(t0c);

    std::vector<Node> nodes;
    NodeOrder order{&nodes};
    std::priority_queue<int, std::vector<int>, NodeOrder> open(order);
    double prunedMin = kInf;
    // 4³ boxes over [−π, π]³, those with a rotation vector of norm ≤ π (every rotation has one).
    const double h = kPi / 4;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            for (int c = 0; c < 4; ++c) {
                Node n;
                n.w0 = Eigen::Vector3d(-kPi + (2 * a + 1) * h, -kPi + (2 * b + 1) * h, -kPi + (2 * c + 1) * h);
                n.h = Eigen::Vector3d::Constant(h);
                const Eigen::Vector3d nearest = n.w0.cwiseAbs() - n.h;
                if (nearest.cwiseMax(0.0).norm() > kPi)
                    continue;
                n.Tlo = Tlo;
                n.Thi = Thi;
                evaluate(n);
                ++out_.nodes;
                if (n.lb >= threshold()) {
                    prunedMin = std::min(prunedMin, n.lb);
                    continue;
                }
                nodes.push_back(n);
                open.push(static_cast<int>(nodes.size()) - 1);
            }
    Status status = STATUS_OPTIMAL;
    std::string message;
    while (!open.empty()) {
        const int top = open.top();
        if (nodes[top].lb >= threshold())
            break;
        if (out_.iterations >= p_.maxIterations) {
            status = STATUS_ITERATION_LIMIT;
            message = "maxIterations reached";
            break;
        }
        if (p_.timeLimit > 0 && since(start_) > p_.timeLimit) {
            status = STATUS_TIME_LIMIT;
            message = "timeLimit reached";
            break;
        }
        open.pop();
        ++out_.iterations;
        const Node parent = nodes[top];
        const double dT = parent.Thi - parent.Tlo;
        // DESIGN §6: split the depth when the gap the secant leaves at the relaxed point exceeds the rest.
        // Measured on 8 instances of 6 points (nodes, median): this rule 717; "relative depth width > k·θ"
        // 2173 (k = 0.5), 1048 (1), 844 (2), 779 (4), 699 (10), never-depth hits the iteration limit.
        const bool depth = parent.hasStar ? parent.depthGap > parent.rotationGap : dT > 0.5 * parent.Thi;
        for (int side = 0; side < 2; ++side) {
            Node child = parent;
            if (depth) {
                double v = parent.hasStar ? parent.tStar[2] : 0.5 * (parent.Tlo + parent.Thi);
                v = std::min(std::max(v, parent.Tlo + 0.2 * dT), parent.Thi - 0.2 * dT);
                (side == 0 ? child.Thi : child.Tlo) = v;
            } else {
                int k = 0;
                child.h.maxCoeff(&k);
                child.h[k] *= 0.5;
                child.w0[k] += (side == 0 ? -1 : 1) * child.h[k];
            }
            evaluate(child);
            ++out_.nodes;
            if (child.lb >= threshold()) {
                prunedMin = std::min(prunedMin, child.lb);
                continue;
            }
            nodes.push_back(child);
            open.push(static_cast<int>(nodes.size()) - 1);
        }
    }
    double lb = prunedMin;
    if (!open.empty())
        lb = std::min(lb, nodes[open.top()].lb);
    if (status == STATUS_OPTIMAL && !(out_.cost - lb <= tolerance()))
        status = STATUS_NUMERICAL_ERROR;
    finish(status, lb, message);
}

}  // namespace

PoseSolution solvePose(const Eigen::MatrixXd& Xin, const Eigen::MatrixXd& min, const Eigen::Matrix2d& A,
                       const Params& params) {
    const Clock::time_point start = Clock::now();
    PoseSolution out;
    const int N = static_cast<int>(Xin.rows());
    if (params.norm != NORM_L2_L2)
        CV_Error(Error::StsBadArg, cv::format("params.norm must be NORM_L2_L2 for solvePnPGlobal, got %d", int(params.norm)));
    // The start: SQPnP on the normalised points, then LM in pixels.
    std::vector<cv::Point3d> obj(N);
    std::vector<cv::Point2d> img(N);
    for (int j = 0; j < N; ++j) {
        obj[j] = cv::Point3d(Xin(j, 0), Xin(j, 1), Xin(j, 2));
        img[j] = cv::Point2d(min(j, 0), min(j, 1));
    }
    const Eigen::Vector3d centroid = Xin.colwise().mean().transpose();
    Data D;
    D.N = N;
    D.A = A;
    D.m = min.transpose();
    Eigen::Matrix3Xd Xc = Xin.transpose().colwise() - centroid;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    double best = kInf;
    for (int method : {cv::SOLVEPNP_SQPNP, cv::SOLVEPNP_EPNP, cv::SOLVEPNP_ITERATIVE}) {
        cv::Mat rvec, tvec;
        bool ok = false;
        try {
            ok = cv::solvePnP(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false, method);
        } catch (const cv::Exception&) {
            ok = false;
        }
        if (!ok)
            continue;
        Eigen::Vector3d w, tt;
        cv::cv2eigen(rvec.reshape(1, 3), w);
        cv::cv2eigen(tvec.reshape(1, 3), tt);
        const Eigen::Matrix3d Rc = expSO3(w);
        const Eigen::Vector3d tcen = Rc * centroid + tt;  // centroid in the camera frame
        D.X = Xc;
        const double c = poseCost(D, Rc, tcen);
        if (c < best) {
            best = c;
            R = Rc;
            t = tcen;
        }
    }
    if (!std::isfinite(best)) {
        out.status = STATUS_NUMERICAL_ERROR;
        out.message = "no local start with every point in front of the camera";
        out.timeTotal = since(start);
        return out;
    }
    // Scale: the centroid's depth becomes 1.
    const double s = t[2];
    D.X = Xc / s;
    D.r.resize(N);
    for (int j = 0; j < N; ++j)
        D.r[j] = D.X.col(j).norm();
    t /= s;
    double cost = poseCost(D, R, t);
    const Clock::time_point tp = Clock::now();
    polishPose(D, R, t, cost, 200);
    out.timePolish = since(tp);
    out.startCost = cost;
    const double gamma = std::max(std::sqrt(cost), 1e-9 * (1 + A.norm()));
    out.timeInit = since(start) - out.timePolish;
    PoseSearch(D, params, gamma, out).run(R, t, cost);
    // Back to the caller's object frame: Y = R·(X − X̄) + t  ⇒  t_caller = s·t − R·X̄.
    out.t = s * out.t - out.R * centroid;
    out.timeTotal = since(start);
    return out;
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
