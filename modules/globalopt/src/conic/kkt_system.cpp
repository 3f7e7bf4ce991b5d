#include "kkt_system.hpp"

#include <Eigen/OrderingMethods>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

namespace cv {
namespace globalopt {
namespace conic {

namespace {

/// The symmetric pattern of K (both triangles), CSC: the neighbours of node v (itself included) are
/// index[start[v]] … index[start[v + 1] − 1].
struct Graph {
    std::vector<int> start, index;
    int size() const { return static_cast<int>(start.size()) - 1; }
};

/// The arrow order: the unknowns shared by many terms (x-columns of unusually high degree) last,
/// every connected component of the rest (a term: its own variables and cone rows) contiguous,
/// each in the order `base` gives it. Eliminating a whole term before the shared block is what
/// makes the factorisation per-term blocks plus one small Schur complement. Empty if the pattern
/// has no such structure.
std::vector<int> arrowOrder(const Graph& pat, int n,
                            const std::vector<int>& base, std::vector<char>& shared) {
    const int N = pat.size();
    std::vector<int> degree(N);
    for (int j = 0; j < N; ++j) degree[j] = pat.start[j + 1] - pat.start[j];
    std::vector<int> sortedDeg(degree);
    std::nth_element(sortedDeg.begin(), sortedDeg.begin() + N / 2, sortedDeg.end());
    const int threshold = std::max(16, 8 * sortedDeg[N / 2]);
    shared.assign(N, 0);
    int numShared = 0;
    for (int j = 0; j < n; ++j)
        if (degree[j] > threshold) shared[j] = 1, ++numShared;
    if (numShared == 0 || numShared > N / 4) return {};
    // connected components of the graph without the shared nodes
    std::vector<int> comp(N, -1), stack;
    int numComp = 0;
    for (int s0 = 0; s0 < N; ++s0) {
        if (shared[s0] || comp[s0] >= 0) continue;
        comp[s0] = numComp;
        stack.assign(1, s0);
        while (!stack.empty()) {
            const int v = stack.back();
            stack.pop_back();
            for (int k = pat.start[v]; k < pat.start[v + 1]; ++k) {
                const int w = pat.index[k];
                if (!shared[w] && comp[w] < 0) {
                    comp[w] = numComp;
                    stack.push_back(w);
                }
            }
        }
        ++numComp;
    }
    if (numComp < 2) return {};
    // within a component, the nodes adjacent to the shared block go last (they carry its Schur
    // complement update; eliminating them early spreads the shared columns over the term)
    std::vector<char> boundary(N, 0);
    for (int v = 0; v < N; ++v)
        if (!shared[v])
            for (int k = pat.start[v]; k < pat.start[v + 1]; ++k)
                if (shared[pat.index[k]]) boundary[v] = 1;
    // The order: components by the earliest base position of their nodes, each its inner nodes then
    // its boundary nodes, the shared nodes after all of them; each group in base order. Buckets
    // filled in base order give it without a sort (base is a permutation, so there are no ties).
    std::vector<int> byBase(N), rank(numComp, -1);
    for (int v = 0; v < N; ++v) byBase[base[v]] = v;
    int numRanked = 0;
    for (int v : byBase)
        if (!shared[v] && rank[comp[v]] < 0) rank[comp[v]] = numRanked++;
    auto bucket = [&](int v) { return shared[v] ? 2 * numComp : 2 * rank[comp[v]] + boundary[v]; };
    std::vector<int> next(2 * numComp + 2, 0);
    for (int v = 0; v < N; ++v) ++next[bucket(v) + 1];
    for (size_t b = 1; b < next.size(); ++b) next[b] += next[b - 1];
    std::vector<int> perm(N);
    for (int v : byBase) perm[v] = next[bucket(v)]++;
    return perm;
}

/// The arrow order without a global minimum-degree order, for the patterns where it is plainly
/// right: a few shared x-columns of high degree (as arrowOrder finds them) and every other connected
/// component small (at most 64 nodes). Each component is ordered on its own by a greedy minimum
/// degree on its elimination graph (bit masks), under the rules of stableOrder (a variable after
/// one of its cone rows, an equality row after all of its variables), with the nodes adjacent to the
/// shared block (or filled towards it) taken last; components one after another, the shared nodes
/// at the end. Empty if the pattern does not qualify (the caller falls back to minimum degree).
std::vector<int> localArrowOrder(const Graph& pat, int n, int p,
                                 std::vector<char>& shared) {
    using Mask = unsigned long long;
    constexpr int kMaxComp = 64;
    const int N = pat.size();
    // Small systems keep the minimum-degree path: its analysis costs next to nothing there, and
    // it gives them the factor (and so the rounding) they always had.
    if (N < 64) return {};
    const int* Pp = pat.start.data();
    const int* Pi = pat.index.data();
    std::vector<int> degree(N);
    for (int j = 0; j < N; ++j) degree[j] = Pp[j + 1] - Pp[j];
    std::vector<int> sortedDeg(degree);
    std::nth_element(sortedDeg.begin(), sortedDeg.begin() + N / 2, sortedDeg.end());
    const int threshold = std::max(12, 3 * sortedDeg[N / 2]);  // the shared columns stand out by far
    shared.assign(N, 0);
    int numShared = 0;
    for (int j = 0; j < n; ++j)
        if (degree[j] > threshold) shared[j] = 1, ++numShared;
    if (numShared == 0 || numShared > N / 4) return {};
    auto type = [&](int v) { return v < n ? 1 : (v < n + p ? 2 : 0); };  // 0 cone row, 1 variable, 2 equality

    std::vector<int> perm(N, -1), nodes, stack, local(N, -1);
    nodes.reserve(kMaxComp);
    std::vector<char> seen(N, 0);
    Mask orig[kMaxComp], adj[kMaxComp];
    int waiting[kMaxComp];
    int next = 0, numComp = 0;
    for (int s0 = 0; s0 < N; ++s0) {
        if (shared[s0] || seen[s0]) continue;
        // the component of s0 (without the shared nodes)
        nodes.clear();
        seen[s0] = 1;
        stack.assign(1, s0);
        while (!stack.empty()) {
            const int v = stack.back();
            stack.pop_back();
            if (static_cast<int>(nodes.size()) == kMaxComp) return {};
            nodes.push_back(v);
            for (int k = Pp[v]; k < Pp[v + 1]; ++k) {
                const int w = Pi[k];
                if (!shared[w] && !seen[w]) {
                    seen[w] = 1;
                    stack.push_back(w);
                }
            }
        }
        ++numComp;
        std::sort(nodes.begin(), nodes.end());
        const int c = static_cast<int>(nodes.size());
        for (int a = 0; a < c; ++a) local[nodes[a]] = a;
        Mask boundary = 0, ready = 0;  // the nodes adjacent to the shared block, the nodes that may go
        for (int a = 0; a < c; ++a) {
            const int v = nodes[a];
            Mask m = 0;
            int count = 0;
            const int tv = type(v);
            for (int k = Pp[v]; k < Pp[v + 1]; ++k) {
                const int w = Pi[k];
                if (w == v) continue;
                if (shared[w]) {
                    boundary |= Mask(1) << a;
                } else {
                    m |= Mask(1) << local[w];
                }
                if (tv != 0 && type(w) == (tv == 1 ? 0 : 1)) {
                    if (tv == 2 && shared[w]) return {};  // would wait for the shared block
                    ++count;
                }
            }
            orig[a] = adj[a] = m;
            waiting[a] = tv == 1 ? std::min(count, 1) : (tv == 2 ? count : 0);
            if (waiting[a] == 0) ready |= Mask(1) << a;
        }
        Mask remaining = c == 64 ? ~Mask(0) : (Mask(1) << c) - 1;
        for (int step = 0; step < c; ++step) {
            // the node that may go with the fewest remaining neighbours, off the boundary if any
            // is, the first on ties
            const Mask candidates = remaining & ready;
            if (!candidates) return {};  // stuck: leave it to the general order
            const Mask pool = candidates & ~boundary ? candidates & ~boundary : candidates;
            int best = -1, bestDegree = 0;
            for (Mask r = pool; r; r &= r - 1) {
                const int a = __builtin_ctzll(r);
                const int degree = __builtin_popcountll(adj[a] & remaining);
                if (best < 0 || degree < bestDegree) best = a, bestDegree = degree;
            }
            const Mask nb = adj[best] & remaining & ~(Mask(1) << best);
            for (Mask r = nb; r; r &= r - 1) {
                const int u = __builtin_ctzll(r);
                adj[u] |= nb & ~(Mask(1) << u);
            }
            if (boundary >> best & 1) boundary |= nb;
            remaining &= ~(Mask(1) << best);
            perm[nodes[best]] = next++;
            const int tb = type(nodes[best]);
            const int unlocks = tb == 0 ? 1 : (tb == 1 ? 2 : -1);
            if (unlocks > 0)
                for (Mask r = orig[best]; r; r &= r - 1) {
                    const int u = __builtin_ctzll(r);
                    if (type(nodes[u]) == unlocks && waiting[u] > 0 && --waiting[u] == 0) ready |= Mask(1) << u;
                }
        }
    }
    if (numComp < 2) return {};
    for (int v = 0; v < N; ++v)
        if (shared[v]) perm[v] = next++;
    CV_Assert(next == N);
    return perm;
}

/// Makes an elimination order safe for the quasi-definite KKT matrix: a variable pivot is only δ
/// until a cone row touching it has been eliminated, and an equality row only −δ until the
/// variables in it have; pivoting on either first makes the factor grow like 1/δ (seen: residual
/// 1e114 on a matrix of condition 200, and 0.33 with an equality row eliminated after only one of
/// its variables). So a variable waits for one of its cone rows, an equality row for all of its
/// variables; among the nodes that may go, the one earliest in `base` goes first.
std::vector<int> stableOrder(const Graph& pat, int n, int p,
                             const std::vector<int>& base) {
    const int N = pat.size();
    auto type = [&](int v) { return v < n ? 1 : (v < n + p ? 2 : 0); };  // 0 cone row, 1 variable, 2 equality
    // waiting[v]: how many more eliminations v needs (a variable: one cone row; an equality: each
    // of its variables); 0 = may go.
    std::vector<int> waiting(N, 0);
    for (int v = 0; v < N; ++v) {
        if (type(v) == 0) continue;
        int count = 0;
        for (int k = pat.start[v]; k < pat.start[v + 1]; ++k) {
            const int w = pat.index[k];
            if (w != v && type(w) == (type(v) == 1 ? 0 : 1)) ++count;
        }
        waiting[v] = type(v) == 1 ? std::min(count, 1) : count;
    }
    using Item = std::pair<int, int>;  // (base position, node)
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    for (int v = 0; v < N; ++v)
        if (waiting[v] == 0) queue.push({base[v], v});
    std::vector<int> perm(N, -1);
    int next = 0;
    while (!queue.empty()) {
        const int v = queue.top().second;
        queue.pop();
        perm[v] = next++;
        const int unlocks = type(v) == 0 ? 1 : (type(v) == 1 ? 2 : -1);
        if (unlocks < 0) continue;
        for (int k = pat.start[v]; k < pat.start[v + 1]; ++k) {
            const int w = pat.index[k];
            if (type(w) == unlocks && waiting[w] > 0 && --waiting[w] == 0) queue.push({base[w], w});
        }
    }
    CV_Assert(next == N);
    return perm;
}

/// True if `perm` obeys the rules stableOrder enforces: every variable with a cone row after one of
/// its cone rows, every equality row after all of its variables.
bool isStableOrder(const Graph& pat, int n, int p,
                   const std::vector<int>& perm) {
    const int N = pat.size();
    for (int v = 0; v < n + p; ++v) {
        const bool variable = v < n;
        bool any = false, ok = false;
        for (int k = pat.start[v]; k < pat.start[v + 1]; ++k) {
            const int w = pat.index[k];
            if (variable ? w < n + p : (w >= n || w == v)) continue;  // a variable looks at cone rows, an equality at variables
            any = true;
            if (perm[w] < perm[v]) ok = true;
            else if (!variable) return false;
        }
        if (variable && any && !ok) return false;
    }
    (void)N;
    return true;
}

}  // namespace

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
    // diagonal, each SOC block row by row. forEachEntry(f) calls f(row, col, slot) for each, slot the
    // entry's element of posDiagX_, posA_, …, which receives its position in Kx_; the passes below
    // enumerate the entries again rather than store them.
    const int numA = static_cast<int>(A.nonZeros()), numG = static_cast<int>(G.nonZeros());
    posDiagX_.resize(n_);
    posA_.resize(numA);
    posG_.resize(numG);
    posDiagY_.resize(p_);
    posOrth_.resize(cones.nonneg());
    int numEntries = n_ + numA + numG + p_ + cones.nonneg();
    int numSocEntries = 0, maxSoc = 0;
    for (int k = 0; k < cones.numSoc(); ++k) {
        const int d = cones.socSize(k);
        numSocEntries += d * (d + 1) / 2;
        maxSoc = std::max(maxSoc, d * (d + 1) / 2);
    }
    numEntries += numSocEntries;
    posSoc_.resize(numSocEntries);
    socW2_.assign(maxSoc, 0.0);
    auto forEachEntry = [&](auto&& f) {
        for (int j = 0; j < n_; ++j) f(j, j, posDiagX_[j]);
        for (int j = 0; j < n_; ++j)
            for (int k = Ap[j]; k < Ap[j + 1]; ++k) f(j, yo + Ai[k], posA_[k]);
        for (int j = 0; j < n_; ++j)
            for (int k = Gp[j]; k < Gp[j + 1]; ++k) f(j, zo + Gi[k], posG_[k]);
        for (int i = 0; i < p_; ++i) f(yo + i, yo + i, posDiagY_[i]);
        for (int i = 0; i < cones.nonneg(); ++i) f(zo + i, zo + i, posOrth_[i]);
        int* slot = posSoc_.data();
        for (int k = 0; k < cones.numSoc(); ++k) {
            const int o = zo + cones.socStart(k), d = cones.socSize(k);
            for (int a = 0; a < d; ++a)
                for (int b = a; b < d; ++b) f(o + a, o + b, *slot++);
        }
    };

    // Minimum-degree order of the full symmetric pattern (Eigen's AMD; P.indices()[new] = old),
    // or the arrow order if its factor is smaller.
    // The symmetric pattern (both triangles) by counting: every KKT position is one entry.
    Graph pat;
    pat.start.assign(dim_ + 1, 0);
    forEachEntry([&](int r, int c, int&) {
        pat.start[c + 1]++;
        if (r != c) pat.start[r + 1]++;
    });
    for (int j = 0; j < dim_; ++j) pat.start[j + 1] += pat.start[j];
    pat.index.resize(pat.start[dim_]);
    {
        std::vector<int> next(pat.start.begin(), pat.start.end() - 1);
        forEachEntry([&](int r, int c, int&) {
            pat.index[next[c]++] = r;
            if (r != c) pat.index[next[r]++] = c;
        });
    }
    // Upper-triangle CSC of the permuted pattern by a counting sort on the column (rows within a
    // column need no order for the up-looking factorisation); writes each entry's slot.
    // Returns the cost of factoring it.
    auto buildPattern = [&](const std::vector<int>& perm, bool cost) {
        Kp_.assign(dim_ + 1, 0);
        forEachEntry([&](int r, int c, int&) { Kp_[std::max(perm[r], perm[c]) + 1]++; });
        for (int j = 0; j < dim_; ++j) Kp_[j + 1] += Kp_[j];
        std::vector<int> next(Kp_.begin(), Kp_.end() - 1);
        Ki_.resize(numEntries);
        forEachEntry([&](int r, int c, int& slot) {
            const int i = perm[r], j = perm[c];
            slot = next[std::max(i, j)]++;
            Ki_[slot] = std::min(i, j);
        });
        return cost ? SparseLdl::factorCost(dim_, Kp_, Ki_) : 0.0;
    };
    int trailing = 0;
    std::vector<char> shared;
    // The arrow structure with small terms: ordered term by term, no global minimum degree.
    std::vector<int> local = localArrowOrder(pat, n_, p_, shared);
    if (!local.empty()) {
        if (!isStableOrder(pat, n_, p_, local)) local = stableOrder(pat, n_, p_, local);  // built stable
        int first = dim_;
        for (int v = 0; v < dim_; ++v)
            if (shared[v]) first = std::min(first, local[v]);
        const int s = dim_ - first;
        if (s <= 64 && double(dim_ - s) * s <= 4e6) {
            perm_ = local;
            trailing = s;
            buildPattern(perm_, false);
        } else {
            local.clear();
        }
    }
    if (local.empty()) {
        // Eigen's AMD on that pattern directly (AMDOrdering would first form A + Aᵀ, which is most of
        // its cost here); it overwrites its argument.
        Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
        {
            Eigen::SparseMatrix<double, Eigen::ColMajor, int> work(dim_, dim_);
            work.resizeNonZeros(static_cast<Eigen::Index>(pat.index.size()));
            std::copy(pat.start.begin(), pat.start.end(), work.outerIndexPtr());
            std::copy(pat.index.begin(), pat.index.end(), work.innerIndexPtr());
            std::fill(work.valuePtr(), work.valuePtr() + pat.index.size(), 1.0);
            Eigen::internal::minimum_degree_ordering(work, P);
        }
        std::vector<int> amdOrder(dim_);
        for (int i = 0; i < dim_; ++i) amdOrder[P.indices()[i]] = i;
        amdOrder = stableOrder(pat, n_, p_, amdOrder);
        perm_ = amdOrder;
        const double costAmd = buildPattern(amdOrder, true);
        std::vector<int> arrow = arrowOrder(pat, n_, amdOrder, shared);
        if (!arrow.empty()) {
            arrow = stableOrder(pat, n_, p_, arrow);
            int first = dim_;
            for (int v = 0; v < dim_; ++v)
                if (shared[v]) first = std::min(first, arrow[v]);
            // The arrow order factors its trailing block densely (BlockLdl), which pays whenever the
            // sparse part is no dearer than the minimum-degree factor; bounded so W stays small.
            const int s = dim_ - first;
            if (s <= 64 && double(dim_ - s) * s <= 4e6) {
                if (buildPattern(arrow, true) <= costAmd) {
                    perm_ = arrow;
                    trailing = s;
                } else {
                    buildPattern(perm_, false);  // back to the minimum-degree pattern
                }
            }
        }
    }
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
    const int* pos = posSoc_.data();
    for (int k = 0; k < cones.numSoc(); ++k) {
        cones.socW2Upper(k, socW2_.data());
        const int d = cones.socSize(k);
        int q = 0;
        for (int a = 0; a < d; ++a)
            for (int b = a; b < d; ++b, ++q) Kx_[*pos++] = -socW2_[q] - (a == b ? delta_ : 0.0);
    }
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
    const int* Ki = Ki_.data();
    const double* Kx = Kx_.data();
    for (int j = 0; j < dim_; ++j) {
        double vj[C], acc0[C], acc1[C];
        for (int c = 0; c < C; ++c) {
            vj[c] = v[c][j];
            acc0[c] = -delta * sign_[j] * vj[c];
            acc1[c] = 0;
            out[c][j] = 0;
        }
        int q = Kp_[j];
        const int end = Kp_[j + 1];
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
                         Accuracy accuracy, double* residual2) {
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
    const double targetA = refineTarget(rhs, accuracy), targetB = refineTarget(rhs2, accuracy);
    multiplyTrue2(work_.data(), workB_.data(), res_.data(), resB_.data());
    double normA = finishResidual(rhsPerm_.data(), res_.data()), normB = finishResidual(rhsPermB_.data(), resB_.data());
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
/// max(m, |x|) as std::max does it (a NaN x leaves m as it is).
inline double maxAbs(double m, double x) { return std::max(m, std::abs(x)); }
}  // namespace

double KktSystem::refineTarget(const double* rhs, Accuracy accuracy) const {
    // The targets of Accuracy (the header says why each). Four partial maxima (one would be a chain
    // of dependent comparisons as long as the system):
    // the same maximum, as NaNs are skipped by each.
    double m0 = 0, m1 = 0, m2 = 0, m3 = 0;
    int i = 0;
    for (; i + 3 < dim_; i += 4) {
        m0 = maxAbs(m0, rhs[i]);
        m1 = maxAbs(m1, rhs[i + 1]);
        m2 = maxAbs(m2, rhs[i + 2]);
        m3 = maxAbs(m3, rhs[i + 3]);
    }
    for (; i < dim_; ++i) m0 = maxAbs(m0, rhs[i]);
    const double rhsNorm = std::max(std::max(m0, m1), std::max(m2, m3));
    return accuracy == Accuracy::Tight ? 1e-10 + 1e-11 * rhsNorm : 1e-9 + 1e-10 * rhsNorm;
}

double KktSystem::finishResidual(const double* b, double* r) const {
    // r ← b − r (r held K v), and its ∞-norm (∞ if anything is not finite); partial maxima as in
    // refineTarget.
    double m0 = 0, m1 = 0, m2 = 0, m3 = 0;
    bool nan = false;
    int i = 0;
    for (; i + 3 < dim_; i += 4) {
        r[i] = b[i] - r[i];
        r[i + 1] = b[i + 1] - r[i + 1];
        r[i + 2] = b[i + 2] - r[i + 2];
        r[i + 3] = b[i + 3] - r[i + 3];
        m0 = maxAbs(m0, r[i]);
        m1 = maxAbs(m1, r[i + 1]);
        m2 = maxAbs(m2, r[i + 2]);
        m3 = maxAbs(m3, r[i + 3]);
        nan |= std::isnan(r[i]) | std::isnan(r[i + 1]) | std::isnan(r[i + 2]) | std::isnan(r[i + 3]);
    }
    for (; i < dim_; ++i) {
        r[i] = b[i] - r[i];
        m0 = maxAbs(m0, r[i]);
        nan |= std::isnan(r[i]);
    }
    const double nrm = std::max(std::max(m0, m1), std::max(m2, m3));
    return std::isfinite(nrm) && !nan ? nrm : std::numeric_limits<double>::infinity();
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
