#include "ldl.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace cv {
namespace globalopt {
namespace conic {

double SparseLdl::factorCost(int n, const std::vector<int>& start, const std::vector<int>& index,
                             const std::vector<int>& perm, long* nonzeros) {
    // The etree and column counts as analyse() computes them, column j of the permuted upper
    // triangle being the neighbours of node inv[j] that come before it: the counts do not depend on
    // the order in which a column's rows are visited.
    std::vector<int> scratch(4 * static_cast<size_t>(n), 0);
    int* etree = scratch.data();
    int* work = etree + n;
    int* colCount = work + n;
    int* inv = colCount + n;
    for (int v = 0; v < n; ++v) inv[perm[v]] = v;
    std::fill(etree, etree + n, -1);
    for (int j = 0; j < n; ++j) {
        work[j] = j;
        const int v = inv[j];
        for (int p = start[v]; p < start[v + 1]; ++p) {
            int i = perm[index[p]];
            while (i < j && work[i] != j) {
                if (etree[i] == -1) etree[i] = j;
                ++colCount[i];
                work[i] = j;
                i = etree[i];
            }
        }
    }
    // Multiply-adds of the factorisation (Σ c_j²/2) plus of two solves (2 Σ c_j) per factorisation.
    double cost = 0;
    long nnz = 0;
    for (int j = 0; j < n; ++j) {
        cost += 0.5 * double(colCount[j]) * colCount[j] + 2.0 * colCount[j];
        nnz += colCount[j];
    }
    if (nonzeros) *nonzeros = nnz;
    return cost;
}

void SparseLdl::analyse(int n, const int* colStart, const int* rowIndex) {
    n_ = n;
    Kp_.assign(colStart, colStart + n + 1);
    Ki_.assign(rowIndex, rowIndex + colStart[n]);
    etree_.assign(n, -1);
    Lp_.assign(n + 1, 0);
    // Scratch of the analysis, one array: per column a visited mark (then the next free position of
    // its column of L), the pattern of the current row, an etree path, a flag.
    scratch_.assign(4 * static_cast<size_t>(n), 0);
    int* next = scratch_.data();
    int* yIdx = next + n;
    int* path = yIdx + n;
    int* inRow = path + n;
    // Elimination tree and column counts of L (QDLDL_etree), the counts in Lp_[i + 1].
    for (int j = 0; j < n; ++j) {
        next[j] = j;
        for (int p = Kp_[j]; p < Kp_[j + 1]; ++p) {
            int i = Ki_[p];
            CV_Assert(i <= j);
            while (next[i] != j) {
                if (etree_[i] == -1) etree_[i] = j;
                Lp_[i + 1]++;
                next[i] = j;
                i = etree_[i];
            }
        }
    }
    for (int i = 0; i < n; ++i) Lp_[i + 1] += Lp_[i];
    Li_.assign(Lp_[n], 0);
    Lx_.assign(Lp_[n], 0.0);
    Dinv_.assign(n, 0.0);
    yVals_.assign(n, 0.0);

    // The elimination schedule: row k of L needs the columns of its pattern in topological order
    // (found through the etree) and writes L(k, cidx) at a position that only depends on the
    // pattern. Recorded once here, factor() just replays it — no etree walks, no markers.
    // One step per nonzero of L.
    schedStart_.assign(n + 1, 0);
    sched_.resize(Lp_[n]);
    int step = 0;
    for (int i = 0; i < n; ++i) next[i] = Lp_[i];
    for (int k = 0; k < n; ++k) {
        int nnzY = 0;
        for (int p = Kp_[k]; p < Kp_[k + 1]; ++p) {
            const int bidx = Ki_[p];
            if (bidx == k || inRow[bidx]) continue;
            int nnzE = 0;
            int nextIdx = bidx;
            while (nextIdx != -1 && nextIdx < k && !inRow[nextIdx]) {
                inRow[nextIdx] = 1;
                path[nnzE++] = nextIdx;
                nextIdx = etree_[nextIdx];
            }
            while (nnzE) yIdx[nnzY++] = path[--nnzE];
        }
        for (int i = nnzY - 1; i >= 0; --i) {
            const int cidx = yIdx[i];
            const int pos = next[cidx]++;
            Li_[pos] = k;
            sched_[step++] = {cidx, Lp_[cidx], pos};
            inRow[cidx] = 0;
        }
        schedStart_[k + 1] = step;
    }
}

int SparseLdl::factor(const double* Kx, const int* sign, double eps, double delta) {
    // Loop overhead and load latency dominate (columns of L hold a few entries): the arrays are
    // read through local pointers (through the members, the compiler reloads them after stores),
    // and a step reads its column, range and target from one record (no dependent load of Lp_).
    const int n = n_;
    int replaced = 0;
    double* y = yVals_.data();
    const int* Kp = Kp_.data();
    const int* Ki = Ki_.data();
    const int* Li = Li_.data();
    const Step* sched = sched_.data();
    const int* schedStart = schedStart_.data();
    double* Lx = Lx_.data();
    double* Dinv = Dinv_.data();
    // Row by row: row k of L solves L(0:k,0:k) D y = K(0:k, k), replaying the recorded schedule.
    for (int k = 0; k < n; ++k) {
        // The whole column, diagonal included, goes through y: y[k] is zero before (no earlier
        // row leaves an entry nonzero, nor reads row k's) and is the diagonal after, or zero
        // when the pattern has none — as y is, at every row, zero again right after.
        for (int p = Kp[k]; p < Kp[k + 1]; ++p) y[Ki[p]] = Kx[p];
        double dk = y[k];
        y[k] = 0;
        for (const Step* s = sched + schedStart[k], *e = sched + schedStart[k + 1]; s != e; ++s) {
            const int cidx = s->col;
            const int pos = s->pos;
            const double yVal = y[cidx];
            for (int j = s->start; j < pos; ++j) y[Li[j]] -= Lx[j] * yVal;
            const double l = yVal * Dinv[cidx];
            Lx[pos] = l;
            dk -= yVal * l;
            y[cidx] = 0;
        }
        if (!(dk * sign[k] > eps)) {
            dk = sign[k] * delta;
            ++replaced;
        }
        Dinv[k] = 1 / dk;
    }
    return replaced;
}

void SparseLdl::saveFactor() {
    // factor() overwrites every value of L and D⁻¹, whatever the storage held before.
    if (savedLx_.size() != Lx_.size() || savedDinv_.size() != Dinv_.size()) {
        savedLx_ = Lx_;
        savedDinv_ = Dinv_;
        return;
    }
    Lx_.swap(savedLx_);
    Dinv_.swap(savedDinv_);
}

void SparseLdl::restoreFactor() {
    Lx_.swap(savedLx_);
    Dinv_.swap(savedDinv_);
}

// The solves read the factor through local pointers: through the members, the compiler reloads
// them after the stores into x (it cannot tell that those leave the members alone).
// They are latency-bound along the etree. The parent of column i is often i + 1 (about half the
// nonempty columns on the CBF sets), and then the first entry of column i (analyse() fills each
// column in increasing row order): that entry's operand is carried in a register from one column
// to the next rather than stored and loaded again (a store-to-load forwarding on the critical
// path). The operations, and their order, are those of the plain loops.

void SparseLdl::forwardSolve(double* x) const {
    // x[i] is final when column i is reached (only earlier columns write it): scaled by D⁻¹ then,
    // the column pushed with the unscaled value — the operations of L⁻¹ then D⁻¹, in one pass.
    // x[i + 1] is then final but for column i's update; column n − 1 is empty.
    const int n = n_;
    if (n == 0) return;
    const int* Lp = Lp_.data();
    const int* Li = Li_.data();
    const double* Lx = Lx_.data();
    const double* Dinv = Dinv_.data();
    double xi = x[0];
    for (int i = 0; i + 1 < n; ++i) {
        x[i] = xi * Dinv[i];
        double next = x[i + 1];
        int j = Lp[i];
        const int e = Lp[i + 1];
        if (xi != 0 && j < e) {
            if (Li[j] == i + 1) next -= Lx[j++] * xi;
            for (; j < e; ++j) x[Li[j]] -= Lx[j] * xi;
        }
        xi = next;
    }
    x[n - 1] = xi * Dinv[n - 1];
}

void SparseLdl::backwardSolve(double* x) const {
    const int n = n_;
    if (n == 0) return;
    const int* Lp = Lp_.data();
    const int* Li = Li_.data();
    const double* Lx = Lx_.data();
    double prev = x[n - 1];  // x[i + 1], final
    for (int i = n - 2; i >= 0; --i) {
        double xi = x[i];
        int j = Lp[i];
        const int e = Lp[i + 1];
        if (j < e && Li[j] == i + 1) xi -= Lx[j++] * prev;
        for (; j < e; ++j) xi -= Lx[j] * x[Li[j]];
        x[i] = xi;
        prev = xi;
    }
}

void SparseLdl::forwardSolve2(double* x, double* y) const {
    const int n = n_;  // as forwardSolve, on both
    if (n == 0) return;
    const int* Lp = Lp_.data();
    const int* Li = Li_.data();
    const double* Lx = Lx_.data();
    const double* Dinv = Dinv_.data();
    double xi = x[0], yi = y[0];
    for (int i = 0; i + 1 < n; ++i) {
        x[i] = xi * Dinv[i];
        y[i] = yi * Dinv[i];
        double xNext = x[i + 1], yNext = y[i + 1];
        int j = Lp[i];
        const int e = Lp[i + 1];
        if (j < e && !(xi == 0 && yi == 0)) {
            const bool toNext = Li[j] == i + 1;
            if (xi == 0) {
                if (toNext) yNext -= Lx[j++] * yi;
                for (; j < e; ++j) y[Li[j]] -= Lx[j] * yi;
            } else if (yi == 0) {
                if (toNext) xNext -= Lx[j++] * xi;
                for (; j < e; ++j) x[Li[j]] -= Lx[j] * xi;
            } else {
                if (toNext) {
                    const double l = Lx[j++];
                    xNext -= l * xi;
                    yNext -= l * yi;
                }
                for (; j < e; ++j) {
                    const int r = Li[j];
                    const double l = Lx[j];
                    x[r] -= l * xi;
                    y[r] -= l * yi;
                }
            }
        }
        xi = xNext;
        yi = yNext;
    }
    x[n - 1] = xi * Dinv[n - 1];
    y[n - 1] = yi * Dinv[n - 1];
}

void SparseLdl::backwardSolve2(double* x, double* y) const {
    const int n = n_;  // as backwardSolve, on both
    if (n == 0) return;
    const int* Lp = Lp_.data();
    const int* Li = Li_.data();
    const double* Lx = Lx_.data();
    double xPrev = x[n - 1], yPrev = y[n - 1];
    for (int i = n - 2; i >= 0; --i) {
        double xi = x[i], yi = y[i];
        int j = Lp[i];
        const int e = Lp[i + 1];
        if (j < e && Li[j] == i + 1) {
            const double l = Lx[j++];
            xi -= l * xPrev;
            yi -= l * yPrev;
        }
        for (; j < e; ++j) {
            const int r = Li[j];
            const double l = Lx[j];
            xi -= l * x[r];
            yi -= l * y[r];
        }
        x[i] = xi;
        y[i] = yi;
        xPrev = xi;
        yPrev = yi;
    }
}

void SparseLdl::solve(double* x) const {
    forwardSolve(x);
    backwardSolve(x);
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
