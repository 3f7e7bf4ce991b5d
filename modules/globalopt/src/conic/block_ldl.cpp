#include "block_ldl.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace cv {
namespace globalopt {
namespace conic {

void BlockLdl::analyse(int n, const std::vector<int>& colStart, const std::vector<int>& rowIndex, int trailing) {
    CV_Assert(trailing >= 0 && trailing <= n);
    n_ = n;
    s_ = trailing;
    n1_ = n - trailing;
    // The first n₁ columns hold exactly K₁₁ (upper triangle: rows ≤ column), so K₁₁ is a prefix of
    // the pattern and of the values; the last s columns hold K₁₂ (rows < n₁) and K₂₂.
    sparse_.analyse(n1_, colStart.data(), rowIndex.data());

    // The stored rows of W: the rows of K₁₂ closed under elimination-tree parents (a parent comes
    // after its child, so one ascending pass closes the set).
    std::vector<int>& stored = stored_;
    stored.assign(n1_, -1);
    row22_.clear(), col22_.clear(), idx22_.clear();
    for (std::vector<int>* v : {&row22_, &col22_, &idx22_}) v->reserve(s_ * (s_ + 1) / 2);
    for (int j = n1_; j < n; ++j)
        for (int q = colStart[j]; q < colStart[j + 1]; ++q) {
            const int i = rowIndex[q];
            if (i < n1_)
                stored[i] = 0;
            else
                row22_.push_back(i - n1_), col22_.push_back(j - n1_), idx22_.push_back(q);
        }
    const std::vector<int>& parent = sparse_.etree();
    rows_.clear();
    rows_.reserve(n1_);
    for (int i = 0; i < n1_; ++i)
        if (stored[i] >= 0) {
            stored[i] = static_cast<int>(rows_.size());
            rows_.push_back(i);
            if (parent[i] >= 0) stored[parent[i]] = 0;
        }
    // The component (etree root) of each stored row; the components' ranges in rows_ if each is
    // one run (the arrow orders number a term's nodes consecutively).
    {
        std::vector<int>& root = root_;
        root.resize(n1_);
        for (int i = n1_ - 1; i >= 0; --i) root[i] = parent[i] < 0 ? i : root[parent[i]];
        std::vector<char>& done = done_;
        done.assign(n1_, 0);
        compStart_.clear();
        for (size_t k = 0; k < rows_.size(); ++k) {
            const int c = root[rows_[k]];
            if (k > 0 && c == root[rows_[k - 1]]) continue;
            if (done[c]) {  // the component came back: not contiguous
                compStart_.clear();
                break;
            }
            done[c] = 1;
            compStart_.push_back(static_cast<int>(k));
        }
        if (!compStart_.empty()) compStart_.push_back(static_cast<int>(rows_.size()));
    }
    // The dependencies of the rows of W by target row (pull order): L(r, i) ≠ 0 makes r an ancestor
    // of i, so the targets of a stored row's column are stored too; each target's sources ascending,
    // as the column-by-column order visits them.
    const std::vector<int>& Lp = sparse_.colStart();
    const std::vector<int>& Li = sparse_.rowIndex();
    const int R = static_cast<int>(rows_.size());
    pullStart_.assign(R + 1, 0);
    for (int i : rows_)
        for (int q = Lp[i]; q < Lp[i + 1]; ++q) {
            CV_Assert(stored[Li[q]] >= 0);
            pullStart_[stored[Li[q]] + 1]++;
        }
    for (int r = 0; r < R; ++r) pullStart_[r + 1] += pullStart_[r];
    pullRow_.resize(pullStart_[R]);
    pullIdx_.resize(pullStart_[R]);
    {
        std::vector<int>& next = next_;
        next.assign(pullStart_.begin(), pullStart_.end() - 1);
        for (int k = 0; k < R; ++k)
            for (int q = Lp[rows_[k]]; q < Lp[rows_[k] + 1]; ++q) {
                const int at = next[stored[Li[q]]]++;
                pullRow_[at] = k;
                pullIdx_[at] = q;
            }
    }
    // Where each entry of the last s columns goes in the dense K₁₂.
    k12First_ = colStart[n1_];
    k12Pos_.resize(colStart[n] - k12First_);
    for (int j = n1_; j < n; ++j)
        for (int q = colStart[j]; q < colStart[j + 1]; ++q) {
            const int i = rowIndex[q];
            k12Pos_[q - k12First_] = i < n1_ ? stored[i] * s_ + (j - n1_) : -1;
        }
    // Sized only: setCoupling() writes all of K₁₂ (and sizes W or V, whichever the coupling uses),
    // factor() all of W.
    K12_.resize(R, s_);
    dinvRows_.assign(R, 0.0);
    S_.setZero(s_, s_);
    D2inv_.setZero(s_);
    denseScratch_.assign(2 * static_cast<size_t>(s_), 0.0);
    t2_.assign(2 * s_, 0.0);
}

void BlockLdl::setCoupling(const std::vector<double>& Kx) {
    // Nearly every stored row of K₁₂ is full in the arrow shapes (a term's rows touch all the shared
    // unknowns), so the dense rows cost no more than the sparse entries, and W's rows start as a copy.
    K12_.setZero();
    double* K12 = K12_.data();
    const double* v = Kx.data() + k12First_;
    for (size_t q = 0; q < k12Pos_.size(); ++q)
        if (k12Pos_[q] >= 0) K12[k12Pos_[q]] = v[q];
    lowRank_ = findLowRank();
    if (lowRank_) {
        V_.resize(M_.rows(), rank_);
        u_.assign(2 * static_cast<size_t>(rank_), 0.0);
    } else {
        W_.resize(K12_.rows(), s_);
    }
}

bool BlockLdl::findLowRank() {
    const int R = static_cast<int>(rows_.size()), s = s_;
    if (compStart_.empty() || s < 4) return false;
    const int numComp = static_cast<int>(compStart_.size()) - 1;
    // A row within 1e-13 (relative, in ∞-norm) of a multiple f of a basis row j is that multiple;
    // else it joins the basis (f = 1), unless the basis is full (−1).
    const int maxRank = s / 2;  // more gains too little
    std::vector<double>& basis = basis_;
    basis.assign(static_cast<size_t>(maxRank) * s, 0.0);
    std::vector<double>& coef = coef_;
    coef.assign(static_cast<size_t>(R) * maxRank, 0.0);
    // The multiple is taken at the basis row's largest entry (its index kept with it), then checked
    // on every entry.
    std::vector<int>& pivot = pivot_;
    pivot.assign(maxRank, 0);
    auto place = [&](const double* k, double kmax, double* Bc, int& rc, int limit, double& f) {
        const double tol = 1e-13 * kmax;
        for (int j = 0; j < rc; ++j) {
            const double* b = Bc + static_cast<size_t>(j) * s;
            f = k[pivot[j]] / b[pivot[j]];
            int i = 0;
            while (i < s && std::abs(k[i] - f * b[i]) <= tol) ++i;
            if (i == s) return j;
        }
        if (rc == limit) return -1;
        std::copy(k, k + s, Bc + static_cast<size_t>(rc) * s);
        int piv = 0;
        for (int i = 1; i < s; ++i)
            if (std::abs(k[i]) > std::abs(k[piv])) piv = i;
        pivot[rc] = piv;
        f = 1;
        return rc++;
    };
    // Blocks: consecutive components merged while their rows stay within `rank` basis rows, the
    // largest number a single component needed so far (a term's rows that see only the shared
    // unknowns — a denominator's bounds — are components of their own); the recurrence of V stays
    // inside a component, so inside a block. A block with fewer basis rows pads with zero rows.
    int rank = 0;
    std::vector<double>& bases = bases_;
    bases.clear();
    std::vector<int>& blockRank = blockRank_;
    blockRank.clear();
    blockStart_.assign(1, 0);
    int rb = 0;  // basis rows of the open block
    auto closeBlock = [&]() {
        bases.insert(bases.end(), basis.begin(), basis.begin() + static_cast<size_t>(rb) * s);
        blockRank.push_back(rb);
    };
    for (int c = 0; c < numComp; ++c) {
        for (int attempt = 0; attempt < 2; ++attempt) {
            // A failed attempt only appended basis rows beyond rb: dropping them restores the block.
            const int limit = attempt == 0 ? std::max(rank, 1) : maxRank;
            int rt = rb;
            bool fits = true;
            for (int q = compStart_[c]; q < compStart_[c + 1] && fits; ++q) {
                const double* k = K12_.data() + static_cast<size_t>(q) * s;
                double* cq = coef.data() + static_cast<size_t>(q) * maxRank;
                std::fill(cq, cq + maxRank, 0.0);
                double kmax = 0;
                for (int i = 0; i < s; ++i) kmax = std::max(kmax, std::abs(k[i]));
                double f = 0;
                // −2: an ancestor's row (no entries of its own)
                const int j = kmax == 0 ? -2 : place(k, kmax, basis.data(), rt, limit, f);
                if (j == -1) fits = false;
                else if (j >= 0) cq[j] = f;
            }
            if (fits) {
                rb = rt;
                rank = std::max(rank, rb);
                break;
            }
            if (attempt == 1) return false;  // more than maxRank alone
            // close the block (unless empty), retry this component in a new one
            if (compStart_[c] > blockStart_.back()) {
                closeBlock();
                blockStart_.push_back(compStart_[c]);
            }
            rb = 0;
        }
    }
    closeBlock();
    if (rank == 0) return false;
    blockStart_.push_back(R);
    const int numBlocks = static_cast<int>(blockStart_.size()) - 1;
    // Multiply-adds of one factorisation and four solves, full W against low rank (pulls: the
    // recurrence of the rows).
    const double pulls = pullStart_[R], rows = R, blocks = numBlocks, r = rank;
    const double full = s * (rows + pulls) + rows * s * (s + 1) / 2 + 4 * 2 * rows * s;
    const double low = r * (rows + pulls) + rows * r * (r + 1) / 2 +
                       blocks * (r * r * s + r * s * (s + 1) / 2) + 4 * 2 * (rows * r + blocks * r * s);
    if (!(low < 0.8 * full)) return false;
    rank_ = rank;
    M_.resize(R, rank);
    for (int q = 0; q < R; ++q)
        for (int j = 0; j < rank; ++j) M_(q, j) = coef[static_cast<size_t>(q) * maxRank + j];
    B_.setZero(static_cast<Eigen::Index>(numBlocks) * rank, s);
    const double* from = bases.data();
    for (int b = 0; b < numBlocks; ++b) {
        std::copy(from, from + static_cast<size_t>(blockRank[b]) * s,
                  B_.data() + static_cast<size_t>(b) * rank * s);
        from += static_cast<size_t>(blockRank[b]) * s;
    }
    return true;
}

int BlockLdl::nonzerosL() const {
    const int coupling =
        lowRank_ ? static_cast<int>(V_.size() + B_.size()) : static_cast<int>(rows_.size()) * s_;
    return sparse_.nonzerosL() + coupling + s_ * (s_ - 1) / 2;
}

template <int N>
[[gnu::always_inline]] inline void BlockLdl::recurrenceRow(int q, const double* start, const double* rows,
                                                           int width, double* out) const {
    // out is a local array (in registers for a fixed N): a row read back right after its stores
    // would wait on their forwarding
    const int w = N > 0 ? N : width;
    const std::vector<double>& Lx = sparse_.values();
    for (int j = 0; j < w; ++j) out[j] = start[j];
    for (int t = pullStart_[q]; t < pullStart_[q + 1]; ++t) {
        const double* rk = rows + static_cast<size_t>(pullRow_[t]) * w;
        const double lq = Lx[pullIdx_[t]];
        for (int j = 0; j < w; ++j) out[j] -= lq * rk[j];
    }
}

template <int S>
void BlockLdl::rowsAndSchur() {
    // Row r of W = K₁₂(r, :) − Σ_k L(r, k)·W(k, :), the k ascending: the same operations, in the same
    // order, as pushing each finished row into the rows below it. Lower part of S −= Wᵀ D₁⁻¹ W
    // (S column-major), four rows of W at a time: each entry of S is loaded and stored once per four
    // rank-one terms (the same sums as one row at a time).
    constexpr int kRows = 4;
    const int s = S > 0 ? S : s_;
    const std::vector<double>& Dinv = sparse_.inverseDiagonal();
    double* W = W_.data();
    double* Sd = S_.data();
    const int R = static_cast<int>(rows_.size());
    const double* K12 = K12_.data();
    auto buildRow = [&](int r) {
        double wr[S > 0 ? S : 64];  // s ≤ 64 (KktSystem::setup)
        recurrenceRow<S>(r, K12 + static_cast<size_t>(r) * s, W, s, wr);
        std::copy(wr, wr + s, W + static_cast<size_t>(r) * s);
        dinvRows_[r] = Dinv[rows_[r]];
    };
    int k = 0;
    for (; k + kRows <= R; k += kRows) {
        for (int r = k; r < k + kRows; ++r) buildRow(r);
        const double* w = W + static_cast<size_t>(k) * s;
        const double* d = dinvRows_.data() + k;
        for (int b = 0; b < s; ++b) {
            const double w0 = d[0] * w[b], w1 = d[1] * w[s + b], w2 = d[2] * w[2 * s + b],
                         w3 = d[3] * w[3 * s + b];
            for (int a = b; a < s; ++a) {
                double v = Sd[a + b * s];
                v -= w[a] * w0;
                v -= w[s + a] * w1;
                v -= w[2 * s + a] * w2;
                v -= w[3 * s + a] * w3;
                Sd[a + b * s] = v;
            }
        }
    }
    for (; k < R; ++k) {
        buildRow(k);
        const double* w = W + static_cast<size_t>(k) * s;
        for (int b = 0; b < s; ++b) {
            const double wb = dinvRows_[k] * w[b];
            for (int a = b; a < s; ++a) Sd[a + b * s] -= w[a] * wb;
        }
    }
}

template <int S, int R>
void BlockLdl::lowRankRowsAndSchur() {
    // Per block: its rows of V = M − Σ_k L(r, k)·V(k, :) (the recurrence of rowsAndSchur, r wide),
    // C = VᵀD₁⁻¹V over them (r×r), then S −= BᵀC B with the block's basis B (r×s).
    const int s = S > 0 ? S : s_;
    const int r = R > 0 ? R : rank_;
    const std::vector<double>& Dinv = sparse_.inverseDiagonal();
    double* V = V_.data();
    const double* M = M_.data();
    double* Sd = S_.data();
    constexpr int kMax = 32;  // r ≤ s/2 (findLowRank) and s ≤ 64 (KktSystem::setup)
    double Cm[(R > 0 ? R : kMax) * (R > 0 ? R : kMax)];
    double T[(R > 0 ? R : kMax) * (S > 0 ? S : 64)];
    CV_DbgAssert(r <= (R > 0 ? R : kMax));
    const int numBlocks = static_cast<int>(blockStart_.size()) - 1;
    for (int c = 0; c < numBlocks; ++c) {
        std::fill(Cm, Cm + r * r, 0.0);
        for (int q = blockStart_[c]; q < blockStart_[c + 1]; ++q) {
            double vq[R > 0 ? R : kMax];
            recurrenceRow<R>(q, M + static_cast<size_t>(q) * r, V, r, vq);
            std::copy(vq, vq + r, V + static_cast<size_t>(q) * r);
            const double d = Dinv[rows_[q]];
            dinvRows_[q] = d;
            for (int a = 0; a < r; ++a) {
                const double da = d * vq[a];
                for (int b = 0; b <= a; ++b) Cm[a * r + b] += da * vq[b];
            }
        }
        for (int a = 0; a < r; ++a)
            for (int b = a + 1; b < r; ++b) Cm[a * r + b] = Cm[b * r + a];
        // T = C B, then the lower part of S −= Bᵀ T
        const double* Bc = B_.data() + static_cast<size_t>(c) * r * s;
        for (int a = 0; a < r; ++a)
            for (int i = 0; i < s; ++i) {
                double t = 0;
                for (int b = 0; b < r; ++b) t += Cm[a * r + b] * Bc[b * s + i];
                T[a * s + i] = t;
            }
        for (int b = 0; b < s; ++b)
            for (int a = b; a < s; ++a) {
                double v = Sd[a + b * s];
                for (int j = 0; j < r; ++j) v -= Bc[j * s + a] * T[j * s + b];
                Sd[a + b * s] = v;
            }
    }
}

template <int S, int C, class Body>
[[gnu::always_inline]] inline void BlockLdl::withShared(double* const* v, Body&& body) const {
    // x₂ of each of the C vectors is worked on in a local copy (t2_ for a runtime size): through v
    // it would alias x₁, and the compiler would reload and store it for every row of the coupling.
    const int s = S > 0 ? S : s_;
    double local[C][S > 0 ? S : 1];
    double* x2[C];
    for (int c = 0; c < C; ++c) {
        x2[c] = S > 0 ? local[c] : t2_.data() + c * s;
        std::copy(v[c] + n1_, v[c] + n1_ + s, x2[c]);
    }
    body(static_cast<double* const*>(x2));
    for (int c = 0; c < C; ++c) std::copy(x2[c], x2[c] + s, v[c] + n1_);
}

template <int S, int C>
void BlockLdl::solveSchur(double* const* x2) const {
    // x₂ ← L₂₂⁻ᵀD₂⁻¹L₂₂⁻¹x₂ for each of the C vectors, with explicit fma (one vector and two get the
    // same roundings)
    const int s = S > 0 ? S : s_;
    for (int k = 0; k < s; ++k)
        for (int j = 0; j < k; ++j)
            for (int c = 0; c < C; ++c) x2[c][k] = std::fma(-S_(k, j), x2[c][j], x2[c][k]);
    for (int k = 0; k < s; ++k)
        for (int c = 0; c < C; ++c) x2[c][k] *= D2inv_[k];
    for (int k = s - 1; k >= 0; --k)
        for (int j = k + 1; j < s; ++j)
            for (int c = 0; c < C; ++c) x2[c][k] = std::fma(-S_(j, k), x2[c][j], x2[c][k]);
}

template <int S, int R, int C>
void BlockLdl::lowRankSolveCoupling(double* const* v) const {
    // solveCoupling with W = V B per block: x₂ −= Bᵀ(Vᵀx₁) and x₁ −= D₁⁻¹V(B x₂). Every multiply-add
    // is an explicit fma, so that one vector and two get the same roundings whatever the compiler
    // vectorises (solve2's promise).
    const int s = S > 0 ? S : s_;
    const int r = R > 0 ? R : rank_;
    double uLocal[C][R > 0 ? R : 1];
    double* u[C];
    for (int c = 0; c < C; ++c) u[c] = R > 0 ? uLocal[c] : u_.data() + c * r;
    const double* V = V_.data();
    const int numBlocks = static_cast<int>(blockStart_.size()) - 1;
    withShared<S, C>(v, [&](double* const* x2) {
        for (int g = 0; g < numBlocks; ++g) {
            for (int c = 0; c < C; ++c)
                for (int j = 0; j < r; ++j) u[c][j] = 0;
            for (int q = blockStart_[g]; q < blockStart_[g + 1]; ++q) {
                const double* vq = V + static_cast<size_t>(q) * r;
                for (int c = 0; c < C; ++c) {
                    const double xq = v[c][rows_[q]];
                    for (int j = 0; j < r; ++j) u[c][j] = std::fma(vq[j], xq, u[c][j]);
                }
            }
            const double* Bg = B_.data() + static_cast<size_t>(g) * r * s;
            for (int j = 0; j < r; ++j)
                for (int i = 0; i < s; ++i)
                    for (int c = 0; c < C; ++c) x2[c][i] = std::fma(-Bg[j * s + i], u[c][j], x2[c][i]);
        }
        solveSchur<S, C>(x2);
        for (int g = 0; g < numBlocks; ++g) {
            const double* Bg = B_.data() + static_cast<size_t>(g) * r * s;
            for (int j = 0; j < r; ++j)
                for (int c = 0; c < C; ++c) {
                    double t = 0;
                    for (int i = 0; i < s; ++i) t = std::fma(Bg[j * s + i], x2[c][i], t);
                    u[c][j] = t;
                }
            for (int q = blockStart_[g]; q < blockStart_[g + 1]; ++q) {
                const double* vq = V + static_cast<size_t>(q) * r;
                for (int c = 0; c < C; ++c) {
                    double t = 0;
                    for (int j = 0; j < r; ++j) t = std::fma(vq[j], u[c][j], t);
                    v[c][rows_[q]] = std::fma(-dinvRows_[q], t, v[c][rows_[q]]);
                }
            }
        }
    });
}

template <int S, int C>
void BlockLdl::solveCoupling(double* const* v) const {
    // Each of the C vectors x (exactly the operations of one): x = (D₁⁻¹L₁₁⁻¹b₁, b₂) on entry;
    // x₂ ← L₂₂⁻ᵀD₂⁻¹L₂₂⁻¹(x₂ − Wᵀx₁), then x₁ −= D₁⁻¹W x₂ (the caller's backward solve finishes x₁),
    // one pass over W each way for all of them (x₂ in withShared's local copy).
    const int s = S > 0 ? S : s_;
    const double* W = W_.data();
    withShared<S, C>(v, [&](double* const* x2) {
        for (size_t k = 0; k < rows_.size(); ++k) {
            const double* wk = W + k * s;
            double xk[C];
            for (int c = 0; c < C; ++c) xk[c] = v[c][rows_[k]];
            for (int i = 0; i < s; ++i)
                for (int c = 0; c < C; ++c) x2[c][i] -= wk[i] * xk[c];
        }
        solveSchur<S, C>(x2);
        for (size_t k = 0; k < rows_.size(); ++k) {
            const double* wk = W + k * s;
            double t[C] = {};
            for (int i = 0; i < s; ++i)
                for (int c = 0; c < C; ++c) t[c] += wk[i] * x2[c][i];
            for (int c = 0; c < C; ++c) v[c][rows_[k]] -= dinvRows_[k] * t[c];
        }
    });
}

template <int C>
void BlockLdl::solveCouplingAnySize(double* const* v) const {
    if (lowRank_) {
        if (s_ == 11 && rank_ == 3)
            lowRankSolveCoupling<11, 3, C>(v);
        else
            lowRankSolveCoupling<0, 0, C>(v);
        return;
    }
    switch (s_) {  // fixed-size rows for the shapes that matter, as in rowsAndSchurAnySize()
    case 3: solveCoupling<3, C>(v); break;
    case 8: solveCoupling<8, C>(v); break;
    case 11: solveCoupling<11, C>(v); break;
    case 15: solveCoupling<15, C>(v); break;
    default: solveCoupling<0, C>(v); break;
    }
}

void BlockLdl::rowsAndSchurAnySize() {
    if (lowRank_) {
        if (s_ == 11 && rank_ == 3)
            lowRankRowsAndSchur<11, 3>();
        else
            lowRankRowsAndSchur<0, 0>();
        return;
    }
    switch (s_) {  // fixed-size rows for the shapes that matter (3: triangulation, 11: resection, 15: pose)
    case 3: rowsAndSchur<3>(); break;
    case 8: rowsAndSchur<8>(); break;
    case 11: rowsAndSchur<11>(); break;
    case 15: rowsAndSchur<15>(); break;
    default: rowsAndSchur<0>(); break;
    }
}

int BlockLdl::factor(const std::vector<double>& Kx, const std::vector<int>& sign, double eps, double delta) {
    int replaced = sparse_.factor(Kx.data(), sign.data(), eps, delta);
    if (s_ == 0) return replaced;

    // S = K₂₂ − Wᵀ D₁⁻¹ W (lower part; K₂₂ comes as its upper triangle), W ← L₁₁⁻¹ K₁₂ on the way
    S_.setZero();
    for (size_t q = 0; q < idx22_.size(); ++q) S_(col22_[q], row22_[q]) = Kx[idx22_[q]];
    rowsAndSchurAnySize();
    const int s = s_;

    // dense LDLᵀ of S in place: strictly lower part holds L₂₂, D₂⁻¹ separately. Row k of L·D first
    // (t_j = L(k, j)·d_j), so that no division is left in the loops.
    double* d2 = denseScratch_.data();
    double* t = d2 + s;
    for (int k = 0; k < s; ++k) {
        double dk = S_(k, k);
        for (int j = 0; j < k; ++j) {
            t[j] = S_(k, j) * d2[j];
            dk -= S_(k, j) * t[j];
        }
        const int sg = sign[n1_ + k];
        if (!(dk * sg > eps)) {
            dk = sg * delta;
            ++replaced;
        }
        d2[k] = dk;
        D2inv_[k] = 1 / dk;
        for (int r = k + 1; r < s; ++r) {
            double v = S_(r, k);
            for (int j = 0; j < k; ++j) v -= S_(r, j) * t[j];
            S_(r, k) = v * D2inv_[k];
        }
    }
    return replaced;
}

void BlockLdl::saveFactor() {
    // factor() overwrites all of W, D₁⁻¹ at its rows, S and D₂⁻¹: the exchanged storage needs no
    // clearing.
    sparse_.saveFactor();
    if (savedW_.rows() != W_.rows() || savedW_.cols() != W_.cols() || savedS_.rows() != S_.rows() ||
        savedV_.rows() != V_.rows() || savedV_.cols() != V_.cols()) {
        savedW_ = W_;
        savedV_ = V_;
        savedDinvRows_ = dinvRows_;
        savedS_ = S_;
        savedD2inv_ = D2inv_;
        return;
    }
    W_.swap(savedW_);
    V_.swap(savedV_);
    dinvRows_.swap(savedDinvRows_);
    S_.swap(savedS_);
    D2inv_.swap(savedD2inv_);
}

void BlockLdl::restoreFactor() {
    sparse_.restoreFactor();
    W_.swap(savedW_);
    V_.swap(savedV_);
    dinvRows_.swap(savedDinvRows_);
    S_.swap(savedS_);
    D2inv_.swap(savedD2inv_);
}

void BlockLdl::solve(double* x) const {
    if (s_ == 0) {
        sparse_.solve(x);
        return;
    }
    sparse_.forwardSolve(x);  // x₁ = D₁⁻¹L₁₁⁻¹b₁
    double* v[1] = {x};
    solveCouplingAnySize<1>(v);
    sparse_.backwardSolve(x);
}

void BlockLdl::solve2(double* x, double* y) const {
    sparse_.forwardSolve2(x, y);
    if (s_ == 0) {
        sparse_.backwardSolve2(x, y);
        return;
    }
    double* v[2] = {x, y};
    solveCouplingAnySize<2>(v);
    sparse_.backwardSolve2(x, y);
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
