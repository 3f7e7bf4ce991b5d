// Rows of the node relaxation (DESIGN.md §3; the same SOCP as python/globalopt/shapes.py):
//
//   ENVELOPE  min Σ_convex t_i + Σ_other (r'_i + r''_i)
//             f_i(x) ≤ t_i, l_i ≤ t_i ≤ u_i, L_i ≤ g_i(x) ≤ U_i, envelope rows with s = g_i(x)
//   SECANT    min Σ_convex t_i + Σ_other ρ_i,  ρ_i·((U_i + L_i)g_i − U_iL_i) ≥ ‖e_i‖², L_i ≤ g_i ≤ U_i
//   LINEAR    min Σ_convex t_i + Σ_other t_i/U_i,  f_i ≤ t_i, l_i ≤ t_i ≤ u_i, L_i ≤ g_i ≤ U_i
//
// plus the program's inequalities aᵀx + a0 ≥ 0 and xlo ≤ x ≤ xhi as explicit rows: the unknowns' box is part of the node ("for
// triangulation with branching rank r < n the unknowns need an explicit box of their own", §3),
// and singleton rows double as the solver's variable bounds. Epigraphs f ≤ t (§2's table):
// L2_L2 rotated (t/√2, g/√2, e) i.e. t·g ≥ ‖e‖² (g ≡ 1 for a convex term); L2_L1 (t, e) ∈ Q;
// L1_L1 −w ≤ e ≤ w, Σw ≤ t.
#include "bnb/node_relaxation.hpp"

#include "bnb/envelope.hpp"

#include <opencv2/core.hpp>

#include <cmath>

namespace cv {
namespace globalopt {
namespace bnb {

namespace {

const double kInvSqrt2 = 0.70710678118654752440;

void checkVector(const Eigen::VectorXd& v, int n, const char* name) {
    if (v.size() != n)
        CV_Error(Error::StsBadArg, cv::format("%s must have size %d, got %d", name, n, int(v.size())));
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i]))
            CV_Error(Error::StsBadArg, cv::format("%s[%d] must be finite, got %g", name, i, v[i]));
}

// The rows below leave out the coefficients that are zero in the program itself (a resection
// term's numerator and denominator each involve 4 and 3 of the 11 unknowns): such an entry is zero
// at every node, whatever the box, so it is no part of the pattern the nodes share. Kept, it would
// be an explicit zero of G — 55 % of a resection node's entries — that the conic solver carries
// through its KKT system, residuals and products.

// e_ij(x).
AffineExpr numeratorRow(const Term& t, int j, int d) {
    AffineExpr r;
    for (int c = 0; c < d; ++c)
        if (t.E(j, c) != 0)
            r.add(c, t.E(j, c));
    return r.plus(t.e0[j]);
}

// k·g(x) + c0; `varies` marks the coefficients (the secant's (U + L) factor depends on the box).
AffineExpr denominatorRow(const Term& t, int d, double k = 1.0, double c0 = 0.0, bool varies = false) {
    AffineExpr r;
    if (t.convex)
        return r.plus(k + c0, varies);
    for (int c = 0; c < d; ++c)
        if (t.a[c] != 0)
            r.add(c, k * t.a[c], varies);
    return r.plus(k * t.a0 + c0, varies || c0 != 0.0);
}

// f(e) ≤ t, for the norm (§2's table).
void addEpigraph(ConicBuilder& B, const FractionalProgram& P, const Term& term, int t, double u,
                 NodeLayout& lay, int i) {
    const int d = P.d, m = static_cast<int>(term.E.rows());
    std::vector<AffineExpr> cone;
    switch (P.norm) {
    case Norm::L2_L2:
        cone.push_back(AffineExpr().add(t, kInvSqrt2));
        cone.push_back(denominatorRow(term, d, kInvSqrt2));
        for (int j = 0; j < m; ++j)
            cone.push_back(numeratorRow(term, j, d));
        B.addRsoc(cone);
        break;
    case Norm::L2_L1:
        cone.push_back(AffineExpr().add(t, 1.0));
        for (int j = 0; j < m; ++j)
            cone.push_back(numeratorRow(term, j, d));
        B.addSoc(cone);
        break;
    case Norm::L1_L1: {
        AffineExpr sum = AffineExpr().add(t, 1.0);
        for (int j = 0; j < m; ++j) {
            // at the points that matter w = |e| ≤ ‖e‖₁ ≤ u (§3's bounds)
            const int w = B.addVariable(0.0, u);
            if (j == 0)
                lay.w[i] = w;
            AffineExpr e = numeratorRow(term, j, d);
            AffineExpr minus;
            for (const AffineExpr::Entry& en : e.entries)
                minus.add(en.var, -en.coef);
            minus.plus(-e.constant).add(w, 1.0);  // w − e ≥ 0
            B.addNonneg(minus);
            B.addNonneg(e.add(w, 1.0));  // w + e ≥ 0
            sum.add(w, -1.0);
        }
        B.addNonneg(sum);  // t − Σw ≥ 0
        break;
    }
    }
}

}  // namespace

void validateNode(const FractionalProgram& program, const NodeBox& box, RelaxationKind kind,
                  const NodeRelaxationOptions& options) {
    program.validate();
    const int N = program.numTerms();
    checkVector(box.L, N, "box.L");
    checkVector(box.U, N, "box.U");
    checkVector(box.l, N, "box.l");
    checkVector(box.u, N, "box.u");
    checkVector(box.xlo, program.d, "box.xlo");
    checkVector(box.xhi, program.d, "box.xhi");
    if (kind != RelaxationKind::ENVELOPE && kind != RelaxationKind::SECANT && kind != RelaxationKind::LINEAR)
        CV_Error(Error::StsBadArg, cv::format("kind is not a RelaxationKind (%d)", static_cast<int>(kind)));
    if (kind == RelaxationKind::SECANT && program.norm != Norm::L2_L2)
        CV_Error(Error::StsBadArg, "kind SECANT needs program.norm L2_L2 (‖e‖/√affine is not convex, §3)");
    for (int i = 0; i < N; ++i) {
        if (!program.terms[i].convex) {
            if (!(box.L[i] > 0))
                CV_Error(Error::StsBadArg, cv::format("box.L[%d] must be > 0, got %g", i, box.L[i]));
            if (!(box.L[i] < box.U[i]))
                CV_Error(Error::StsBadArg,
                         cv::format("box.L[%d] must be < box.U[%d], got %g ≥ %g", i, i, box.L[i], box.U[i]));
        }
        if (!(box.l[i] >= 0))
            CV_Error(Error::StsBadArg, cv::format("box.l[%d] must be ≥ 0, got %g", i, box.l[i]));
        if (!(box.l[i] < box.u[i]))
            CV_Error(Error::StsBadArg,
                     cv::format("box.l[%d] must be < box.u[%d], got %g ≥ %g", i, i, box.l[i], box.u[i]));
        if (kind == RelaxationKind::ENVELOPE && !options.lowerCones && !program.terms[i].convex &&
            box.l[i] != 0)
            CV_Error(Error::StsBadArg,
                     cv::format("box.l[%d] must be 0 with options.lowerCones false, got %g", i, box.l[i]));
    }
    for (int c = 0; c < program.d; ++c)
        if (!(box.xlo[c] < box.xhi[c]))
            CV_Error(Error::StsBadArg, cv::format("box.xlo[%d] must be < box.xhi[%d], got %g ≥ %g", c, c,
                                                  box.xlo[c], box.xhi[c]));
}

NodeRelaxation buildNodeRelaxation(const FractionalProgram& P, const NodeBox& box, RelaxationKind kind,
                                   const NodeRelaxationOptions& options) {
    validateNode(P, box, kind, options);
    const int N = P.numTerms(), d = P.d;
    ConicBuilder B;
    NodeRelaxation R;
    NodeLayout& lay = R.layout;
    lay.d = d;
    lay.t.assign(N, -1);
    lay.sPrime.assign(N, -1);
    lay.rPrime.assign(N, -1);
    lay.rSecond.assign(N, -1);
    lay.w.assign(N, -1);

    for (int c = 0; c < d; ++c) {
        B.addVariable(box.xlo[c], box.xhi[c]);
        B.addNonneg(AffineExpr().add(c, 1.0).plus(-box.xlo[c], true));  // x − xlo ≥ 0
        B.addNonneg(AffineExpr().add(c, -1.0).plus(box.xhi[c], true));  // xhi − x ≥ 0
    }

    for (const Inequality& q : P.inequalities) {  // aᵀx + a0 ≥ 0
        AffineExpr row;
        for (int c = 0; c < d; ++c)
            if (q.a[c] != 0)
                row.add(c, q.a[c]);
        B.addNonneg(row.plus(q.a0));
    }

    for (int i = 0; i < N; ++i) {
        const Term& term = P.terms[i];
        const double L = box.L[i], U = box.U[i], l = box.l[i], u = box.u[i];
        if (!term.convex) {  // L ≤ g ≤ U
            B.addNonneg(denominatorRow(term, d, 1.0, -L));
            B.addNonneg(denominatorRow(term, d, -1.0, U));
        }
        if (kind == RelaxationKind::SECANT) {
            // ρ·sec(g) ≥ ‖e‖² with sec(g) = (U + L)g − UL ≥ g² on [L, U] (§3). No numerator
            // rows; at a node point ρ = ‖e‖²/sec(g) ≤ ‖e‖²/(L·g) = f/L ≤ u/L, since
            // sec(g) − L·g = U(g − L) ≥ 0 (the convex term: ρ = f ≤ u).
            const int rho = B.addVariable(0.0, term.convex ? u : u / L, 1.0);
            lay.t[i] = rho;
            std::vector<AffineExpr> cone{
                AffineExpr().add(rho, kInvSqrt2),
                term.convex ? AffineExpr().plus(kInvSqrt2)
                            : denominatorRow(term, d, (U + L) * kInvSqrt2, -U * L * kInvSqrt2, true)};
            for (int j = 0; j < term.E.rows(); ++j)
                cone.push_back(numeratorRow(term, j, d));
            B.addRsoc(cone);
            continue;
        }
        // t_i with l ≤ t ≤ u (rows, so the envelope's λ stays in [0, 1]); its cost: 1 for a convex
        // term, 1/U for LINEAR (valid because g ≤ U), 0 for ENVELOPE (the cost is r' + r'').
        const bool linear = kind == RelaxationKind::LINEAR && !term.convex;
        const double ct = term.convex ? 1.0 : (linear ? 1.0 / U : 0.0);
        const int t = B.addVariable(l, u, ct, linear);
        lay.t[i] = t;
        addEpigraph(B, P, term, t, u, lay, i);
        B.addNonneg(AffineExpr().add(t, 1.0).plus(-l, true));
        B.addNonneg(AffineExpr().add(t, -1.0).plus(u, true));
        if (term.convex || kind == RelaxationKind::LINEAR)
            continue;
        const EnvelopeVars ev = appendEnvelope(B, t, denominatorRow(term, d), l, u, L, U, options.lowerCones);
        lay.sPrime[i] = ev.sPrime;
        lay.rPrime[i] = ev.rPrime;
        lay.rSecond[i] = ev.rSecond;
    }
    if (options.objectiveCut) {  // cutValue − Σ c_j z_j ≥ 0
        AffineExpr cut;
        for (int v = 0; v < B.numVariables(); ++v)
            if (B.cost(v) != 0 || kind == RelaxationKind::LINEAR)
                cut.add(v, -B.cost(v), true);
        B.addNonneg(cut.plus(options.cutValue, true));
    }
    R.problem = B.finish(&R.changing);
    return R;
}

Eigen::VectorXd nodeUnknowns(const NodeRelaxation& relaxation, const conic::Vector& conicX) {
    CV_Assert(conicX.size() == relaxation.problem.numVariables());
    return conicX.head(relaxation.layout.d);
}

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
