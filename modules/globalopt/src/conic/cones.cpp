#include "cones.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace conic {

namespace {

double dot(const double* a, const double* b, int d) {
    double r = 0;
    for (int i = 0; i < d; ++i) r += a[i] * b[i];
    return r;
}

double norm(const double* a, int d) { return std::sqrt(dot(a, a, d)); }

double det(const double* a, int d) {
    const double n1 = norm(a + 1, d - 1);
    return (a[0] - n1) * (a[0] + n1);
}

/// min(alpha, −u_i/du_i over the rows with du_i < 0), a packet of rows at a time: the minimum of
/// the same candidates as a row-by-row loop (the order does not matter: a candidate is never NaN,
/// u being finite).
double orthantStep(const double* u, const double* du, int rows, double alpha) {
    using namespace Eigen::internal;
    using Packet = packet_traits<double>::type;
    constexpr int kWidth = packet_traits<double>::size;
    int i = 0;
    if (rows >= kWidth) {
        Packet acc = pset1<Packet>(alpha);
        const Packet zero = pzero(acc);
        for (; i + kWidth <= rows; i += kWidth) {
            const Packet d = ploadu<Packet>(du + i);
            const Packet q = pdiv(pnegate(ploadu<Packet>(u + i)), d);
            acc = pselect(pcmp_lt(d, zero), pmin(acc, q), acc);
        }
        alpha = predux_min(acc);
    }
    for (; i < rows; ++i)
        if (du[i] < 0) alpha = std::min(alpha, -u[i] / du[i]);
    return alpha;
}

/// Largest α ∈ [0, alphaMax] with u + α·du in the second-order cone, u strictly inside: the
/// smallest positive root of q(α) = det(u + α du) (leaving Q means crossing det = 0 first).
double socStep(const double* u, const double* du, double uDet, int d, double alphaMax) {
    // The first coordinate must stay non-negative (this alone is the cone when d = 1).
    double alpha = alphaMax;
    if (du[0] < 0) alpha = std::min(alpha, -u[0] / du[0]);
    if (d == 1) return alpha;
    const double a = det(du, d);
    const double b = 2 * (u[0] * du[0] - dot(u + 1, du + 1, d - 1));
    const double c = std::max(0.0, uDet);
    if (c == 0) return 0;
    double disc = b * b - 4 * a * c;
    // q(α) = aα² + bα + c > 0 for all α ≥ 0 when a, b ≥ 0, or when a > 0 and there is no real root.
    if ((a >= 0 && b >= 0) || (a > 0 && disc < 0)) return alpha;
    disc = std::max(disc, 0.0);  // a < 0 has a positive root: a negative disc is rounding
    double root;
    if (a == 0) {
        root = -c / b;  // b < 0 here
    } else {
        const double t = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        root = std::numeric_limits<double>::infinity();
        if (t != 0) {
            const double r1 = c / t, r2 = t / a;
            if (r1 > 0) root = r1;
            if (r2 > 0) root = std::min(root, r2);
        } else {
            root = std::sqrt(-c / a);  // b = 0, a < 0
        }
    }
    return std::min(alpha, root);
}

}  // namespace

double lorentzDet(const double* a, int d) { return det(a, d); }

ConeSet::ConeSet(int nonneg, const std::vector<int>& socSizes) : nonneg_(nonneg) {
    rows_ = nonneg;
    socStart_.reserve(socSizes.size());
    socSize_.reserve(socSizes.size());
    for (int d : socSizes) {
        socStart_.push_back(rows_);
        socSize_.push_back(d);
        rows_ += d;
    }
    w_.assign(rows_, 1.0);
    eta_.assign(socSizes.size(), 1.0);
    sDet_.assign(socSizes.size(), 1.0);
    zDet_.assign(socSizes.size(), 1.0);
    lambda_.assign(rows_, 0.0);
}

void ConeSet::setIdentity(double* u) const {
    std::fill(u, u + rows_, 0.0);
    std::fill(u, u + nonneg_, 1.0);
    for (int o : socStart_) u[o] = 1.0;
}

double ConeSet::maxViolation(const double* u) const {
    double v = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < nonneg_; ++i) v = std::max(v, -u[i]);
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const double* a = u + socStart_[k];
        v = std::max(v, norm(a + 1, socSize_[k] - 1) - a[0]);
    }
    return v;
}

void ConeSet::shift(double* u, double alpha) const {
    for (int i = 0; i < nonneg_; ++i) u[i] += alpha;
    for (int o : socStart_) u[o] += alpha;
}

bool ConeSet::interior(const double* u) const {
    for (int i = 0; i < nonneg_; ++i)
        if (!(u[i] > 0)) return false;
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const double* a = u + socStart_[k];
        if (!(a[0] > 0) || !(lorentzDet(a, socSize_[k]) > 0)) return false;
    }
    return true;
}

bool ConeSet::updateScaling(const double* s, const double* z) {
    for (int i = 0; i < nonneg_; ++i) {  // λ = W z is applyW's, at the end
        if (!(s[i] > 0) || !(z[i] > 0)) return false;
        w_[i] = std::sqrt(s[i] / z[i]);
    }
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k], d = socSize_[k];
        const double* sk = s + o;
        const double* zk = z + o;
        const double sdet = lorentzDet(sk, d), zdet = lorentzDet(zk, d);
        if (!(sk[0] > 0) || !(zk[0] > 0) || !(sdet > 0) || !(zdet > 0)) return false;
        sDet_[k] = sdet;  // for stepLength
        zDet_[k] = zdet;
        const double ss = std::sqrt(sdet), zs = std::sqrt(zdet);
        // γ² = (1 + s̄ᵀz̄)/2, w̄ = (s̄ + J z̄)/(2γ); s̄ waits in w̄'s rows, z̄ in λ's (λ comes last).
        double* w = w_.data() + o;
        double* zbar = lambda_.data() + o;
        double sz = 0;
        for (int i = 0; i < d; ++i) {
            w[i] = sk[i] / ss;
            zbar[i] = zk[i] / zs;
            sz += w[i] * zbar[i];
        }
        const double gamma = std::sqrt(0.5 * (1 + sz));
        w[0] = (w[0] + zbar[0]) / (2 * gamma);
        for (int i = 1; i < d; ++i) w[i] = (w[i] - zbar[i]) / (2 * gamma);
        // Re-normalise w̄ to unit Lorentz norm (w̄₀ = √(1 + ‖w̄₁‖²)) against rounding.
        w[0] = std::sqrt(1 + dot(w + 1, w + 1, d - 1));
        eta_[k] = std::sqrt(ss / zs);
    }
    applyW(z, lambda_.data());
    return true;
}

void ConeSet::applyW(const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = w_[i] * v[i];
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k], d = socSize_[k];
        const double* w = w_.data() + o;
        const double* vk = v + o;
        double* ok = out + o;
        const double eta = eta_[k];
        const double w1v1 = dot(w + 1, vk + 1, d - 1);
        const double f = vk[0] + w1v1 / (1 + w[0]);
        ok[0] = eta * (w[0] * vk[0] + w1v1);
        for (int i = 1; i < d; ++i) ok[i] = eta * (vk[i] + f * w[i]);
    }
}

void ConeSet::applyWinv(const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = v[i] / w_[i];
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k], d = socSize_[k];
        const double* w = w_.data() + o;
        const double* vk = v + o;
        double* ok = out + o;
        const double ieta = 1 / eta_[k];
        const double w1v1 = dot(w + 1, vk + 1, d - 1);
        const double f = -vk[0] + w1v1 / (1 + w[0]);
        ok[0] = ieta * (w[0] * vk[0] - w1v1);
        for (int i = 1; i < d; ++i) ok[i] = ieta * (vk[i] + f * w[i]);
    }
}

void ConeSet::applyW2(const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = w_[i] * w_[i] * v[i];
    // W̄² = 2 w̄ w̄ᵀ − J
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k], d = socSize_[k];
        const double* w = w_.data() + o;
        const double* vk = v + o;
        double* ok = out + o;
        const double e2 = eta_[k] * eta_[k];
        const double wv = 2 * dot(w, vk, d);
        ok[0] = e2 * (wv * w[0] - vk[0]);
        for (int i = 1; i < d; ++i) ok[i] = e2 * (wv * w[i] + vk[i]);
    }
}

void ConeSet::socW2Upper(int k, double* out) const {
    const int o = socStart_[k], d = socSize_[k];
    const double* w = w_.data() + o;
    const double e2 = eta_[k] * eta_[k];
    int p = 0;
    for (int a = 0; a < d; ++a)
        for (int b = a; b < d; ++b) {
            double v = 2 * w[a] * w[b];
            if (a == b) v += (a == 0 ? -1.0 : 1.0);
            out[p++] = e2 * v;
        }
}

void ConeSet::product(const double* u, const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = u[i] * v[i];
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k], d = socSize_[k];
        const double* uk = u + o;
        const double* vk = v + o;
        double* ok = out + o;
        const double u0 = uk[0], v0 = vk[0];
        ok[0] = dot(uk, vk, d);
        for (int i = 1; i < d; ++i) ok[i] = u0 * vk[i] + v0 * uk[i];
    }
}

void ConeSet::inverseProduct(const double* u, const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = v[i] / u[i];
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k], d = socSize_[k];
        const double* uk = u + o;
        const double* vk = v + o;
        double* ok = out + o;
        const double rho = lorentzDet(uk, d);
        const double u1v1 = dot(uk + 1, vk + 1, d - 1);
        const double o0 = (uk[0] * vk[0] - u1v1) / rho;
        ok[0] = o0;
        for (int i = 1; i < d; ++i) ok[i] = (vk[i] - o0 * uk[i]) / uk[0];
    }
}

double ConeSet::stepLength(const double* s, const double* ds, const double* z, const double* dz,
                           double alphaMax) const {
    double alpha = orthantStep(z, dz, nonneg_, orthantStep(s, ds, nonneg_, alphaMax));
    for (size_t k = 0; k < socStart_.size(); ++k) {
        const int o = socStart_[k];
        alpha = std::min(alpha, socStep(s + o, ds + o, sDet_[k], socSize_[k], alpha));
        alpha = std::min(alpha, socStep(z + o, dz + o, zDet_[k], socSize_[k], alpha));
    }
    return std::max(0.0, alpha);
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
