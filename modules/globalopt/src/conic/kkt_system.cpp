#include "kkt_system.hpp"

#include "float_bits.hpp"
#include "kkt_order.hpp"

#include <Eigen/OrderingMethods>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace cv {
namespace globalopt {
namespace conic {

void KktSystem::setup(const SparseMatrix& A, const SparseMatrix& G, const ConeSet& cones,
                      double staticReg) {
    A_ = &A;
    G_ = &G;
    cones_ = &cones;
    n_ = static_cast<int>(G.cols());
    p_ = static_cast<int>(A.rows());
    m_ = static_cast<int>(G.rows());
    dim_ = n_ + p_ + m_;
    delta_ = staticReg;
    const int yo = n_, zo = n_ + p_;
    const int* Ap = A.outerIndexPtr();
    const int* Ai = A.innerIndexPtr();
    const int* Gp = G.outerIndexPtr();
    const int* Gi = G.innerIndexPtr();

    // The entries of the upper triangle in the original order: x diagonal, A, G, y diagonal, orthant
    // diagonal, each SOC block row by row. forEachEntry(f, column) calls f(row, col, slot) for each
    // diagonal and SOC entry, slot the entry's element of posDiagX_, posDiagY_, …, which receives its
    // position in Kx_, and column(j, o, rows, count, slots) for each column j of A and of G: the
    // entries (j, o + rows[k]), k < count, with their slots in posA_ / posG_. A column shares its
    // node j, so the passes keep what they count or fill for j in a register rather than in memory
    // (each entry would wait on the previous one's store). The passes below enumerate the entries
    // again rather than store them.
    const int numA = static_cast<int>(A.nonZeros()), numG = static_cast<int>(G.nonZeros());
    posDiagX_.resize(n_);
    posA_.resize(numA);
    posG_.resize(numG);
    posDiagY_.resize(p_);
    posOrth_.resize(cones.nonneg());
    int numEntries = n_ + numA + numG + p_ + cones.nonneg();
    int numSocEntries = 0;
    for (int k = 0; k < cones.numSoc(); ++k) {
        const int d = cones.socSize(k);
        numSocEntries += d * (d + 1) / 2;
    }
    numEntries += numSocEntries;
    posSoc_.resize(numSocEntries);
    auto forEachEntry = [&](auto&& f, auto&& column) {
        for (int j = 0; j < n_; ++j) f(j, j, posDiagX_[j]);
        for (int j = 0; j < n_; ++j) column(j, yo, Ai + Ap[j], Ap[j + 1] - Ap[j], posA_.data() + Ap[j]);
        for (int j = 0; j < n_; ++j) column(j, zo, Gi + Gp[j], Gp[j + 1] - Gp[j], posG_.data() + Gp[j]);
        for (int i = 0; i < p_; ++i) f(yo + i, yo + i, posDiagY_[i]);
        for (int i = 0; i < cones.nonneg(); ++i) f(zo + i, zo + i, posOrth_[i]);
        int* slot = posSoc_.data();
        for (int k = 0; k < cones.numSoc(); ++k) {
            const int o = zo + cones.socStart(k), d = cones.socSize(k);
            for (int a = 0; a < d; ++a)
                for (int b = a; b < d; ++b) f(o + a, o + b, *slot++);
        }
    };

    // The order: the local arrow order where the pattern plainly is an arrow; else minimum degree
    // on the full symmetric pattern (Eigen's AMD; P.indices()[new] = old), or the arrow order
    // built from it if its factor is no larger.
    // The symmetric pattern (both triangles) by counting: every KKT position is one entry.
    Graph& pat = pat_;
    pat.start.assign(dim_ + 1, 0);
    forEachEntry(
        [&](int r, int c, int&) {
            pat.start[c + 1]++;
            if (r != c) pat.start[r + 1]++;
        },
        [&](int j, int o, const int* rows, int count, int*) {
            pat.start[j + 1] += count;
            for (int k = 0; k < count; ++k) pat.start[o + rows[k] + 1]++;
        });
    for (int j = 0; j < dim_; ++j) pat.start[j + 1] += pat.start[j];
    pat.index.resize(pat.start[dim_]);
    std::vector<int>& next = next_;
    next.assign(pat.start.begin(), pat.start.end() - 1);  // the fill positions (again below)
    forEachEntry(
        [&](int r, int c, int&) {
            pat.index[next[c]++] = r;
            if (r != c) pat.index[next[r]++] = c;
        },
        [&](int j, int o, const int* rows, int count, int*) {
            int q = next[j];
            for (int k = 0; k < count; ++k) {
                const int r = o + rows[k];
                pat.index[next[r]++] = j;
                pat.index[q++] = r;
            }
            next[j] = q;
        });
    int trailing = 0;
    std::vector<char>& shared = shared_;
    // The size of an arrow order's dense trailing block (from the first shared node on), or −1 when
    // it is too large for BlockLdl (so W stays small).
    auto arrowTrailing = [&](const std::vector<int>& order) {
        int first = dim_;
        for (int v = 0; v < dim_; ++v)
            if (shared[v]) first = std::min(first, order[v]);
        const int s = dim_ - first;
        return s <= 64 && double(dim_ - s) * s <= 4e6 ? s : -1;
    };
    // The arrow structure with small terms: ordered term by term, no global minimum degree.
    std::vector<int>& local = local_;  // empty: no order (yet)
    if (!localArrowOrder(pat, n_, p_, shared, local, orderScratch_)) local.clear();
    // (with a shared set too, localArrowOrder leaves the smallest systems to smallOrder, below)
    if (local.empty() && cones.numSoc() >= 3 && dim_ >= kLocalArrowMinNodes) {
        // the shared unknowns of a small arrow problem need not stand out by degree; they do by
        // the cone blocks they reach (coneCouplingColumns)
        std::vector<int> socOfRow(m_, -1);
        for (int k = 0; k < cones.numSoc(); ++k)
            std::fill_n(socOfRow.begin() + cones.socStart(k), cones.socSize(k), k);
        const std::vector<char> coupling = coneCouplingColumns(n_, Gp, Gi, socOfRow, dim_);
        if (!coupling.empty() && !localArrowOrder(pat, n_, p_, shared, local, orderScratch_, &coupling))
            local.clear();
    }
    bool haveOrder = false;
    if (local.empty() && dim_ <= 64) {
        // a small system: one greedy order of the whole graph, no arrow (its dense block would be
        // most of the matrix)
        if (smallOrder(pat, n_, p_, local, orderScratch_)) {
            perm_.swap(local);  // both keep their buffers for a reused KktSystem
            haveOrder = true;
        } else {
            local.clear();
        }
    }
    if (!haveOrder && !local.empty()) {
        if (!isStableOrder(pat, n_, p_, local)) local = stableOrder(pat, n_, p_, local);  // built stable
        const int s = arrowTrailing(local);
        if (s >= 0) {
            perm_.swap(local);
            trailing = s;
            haveOrder = true;
        }
    }
    if (!haveOrder) {
        // Eigen's AMD on that pattern directly (AMDOrdering would first form A + Aᵀ, which is most of
        // its cost here). It overwrites its argument, reads none of its values, and first enlarges it
        // by nnz/5 + 2·dim entries of elbow room: reserved here, so that it does not reallocate.
        Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
        {
            const Eigen::Index nnz = static_cast<Eigen::Index>(pat.index.size());
            Eigen::SparseMatrix<double, Eigen::ColMajor, int> work(dim_, dim_);
            work.reserve(nnz + nnz / 5 + 2 * Eigen::Index(dim_));
            work.resizeNonZeros(nnz);
            std::copy(pat.start.begin(), pat.start.end(), work.outerIndexPtr());
            std::copy(pat.index.begin(), pat.index.end(), work.innerIndexPtr());
            Eigen::internal::minimum_degree_ordering(work, P);
        }
        std::vector<int> amdOrder(dim_);
        for (int i = 0; i < dim_; ++i) amdOrder[P.indices()[i]] = i;
        amdOrder = stableOrder(pat, n_, p_, amdOrder);
        std::vector<int> arrow = arrowOrder(pat, n_, amdOrder, shared);
        if (!arrow.empty()) {
            arrow = stableOrder(pat, n_, p_, arrow);
            // The arrow order factors its trailing block densely (BlockLdl), which pays whenever the
            // sparse part is no dearer than the minimum-degree factor. The costs come from the
            // symmetric pattern and the order: only the chosen order's permuted pattern is built
            // (below).
            const int s = arrowTrailing(arrow);
            if (s >= 0 &&
                SparseLdl::factorCost(dim_, pat.start, pat.index, arrow) <=
                    SparseLdl::factorCost(dim_, pat.start, pat.index, amdOrder)) {
                perm_ = std::move(arrow);
                trailing = s;
                haveOrder = true;
            }
        }
        if (!haveOrder) perm_ = std::move(amdOrder);
    }
    // Upper-triangle CSC of the permuted pattern by a counting sort on the column (rows within a
    // column need no order for the up-looking factorisation); writes each entry's slot.
    Kp_.assign(dim_ + 1, 0);
    forEachEntry([&](int r, int c, int&) { Kp_[std::max(perm_[r], perm_[c]) + 1]++; },
        [&](int j, int o, const int* rows, int count, int*) {
            const int pj = perm_[j];
            int own = 0;  // the entries in column pj (those whose other node comes first)
            for (int k = 0; k < count; ++k) {
                const int pi = perm_[o + rows[k]];
                if (pi > pj) Kp_[pi + 1]++;
                else ++own;
            }
            Kp_[pj + 1] += own;
        });
    for (int j = 0; j < dim_; ++j) Kp_[j + 1] += Kp_[j];
    next.assign(Kp_.begin(), Kp_.end() - 1);
    Ki_.resize(numEntries);
    forEachEntry(
        [&](int r, int c, int& slot) {
            const int i = perm_[r], j = perm_[c];
            slot = next[std::max(i, j)]++;
            Ki_[slot] = std::min(i, j);
        },
        [&](int j, int o, const int* rows, int count, int* slots) {
            const int pj = perm_[j];
            int q = next[pj];
            for (int k = 0; k < count; ++k) {
                const int pi = perm_[o + rows[k]];
                const int slot = pi > pj ? next[pi]++ : q++;
                slots[k] = slot;
                Ki_[slot] = std::min(pi, pj);
            }
            next[pj] = q;
        });
    ldl_.analyse(dim_, Kp_, Ki_, trailing);

    Kx_.assign(numEntries, 0.0);
    sign_.assign(dim_, -1);
    for (int j = 0; j < n_; ++j) sign_[perm_[j]] = +1;
    work_.assign(dim_, 0.0);
    res_.assign(dim_, 0.0);
    corr_.assign(dim_, 0.0);
    res2_.assign(dim_, 0.0);
    rhsPerm_.assign(dim_, 0.0);
    rhsPermB_.assign(dim_, 0.0);
    workB_.assign(dim_, 0.0);
    resB_.assign(dim_, 0.0);
    res2B_.assign(dim_, 0.0);
    corrB_.assign(dim_, 0.0);
    refreshData();
}

void KktSystem::refreshData() {
    for (int k = 0; k < A_->nonZeros(); ++k) Kx_[posA_[k]] = A_->valuePtr()[k];
    for (int k = 0; k < G_->nonZeros(); ++k) Kx_[posG_[k]] = G_->valuePtr()[k];
    ldl_.setCoupling(Kx_);  // K₁₂ (the shared x-columns against the rest) holds only A and G entries
}

void KktSystem::setStaticReg(double delta) { delta_ = delta; }

void KktSystem::writeStaticReg() {
    for (int j = 0; j < n_; ++j) Kx_[posDiagX_[j]] = delta_;
    for (int i = 0; i < p_; ++i) Kx_[posDiagY_[i]] = -delta_;
    factoredDelta_ = delta_;
}

void KktSystem::writeScaling(const ConeSet& cones) {
    writeStaticReg();
    for (int i = 0; i < cones.nonneg(); ++i) Kx_[posOrth_[i]] = -cones.orthantW2(i) - delta_;
    cones.socKktBlocks(delta_, posSoc_.data(), Kx_.data());
}

void KktSystem::writeIdentity() {
    writeStaticReg();
    for (int i = 0; i < cones_->nonneg(); ++i) Kx_[posOrth_[i]] = -1 - delta_;
    const int* pos = posSoc_.data();
    for (int k = 0; k < cones_->numSoc(); ++k) {
        const int d = cones_->socSize(k);
        for (int a = 0; a < d; ++a)
            for (int b = a; b < d; ++b) Kx_[*pos++] = (a == b ? -1 - delta_ : 0.0);
    }
}

bool KktSystem::factor(const ConeSet& cones, double regEps, double regDelta) {
    writeScaling(cones);
    ldl_.factor(Kx_, sign_, regEps, regDelta);
    ++numFactor_;
    return true;
}

bool KktSystem::factorIdentity(double regEps, double regDelta) {
    writeIdentity();
    ldl_.factor(Kx_, sign_, regEps, regDelta);
    ++numFactor_;
    return true;
}

void KktSystem::saveFactor() {
    ldl_.saveFactor();
    savedDelta_ = factoredDelta_;
}

void KktSystem::restoreFactor(const ConeSet& cones) {
    delta_ = savedDelta_;
    writeScaling(cones);  // the refinement's products read K̃ with this δ
    ldl_.restoreFactor();
}

void KktSystem::restoreFactorIdentity() {
    delta_ = savedDelta_;
    writeIdentity();
    ldl_.restoreFactor();
}

// out[c] ← K v[c] for C vectors in one pass over the matrix (each gets exactly the operations of one).
// The factored upper triangle is K̃ = K + δ·diag(sign) (δ on the x diagonal, −δ on the y and z
// diagonals), so K v is its symmetric product minus δ·sign∘v. Column j is the first to write out[j]
// (earlier columns only hold rows < j); the diagonal's contribution through the scatter is
// overwritten by the column's own sum. Two partial sums: the shared columns are long, and one sum
// would wait on each addition.
template <int C>
void KktSystem::multiplyTrueN(const double* const* v, double* const* out) const {
    const double delta = factoredDelta_;
    const int* Kp = Kp_.data();
    const int* Ki = Ki_.data();
    const double* Kx = Kx_.data();
    const int* sign = sign_.data();
    const int dim = dim_;
    for (int j = 0; j < dim; ++j) {
        double vj[C], acc0[C], acc1[C];
        for (int c = 0; c < C; ++c) {
            vj[c] = v[c][j];
            acc0[c] = -delta * sign[j] * vj[c];
            acc1[c] = 0;
        }
        int q = Kp[j];
        const int end = Kp[j + 1];
        if (end - q == 1) {
            // The diagonal alone (every diagonal entry is stored), most columns of the arrow order:
            // its scatter would be overwritten, so only the sum.
            for (int c = 0; c < C; ++c) {
                acc0[c] += Kx[q] * vj[c];
                out[c][j] = acc0[c] + acc1[c];
            }
            continue;
        }
        for (int c = 0; c < C; ++c) out[c][j] = 0;
        for (; q + 1 < end; q += 2) {
            const int i0 = Ki[q], i1 = Ki[q + 1];
            const double k0 = Kx[q], k1 = Kx[q + 1];
            for (int c = 0; c < C; ++c) {
                acc0[c] += k0 * v[c][i0];
                acc1[c] += k1 * v[c][i1];
                out[c][i0] += k0 * vj[c];
                out[c][i1] += k1 * vj[c];
            }
        }
        if (q < end)
            for (int c = 0; c < C; ++c) {
                acc0[c] += Kx[q] * v[c][Ki[q]];
                out[c][Ki[q]] += Kx[q] * vj[c];
            }
        for (int c = 0; c < C; ++c) out[c][j] = acc0[c] + acc1[c];
    }
}

void KktSystem::multiplyTrue(const double* v, double* out) const {
    const double* vs[1] = {v};
    double* outs[1] = {out};
    multiplyTrueN<1>(vs, outs);
}

void KktSystem::multiplyTrue2(const double* v, const double* w, double* out, double* outW) const {
    const double* vs[2] = {v, w};
    double* outs[2] = {out, outW};
    multiplyTrueN<2>(vs, outs);
}

double KktSystem::solve(const double* rhs, double* sol, int refineSteps, Accuracy accuracy) {
    // Everything in the permuted order of the factor: rhs is permuted once, the solution
    // unpermuted once, and the residuals are products with the permuted matrix itself.
    for (int i = 0; i < dim_; ++i) rhsPerm_[perm_[i]] = rhs[i];
    // work ← K̃⁻¹ rhs
    std::copy(rhsPerm_.begin(), rhsPerm_.end(), work_.begin());
    ldl_.solve(work_.data());
    ++numSolve_;
    return refineAndUnpermute(rhs, rhsPerm_.data(), work_, sol, refineSteps, accuracy);
}

double KktSystem::solve2(const double* rhs, double* sol, const double* rhs2, double* sol2, int refineSteps,
                         Accuracy accuracy, double* residual2, bool refineSecond) {
    for (int i = 0; i < dim_; ++i) {
        rhsPerm_[perm_[i]] = rhs[i];
        rhsPermB_[perm_[i]] = rhs2[i];
    }
    std::copy(rhsPerm_.begin(), rhsPerm_.end(), work_.begin());
    std::copy(rhsPermB_.begin(), rhsPermB_.end(), workB_.begin());
    ldl_.solve2(work_.data(), workB_.data());
    numSolve_ += 2;
    if (refineSteps < 0) {
        for (int i = 0; i < dim_; ++i) {
            sol[i] = work_[perm_[i]];
            sol2[i] = workB_[perm_[i]];
        }
        *residual2 = 0;
        lastAccurate_ = false;
        return 0;
    }
    // The refinement of refineAndUnpermute for both systems in lockstep: while both still refine,
    // their products and correction solves share the passes; each follows its own stopping rule.
    // Without refineSecond the second system gets no residual: normB = 0 keeps it inactive.
    const double targetA = refineTarget(rhs, accuracy), targetB = refineTarget(rhs2, accuracy);
    if (refineSecond)
        multiplyTrue2(work_.data(), workB_.data(), res_.data(), resB_.data());
    else
        multiplyTrue(work_.data(), res_.data());
    double normA = finishResidual(rhsPerm_.data(), res_.data());
    double normB = refineSecond ? finishResidual(rhsPermB_.data(), resB_.data()) : 0;
    bool activeA = normA > targetA, activeB = normB > targetB;
    lastAccurate_ = !activeA && !activeB;
    for (int step = 0; step < refineSteps && (activeA || activeB); ++step) {
        double newA = 0, newB = 0;
        if (activeA && activeB) {
            std::copy(res_.begin(), res_.end(), corr_.begin());
            std::copy(resB_.begin(), resB_.end(), corrB_.begin());
            ldl_.solve2(corr_.data(), corrB_.data());
            numSolve_ += 2;
            for (int i = 0; i < dim_; ++i) {
                corr_[i] += work_[i];
                corrB_[i] += workB_[i];
            }
            multiplyTrue2(corr_.data(), corrB_.data(), res2_.data(), res2B_.data());
            newA = finishResidual(rhsPerm_.data(), res2_.data());
            newB = finishResidual(rhsPermB_.data(), res2B_.data());
        } else if (activeA) {
            newA = correctionStep(rhsPerm_.data(), work_, res_, corr_, res2_);
        } else {
            newB = correctionStep(rhsPermB_.data(), workB_, resB_, corrB_, res2B_);
        }
        if (activeA) activeA = acceptStep(newA, normA, targetA, work_, corr_, res_, res2_);
        if (activeB) activeB = acceptStep(newB, normB, targetB, workB_, corrB_, resB_, res2B_);
    }
    for (int i = 0; i < dim_; ++i) {
        sol[i] = work_[perm_[i]];
        sol2[i] = workB_[perm_[i]];
    }
    *residual2 = normB;
    return normA;
}

namespace {

/// max(0, max_i |v_i|) over the entries that are not NaN, in four running maxima (exact and
/// order-free, so the same number as any other order; a NaN loses every std::max it is the
/// second argument of). Eigen's maxCoeff with its NaN policies took ~60 ns on the 29 entries of a
/// two-view system, a third of the residual check there.
double maxAbsSkippingNaN(const double* v, int len) {
    double m0 = 0, m1 = 0, m2 = 0, m3 = 0;
    int i = 0;
    for (; i + 4 <= len; i += 4) {
        m0 = std::max(m0, std::abs(v[i]));
        m1 = std::max(m1, std::abs(v[i + 1]));
        m2 = std::max(m2, std::abs(v[i + 2]));
        m3 = std::max(m3, std::abs(v[i + 3]));
    }
    for (; i < len; ++i) m0 = std::max(m0, std::abs(v[i]));
    return std::max(std::max(m0, m1), std::max(m2, m3));
}

}  // namespace

double KktSystem::refineTarget(const double* rhs, Accuracy accuracy) const {
    // The targets of Accuracy (the header says why each), from ‖rhs‖∞ without its NaNs.
    const double rhsNorm = maxAbsSkippingNaN(rhs, dim_);
    return accuracy == Accuracy::Tight ? 1e-10 + 1e-11 * rhsNorm : 1e-9 + 1e-10 * rhsNorm;
}

double KktSystem::finishResidual(const double* b, double* r) const {
    // r ← b − r (r held K v), and its ∞-norm; ∞ if any entry is not finite.
    std::uint64_t bad = 0;
    for (int i = 0; i < dim_; ++i) {
        r[i] = b[i] - r[i];
        bad |= detail::nonFiniteBit(r[i]);
    }
    if (detail::anyNonFinite(bad)) return std::numeric_limits<double>::infinity();
    return maxAbsSkippingNaN(r, dim_);
}

double KktSystem::correctionStep(const double* b, const std::vector<double>& work, const std::vector<double>& res,
                                 std::vector<double>& corr, std::vector<double>& res2) {
    // corr ← work + K̃⁻¹res, res2 ← b − K corr; returns ‖res2‖
    std::copy(res.begin(), res.end(), corr.begin());
    ldl_.solve(corr.data());
    ++numSolve_;
    for (int i = 0; i < dim_; ++i) corr[i] += work[i];
    multiplyTrue(corr.data(), res2.data());
    return finishResidual(b, res2.data());
}

bool KktSystem::acceptStep(double newNorm, double& resNorm, double target, std::vector<double>& work,
                           std::vector<double>& corr, std::vector<double>& res, std::vector<double>& res2) {
    // Keeps the correction if it lowered the residual; returns whether to refine further.
    if (!(newNorm < resNorm)) return false;  // refinement stalled: keep the better iterate
    std::swap(work, corr);
    std::swap(res, res2);
    const bool slow = newNorm > resNorm / 5;
    resNorm = newNorm;
    return !slow && resNorm > target;
}

double KktSystem::refineAndUnpermute(const double* rhs, const double* b, std::vector<double>& work, double* sol,
                                     int refineSteps, Accuracy accuracy) {
    auto unpermute = [&]() {
        for (int i = 0; i < dim_; ++i) sol[i] = work[perm_[i]];
    };
    if (refineSteps < 0) {  // caller accepts the regularised solve unchecked
        unpermute();
        lastAccurate_ = false;
        return 0;
    }
    const double target = refineTarget(rhs, accuracy);
    multiplyTrue(work.data(), res_.data());
    double resNorm = finishResidual(b, res_.data());
    bool active = resNorm > target;
    lastAccurate_ = !active;
    for (int step = 0; step < refineSteps && active; ++step) {
        const double newNorm = correctionStep(b, work, res_, corr_, res2_);
        active = acceptStep(newNorm, resNorm, target, work, corr_, res_, res2_);
    }
    unpermute();
    return resNorm;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
