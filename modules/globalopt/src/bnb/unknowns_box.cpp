#include "bnb/unknowns_box.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace bnb {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

}  // namespace

XBoxMap makeXBoxMap(const FractionalProgram& P, const BranchingSet& set, double rho, const Eigen::VectorXd& U) {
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
    // Candidates: every numerator row e_ik = E_ik·x + e0_ik with its range on the region, |e_ik| ≤ ρ·g_i
    // ≤ ρ·U_i (ρ for a convex term, g ≡ 1); each is kept as its residual against the rows chosen so far
    // (incremental Gram–Schmidt), and the next pick is the one that adds most per unit of range.
    struct Candidate {
        Eigen::VectorXd row, rest;
        double lo, hi;
    };
    std::vector<Candidate> cand;
    for (int i = 0; i < P.numTerms(); ++i) {
        const Term& t = P.terms[i];
        const double bound = t.convex ? rho : (U.size() == P.numTerms() ? rho * U[i] : kInf);
        if (!std::isfinite(bound))
            continue;
        for (int j = 0; j < t.E.rows(); ++j) {
            const Eigen::VectorXd row = t.E.row(j).transpose();
            if (row.norm() > 0)
                cand.push_back({row, row, roundedDown(-bound - t.e0[j]), roundedUp(bound - t.e0[j])});
        }
    }
    std::vector<Eigen::VectorXd> basis;
    auto project = [&](const Eigen::VectorXd& q) {
        for (Candidate& c : cand)
            c.rest -= q * q.dot(c.rest);
    };
    for (int k = 0; k < r; ++k) {
        Eigen::VectorXd q = map.rows.row(k).transpose();
        for (const Eigen::VectorXd& b : basis)
            q -= b * b.dot(q);
        if (q.norm() > 0) {
            basis.push_back(q.normalized());
            project(basis.back());
        }
    }
    int filled = r;
    while (filled < d) {
        int best = -1;
        double bestScore = 0;
        for (size_t c = 0; c < cand.size(); ++c) {
            const double rn = cand[c].rest.norm();
            if (!(rn > 1e-6 * cand[c].row.norm()))
                continue;
            const double score = rn / (cand[c].hi - cand[c].lo);
            if (score > bestScore) {
                bestScore = score;
                best = static_cast<int>(c);
            }
        }
        if (best < 0)
            break;
        map.rows.row(filled) = cand[best].row.transpose();
        map.fixedLo[filled - r] = cand[best].lo;
        map.fixedHi[filled - r] = cand[best].hi;
        map.solved[filled - r] = 0;
        basis.push_back(cand[best].rest.normalized());
        project(basis.back());
        ++filled;
    }
    // What the numerators leave undetermined: an orthonormal complement, whose ranges are solved for.
    for (int c = 0; c < d && filled < d; ++c) {
        Eigen::VectorXd q = Eigen::VectorXd::Unit(d, c);
        for (const Eigen::VectorXd& b : basis)
            q -= b * b.dot(q);
        if (q.norm() > 1e-3) {
            basis.push_back(q.normalized());
            map.rows.row(filled) = basis.back().transpose();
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
        vlo[k] = roundedDown(L[set.terms[k]] - map.q0[k]);
        vhi[k] = roundedUp(U[set.terms[k]] - map.q0[k]);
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

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
