// The elimination orders of the KKT system (kkt_system.hpp): which node of K to eliminate when.
// The arrow orders put the unknowns that every term shares last, so that the factorisation is
// per-term blocks plus one small dense Schur complement (BlockLdl); stableOrder makes any order
// safe for the quasi-definite matrix. Nodes are numbered as in K: the n variables, then the p
// equality rows, then the cone rows. Orders are given as perm[node] = position. Not a public header.
#pragma once

#include <vector>

namespace cv {
namespace globalopt {
namespace conic {

/// The symmetric pattern of K (both triangles), CSC: the neighbours of node v (itself included) are
/// index[start[v]] … index[start[v + 1] − 1].
struct Graph {
    std::vector<int> start, index;
    int size() const { return static_cast<int>(start.size()) - 1; }
};

/// Scratch of localArrowOrder and smallOrder (kept by the caller, so that a reused KktSystem does
/// not allocate it).
struct OrderScratch {
    std::vector<int> nodes, stack, local;
    std::vector<char> seen, none;
};

/// The arrow order: the unknowns shared by many terms (x-columns of unusually high degree) last,
/// every connected component of the rest (a term: its own variables and cone rows) contiguous,
/// each in the order `base` gives it. Eliminating a whole term before the shared block is what
/// makes the factorisation per-term blocks plus one small Schur complement. Empty if the pattern
/// has no such structure.
std::vector<int> arrowOrder(const Graph& pat, int n,
                            const std::vector<int>& base, std::vector<char>& shared);

/// The fewest nodes localArrowOrder orders: smaller systems are one component for smallOrder.
constexpr int kLocalArrowMinNodes = 64;

/// The arrow order without a global minimum-degree order, for the patterns where it is plainly
/// right: a few shared x-columns of high degree (as arrowOrder finds them) and every other connected
/// component small (at most 64 nodes). Each component is ordered on its own by a greedy minimum
/// degree on its elimination graph (bit masks), under the rules of stableOrder (a variable after
/// one of its cone rows, an equality row after all of its variables), with the nodes adjacent to the
/// shared block (or filled towards it) taken last; components one after another, the shared nodes
/// at the end, into perm. False if the pattern does not qualify (the caller falls back to minimum
/// degree); perm is overwritten either way. With `given`, those are the shared nodes (instead of
/// the high-degree columns).
bool localArrowOrder(const Graph& pat, int n, int p, std::vector<char>& shared, std::vector<int>& perm,
                     OrderScratch& scratch, const std::vector<char>* given = nullptr);

/// The order of a system of at most 64 nodes: localArrowOrder's greedy minimum degree (on the exact
/// elimination graph, under stableOrder's rules) over the whole graph as one component, without a
/// shared block. It costs a few hundred bit operations where a general minimum-degree code would
/// spend microseconds on its own set-up. Into perm; false if N > 64 or the rules get stuck.
bool smallOrder(const Graph& pat, int n, int p, std::vector<int>& perm, OrderScratch& scratch);

/// The x-columns (of the n variables) that touch at least 3 second-order cone blocks, as a shared
/// set for localArrowOrder: in a small arrow problem the unknowns a few terms share need not stand
/// out by degree (resection with 6 points: most of them touch 6–8 rows, like the terms' own
/// variables), but each of them reaches into the cone blocks of several terms, and a term's own
/// variable only into its own. colStart/rowIndex: G in CSC; socOfRow[i]: the SOC block of cone row
/// i, −1 on the orthant. Empty if there are none.
std::vector<char> coneCouplingColumns(int n, const int* colStart, const int* rowIndex,
                                      const std::vector<int>& socOfRow, int N);

/// Makes an elimination order safe for the quasi-definite KKT matrix: a variable pivot is only δ
/// until a cone row touching it has been eliminated, and an equality row only −δ until the
/// variables in it have; pivoting on either first makes the factor grow like 1/δ (seen: residual
/// 1e114 on a matrix of condition 200, and 0.33 with an equality row eliminated after only one of
/// its variables). So a variable waits for one of its cone rows, an equality row for all of its
/// variables; among the nodes that may go, the one earliest in `base` goes first.
std::vector<int> stableOrder(const Graph& pat, int n, int p,
                             const std::vector<int>& base);

/// True if `perm` obeys the rules stableOrder enforces: every variable with a cone row after one of
/// its cone rows, every equality row after all of its variables.
bool isStableOrder(const Graph& pat, int n, int p,
                   const std::vector<int>& perm);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
