// The elimination orders of the KKT system (kkt_order.hpp).
#include "kkt_order.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <functional>
#include <utility>

namespace cv {
namespace globalopt {
namespace conic {

namespace {

/// Marks as shared the x-columns (the first n nodes) whose degree exceeds max(minThreshold, factor ×
/// the median degree). False if there are none, or more than a quarter of the nodes: no arrow
/// structure.
bool markShared(const Graph& pat, int n, int minThreshold, int factor, std::vector<char>& shared) {
    const int N = pat.size();
    auto degree = [&](int j) { return pat.start[j + 1] - pat.start[j]; };
    std::vector<int> sortedDeg(N);
    for (int j = 0; j < N; ++j) sortedDeg[j] = degree(j);
    std::nth_element(sortedDeg.begin(), sortedDeg.begin() + N / 2, sortedDeg.end());
    const int threshold = std::max(minThreshold, factor * sortedDeg[N / 2]);
    shared.assign(N, 0);
    int numShared = 0;
    for (int j = 0; j < n; ++j)
        if (degree(j) > threshold) shared[j] = 1, ++numShared;
    return numShared > 0 && numShared <= N / 4;
}

}  // namespace

std::vector<int> arrowOrder(const Graph& pat, int n,
                            const std::vector<int>& base, std::vector<char>& shared) {
    const int N = pat.size();
    if (!markShared(pat, n, 16, 8, shared)) return {};
    // Connected components of the graph without the shared nodes, and the boundary nodes (those
    // adjacent to the shared block): within a component they go last (they carry its Schur
    // complement update; eliminating them early spreads the shared columns over the term).
    std::vector<int> comp(N, -1), stack;
    std::vector<char> boundary(N, 0);
    stack.reserve(N);  // each node is pushed at most once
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
                if (shared[w]) {
                    boundary[v] = 1;
                } else if (comp[w] < 0) {
                    comp[w] = numComp;
                    stack.push_back(w);
                }
            }
        }
        ++numComp;
    }
    if (numComp < 2) return {};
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

std::vector<char> coneCouplingColumns(int n, const int* colStart, const int* rowIndex,
                                      const std::vector<int>& socOfRow, int N) {
    std::vector<char> shared;
    for (int j = 0; j < n; ++j) {
        // the rows of a column ascend and a block's rows are consecutive: count the block changes
        int blocks = 0, last = -1;
        for (int k = colStart[j]; k < colStart[j + 1] && blocks < 3; ++k) {
            const int b = socOfRow[rowIndex[k]];
            if (b >= 0 && b != last) ++blocks, last = b;
        }
        if (blocks >= 3) {
            if (shared.empty()) shared.assign(N, 0);
            shared[j] = 1;
        }
    }
    return shared;
}

namespace {

/// Orders one component (`nodes`, ascending, at most 64 of them, no shared node among them) by a
/// greedy minimum degree on its elimination graph (bit masks) under stableOrder's rules, the nodes
/// adjacent to the shared block (or filled towards it) last: perm[v] = next++ in that order. local
/// is scratch of the graph's size. False if the rules leave no node that may go, or if an equality
/// row would wait for a shared variable.
bool orderComponent(const Graph& pat, int n, int p, const std::vector<int>& nodes, const std::vector<char>& shared,
                    std::vector<int>& local, std::vector<int>& perm, int& next) {
    using Mask = unsigned long long;
    constexpr int kMaxComp = 64;
    const int* Pp = pat.start.data();
    const int* Pi = pat.index.data();
    auto type = [&](int v) { return v < n ? 1 : (v < n + p ? 2 : 0); };  // 0 cone row, 1 variable, 2 equality
    Mask orig[kMaxComp], adj[kMaxComp];
    int waiting[kMaxComp];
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
                if (tv == 2 && shared[w]) return false;  // would wait for the shared block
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
        if (!candidates) return false;  // stuck: leave it to the general order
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
    return true;
}

}  // namespace

bool localArrowOrder(const Graph& pat, int n, int p, std::vector<char>& shared, std::vector<int>& perm,
                     OrderScratch& scratch, const std::vector<char>* given) {
    constexpr int kMaxComp = 64;
    const int N = pat.size();
    if (N < kLocalArrowMinNodes) return false;  // one component for smallOrder
    const int* Pp = pat.start.data();
    const int* Pi = pat.index.data();
    if (given) {
        shared = *given;
        const int numShared = static_cast<int>(std::count(shared.begin(), shared.end(), 1));
        if (numShared == 0 || numShared > N / 4) return false;
    } else if (!markShared(pat, n, 12, 3, shared)) {
        return false;  // the shared columns stand out by far
    }

    perm.assign(N, -1);
    std::vector<int>& nodes = scratch.nodes;
    std::vector<int>& stack = scratch.stack;
    std::vector<int>& local = scratch.local;
    local.assign(N, -1);
    nodes.reserve(kMaxComp);
    stack.reserve(N);  // each node is pushed at most once
    std::vector<char>& seen = scratch.seen;
    seen.assign(N, 0);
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
            if (static_cast<int>(nodes.size()) == kMaxComp) return false;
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
        if (!orderComponent(pat, n, p, nodes, shared, local, perm, next)) return false;
    }
    if (numComp < 2) return false;
    for (int v = 0; v < N; ++v)
        if (shared[v]) perm[v] = next++;
    CV_Assert(next == N);
    return true;
}

bool smallOrder(const Graph& pat, int n, int p, std::vector<int>& perm, OrderScratch& scratch) {
    const int N = pat.size();
    if (N > 64) return false;
    std::vector<int>& nodes = scratch.nodes;
    nodes.resize(N);
    for (int v = 0; v < N; ++v) nodes[v] = v;
    scratch.local.assign(N, -1);
    scratch.none.assign(N, 0);
    perm.assign(N, -1);
    int next = 0;
    return orderComponent(pat, n, p, nodes, scratch.none, scratch.local, perm, next);
}

std::vector<int> stableOrder(const Graph& pat, int n, int p,
                             const std::vector<int>& base) {
    const int N = pat.size();
    auto type = [&](int v) { return v < n ? 1 : (v < n + p ? 2 : 0); };  // 0 cone row, 1 variable, 2 equality
    // One scratch allocation: waiting, byBase, late (below).
    std::vector<int> scratch(3 * static_cast<size_t>(N), 0), perm(N, -1);
    int* waiting = scratch.data();
    int* byBase = waiting + N;
    int* late = byBase + N;
    // waiting[v]: how many more eliminations v needs (a variable: one cone row; an equality: each
    // of its variables); 0 = may go. Cone rows come after the n + p others. numWaiting[t]: the nodes
    // of type t still waiting (once none is, the nodes that could unlock them skip the search).
    int numWaiting[3] = {0, 0, 0};
    for (int v = 0; v < n + p; ++v) {
        int count = 0;
        for (int k = pat.start[v]; k < pat.start[v + 1]; ++k) {
            const int w = pat.index[k];
            count += v < n ? w >= n + p : w < n;
        }
        waiting[v] = v < n ? std::min(count, 1) : count;
        if (waiting[v] > 0) ++numWaiting[type(v)];
    }
    // The ready node earliest in base goes next. Positions are scanned in base order; a node that
    // becomes ready behind the scan (its position already passed) is earlier than every node the
    // scan has not reached, so those wait in a heap that goes first (late: a min-heap of positions).
    // That is the order of one priority queue over all ready nodes (positions are distinct), without
    // a heap operation per node.
    for (int v = 0; v < N; ++v) byBase[base[v]] = v;
    int next = 0, scan = 0, numLate = 0;
    while (true) {
        int v;
        if (numLate > 0) {
            std::pop_heap(late, late + numLate, std::greater<int>());
            v = byBase[late[--numLate]];
        } else {
            while (scan < N && waiting[byBase[scan]] != 0) ++scan;
            if (scan == N) break;
            v = byBase[scan++];
        }
        perm[v] = next++;
        const int unlocks = type(v) == 0 ? 1 : (type(v) == 1 ? 2 : -1);
        if (unlocks < 0 || numWaiting[unlocks] == 0) continue;
        for (int k = pat.start[v]; k < pat.start[v + 1]; ++k) {
            const int w = pat.index[k];
            if (type(w) == unlocks && waiting[w] > 0 && --waiting[w] == 0) {
                --numWaiting[unlocks];
                if (base[w] < scan) {
                    late[numLate++] = base[w];
                    std::push_heap(late, late + numLate, std::greater<int>());
                }
            }
        }
    }
    CV_Assert(next == N);
    return perm;
}

bool isStableOrder(const Graph& pat, int n, int p,
                   const std::vector<int>& perm) {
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
    return true;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
