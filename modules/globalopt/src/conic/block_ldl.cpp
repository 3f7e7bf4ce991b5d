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
    std::vector<int> stored(n1_, -1);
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
        std::vector<int> next(pullStart_.begin(), pullStart_.end() - 1);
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
    // Sized only: setCoupling() writes all of K₁₂, factor() all of W.
    W_.resize(R, s_);
    K12_.resize(R, s_);
    dinvRows_.assign(R, 0.0);
    S_.setZero(s_, s_);
    D2inv_.setZero(s_);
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
}

int BlockLdl::nonzerosL() const {
    return sparse_.nonzerosL() + static_cast<int>(rows_.size()) * s_ + s_ * (s_ - 1) / 2;
}

template <int S>
void BlockLdl::rowsAndSchur() {
    // Row r of W = K₁₂(r, :) − Σ_k L(r, k)·W(k, :), the k ascending: the same operations, in the same
    // order, as pushing each finished row into the rows below it. Lower part of S −= Wᵀ D₁⁻¹ W
    // (S column-major), four rows of W at a time: each entry of S is loaded and stored once per four
    // rank-one terms (the same sums as one row at a time).
    constexpr int kRows = 4;
    const int s = S > 0 ? S : s_;
    const std::vector<double>& Lx = sparse_.values();
    const std::vector<double>& Dinv = sparse_.inverseDiagonal();
    double* W = W_.data();
    double* Sd = S_.data();
    const int R = static_cast<int>(rows_.size());
    const double* K12 = K12_.data();
    auto buildRow = [&](int r) {
        double* wr = W + static_cast<size_t>(r) * s;
        const double* kr = K12 + static_cast<size_t>(r) * s;
        for (int c = 0; c < s; ++c) wr[c] = kr[c];
        for (int q = pullStart_[r]; q < pullStart_[r + 1]; ++q) {
            const double* wk = W + static_cast<size_t>(pullRow_[q]) * s;
            const double lq = Lx[pullIdx_[q]];
            for (int c = 0; c < s; ++c) wr[c] -= lq * wk[c];
        }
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

template <int S, int C>
void BlockLdl::solveCoupling(double* const* v) const {
    // Each of the C vectors x (exactly the operations of one): x = (D₁⁻¹L₁₁⁻¹b₁, b₂) on entry;
    // x₂ ← L₂₂⁻ᵀD₂⁻¹L₂₂⁻¹(x₂ − Wᵀx₁), then x₁ −= D₁⁻¹W x₂ (the caller's backward solve finishes x₁),
    // one pass over W each way for all of them. x₂ is worked on in a local copy: through x it would
    // alias x₁, and the compiler would reload and store it for every row of W.
    const int s = S > 0 ? S : s_;
    double local[C][S > 0 ? S : 1];
    double* x2[C];
    for (int c = 0; c < C; ++c) {
        x2[c] = S > 0 ? local[c] : t2_.data() + c * s;
        std::copy(v[c] + n1_, v[c] + n1_ + s, x2[c]);
    }
    const double* W = W_.data();
    for (size_t k = 0; k < rows_.size(); ++k) {
        const double* wk = W + k * s;
        double xk[C];
        for (int c = 0; c < C; ++c) xk[c] = v[c][rows_[k]];
        for (int i = 0; i < s; ++i)
            for (int c = 0; c < C; ++c) x2[c][i] -= wk[i] * xk[c];
    }
    for (int k = 0; k < s; ++k)
        for (int j = 0; j < k; ++j)
            for (int c = 0; c < C; ++c) x2[c][k] -= S_(k, j) * x2[c][j];
    for (int k = 0; k < s; ++k)
        for (int c = 0; c < C; ++c) x2[c][k] *= D2inv_[k];
    for (int k = s - 1; k >= 0; --k)
        for (int r = k + 1; r < s; ++r)
            for (int c = 0; c < C; ++c) x2[c][k] -= S_(r, k) * x2[c][r];
    for (size_t k = 0; k < rows_.size(); ++k) {
        const double* wk = W + k * s;
        double t[C] = {};
        for (int i = 0; i < s; ++i)
            for (int c = 0; c < C; ++c) t[c] += wk[i] * x2[c][i];
        for (int c = 0; c < C; ++c) v[c][rows_[k]] -= dinvRows_[k] * t[c];
    }
    for (int c = 0; c < C; ++c) std::copy(x2[c], x2[c] + s, v[c] + n1_);
}

template <int C>
void BlockLdl::solveCouplingAnySize(double* const* v) const {
    switch (s_) {  // fixed-size rows for the shapes that matter, as in factor()
    case 3: solveCoupling<3, C>(v); break;
    case 8: solveCoupling<8, C>(v); break;
    case 11: solveCoupling<11, C>(v); break;
    case 15: solveCoupling<15, C>(v); break;
    default: solveCoupling<0, C>(v); break;
    }
}

int BlockLdl::factor(const std::vector<double>& Kx, const std::vector<int>& sign, double eps, double delta) {
    int replaced = sparse_.factor(Kx.data(), sign.data(), eps, delta);
    if (s_ == 0) return replaced;

    // S = K₂₂ − Wᵀ D₁⁻¹ W (lower part; K₂₂ comes as its upper triangle), W ← L₁₁⁻¹ K₁₂ on the way
    S_.setZero();
    for (size_t q = 0; q < idx22_.size(); ++q) S_(col22_[q], row22_[q]) = Kx[idx22_[q]];
    const int s = s_;
    switch (s) {  // fixed-size rows for the shapes that matter (3: triangulation, 11: resection, 15: pose)
    case 3: rowsAndSchur<3>(); break;
    case 8: rowsAndSchur<8>(); break;
    case 11: rowsAndSchur<11>(); break;
    case 15: rowsAndSchur<15>(); break;
    default: rowsAndSchur<0>(); break;
    }

    // dense LDLᵀ of S in place: strictly lower part holds L₂₂, D₂⁻¹ separately
    for (int k = 0; k < s; ++k) {
        double dk = S_(k, k);
        for (int j = 0; j < k; ++j) dk -= S_(k, j) * S_(k, j) / D2inv_[j];
        const int sg = sign[n1_ + k];
        if (!(dk * sg > eps)) {
            dk = sg * delta;
            ++replaced;
        }
        D2inv_[k] = 1 / dk;
        for (int r = k + 1; r < s; ++r) {
            double v = S_(r, k);
            for (int j = 0; j < k; ++j) v -= S_(r, j) * S_(k, j) / D2inv_[j];
            S_(r, k) = v;  // = L(r,k)·d_k for now
        }
        for (int r = k + 1; r < s; ++r) S_(r, k) *= D2inv_[k];
    }
    return replaced;
}

void BlockLdl::saveFactor() {
    // factor() overwrites all of W, D₁⁻¹ at its rows, S and D₂⁻¹: the exchanged storage needs no
    // clearing.
    sparse_.saveFactor();
    if (savedW_.rows() != W_.rows() || savedW_.cols() != W_.cols() || savedS_.rows() != S_.rows()) {
        savedW_ = W_;
        savedDinvRows_ = dinvRows_;
        savedS_ = S_;
        savedD2inv_ = D2inv_;
        return;
    }
    W_.swap(savedW_);
    dinvRows_.swap(savedDinvRows_);
    S_.swap(savedS_);
    D2inv_.swap(savedD2inv_);
}

void BlockLdl::restoreFactor() {
    sparse_.restoreFactor();
    W_.swap(savedW_);
    dinvRows_.swap(savedDinvRows_);
    S_.swap(savedS_);
    D2inv_.swap(savedD2inv_);
}

void BlockLdl::solve(double* x) const {
    if (s_ == 0) {
        sparse_.solve(x);
        return;
    }
    sparse_.forwardSolve(x);
    sparse_.diagonalSolve(x);  // x₁ = D₁⁻¹L₁₁⁻¹b₁
    double* v[1] = {x};
    solveCouplingAnySize<1>(v);
    sparse_.backwardSolve(x);
}

void BlockLdl::solve2(double* x, double* y) const {
    sparse_.forwardSolve2(x, y);
    sparse_.diagonalSolve2(x, y);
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
