#include "cones.hpp"

#include "cone_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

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
    return socStepRoot(alpha, a, b, std::max(0.0, uDet));
}

/// out ← W v on one SOC block, W = η·W̄ with w̄ at w (out may not alias v).
void socW(const double* w, double eta, const double* v, double* out, int d) {
    const double w1v1 = dot(w + 1, v + 1, d - 1);
    const double f = v[0] + w1v1 / (1 + w[0]);
    out[0] = eta * (w[0] * v[0] + w1v1);
    for (int i = 1; i < d; ++i) out[i] = eta * (v[i] + f * w[i]);
}

/// out ← W⁻¹ v and W² v on one SOC block, as socW.
void socWinv(const double* w, double eta, const double* v, double* out, int d) {
    const double ieta = 1 / eta;
    const double w1v1 = dot(w + 1, v + 1, d - 1);
    const double f = -v[0] + w1v1 / (1 + w[0]);
    out[0] = ieta * (w[0] * v[0] - w1v1);
    for (int i = 1; i < d; ++i) out[i] = ieta * (v[i] + f * w[i]);
}

void socW2(const double* w, double eta, const double* v, double* out, int d) {
    // W̄² = 2 w̄ w̄ᵀ − J
    const double e2 = eta * eta;
    const double wv = 2 * dot(w, v, d);
    out[0] = e2 * (wv * w[0] - v[0]);
    for (int i = 1; i < d; ++i) out[i] = e2 * (wv * w[i] + v[i]);
}

/// out ← u ∘ v and u \ v on one SOC block.
void socProduct(const double* u, const double* v, double* out, int d) {
    const double u0 = u[0], v0 = v[0];
    out[0] = dot(u, v, d);
    for (int i = 1; i < d; ++i) out[i] = u0 * v[i] + v0 * u[i];
}

void socInverseProduct(const double* u, const double* v, double* out, int d) {
    const double rho = det(u, d);
    const double u1v1 = dot(u + 1, v + 1, d - 1);
    const double o0 = (u[0] * v[0] - u1v1) / rho;
    out[0] = o0;
    for (int i = 1; i < d; ++i) out[i] = (v[i] - o0 * u[i]) / u[0];
}

}  // namespace

double lorentzDet(const double* a, int d) { return det(a, d); }

ConeSet::ConeSet(int nonneg, const std::vector<int>& socSizes) : nonneg_(nonneg) {
    rows_ = nonneg;
    socStart_.reserve(socSizes.size());
    socSize_.reserve(socSizes.size());
    int entries = 0;
    for (int d : socSizes) {
        socStart_.push_back(rows_);
        socSize_.push_back(d);
        socEntry_.push_back(entries);
        rows_ += d;
        entries += d * (d + 1) / 2;
    }
    socOrder_.resize(socSizes.size());
    for (size_t k = 0; k < socSizes.size(); ++k) socOrder_[k] = static_cast<int>(k);
    std::sort(socOrder_.begin(), socOrder_.end(), [&](int a, int b) {
        return socSizes[a] != socSizes[b] ? socSizes[a] < socSizes[b] : a < b;
    });
    for (int i = 0; i < static_cast<int>(socOrder_.size()); ++i) {
        const int d = socSizes[socOrder_[i]];
        if (socGroups_.empty() || socGroups_.back().size != d) socGroups_.push_back({d, i, i});
        ++socGroups_.back().end;
    }
    w_.assign(rows_, 1.0);
    eta_.assign(socSizes.size(), 1.0);
    sDet_.assign(socSizes.size(), 1.0);
    zDet_.assign(socSizes.size(), 1.0);
    lambda_.assign(rows_, 0.0);
}

namespace {
/// f(args…), and true if f returns nothing.
template <class F, class... A>
bool callOk(F& f, A&&... args) {
    if constexpr (std::is_void_v<std::invoke_result_t<F&, A...>>) {
        f(std::forward<A>(args)...);
        return true;
    } else {
        return f(std::forward<A>(args)...);
    }
}
}  // namespace

template <class Fixed, class Generic>
bool ConeSet::allGroups(Fixed&& fixed, Generic&& generic) const {
    for (const SocGroup& g : socGroups_) {
        const SocList list{socOrder_.data() + g.begin, g.end - g.begin, socStart_.data()};
        bool ok = true;
        if (g.size == 3) {
            ok = callOk(fixed, std::integral_constant<int, 3>(), list);
        } else if (g.size == 4) {
            ok = callOk(fixed, std::integral_constant<int, 4>(), list);
        } else {
            for (int i = g.begin; ok && i < g.end; ++i) ok = callOk(generic, socOrder_[i]);
        }
        if (!ok) return false;
    }
    return true;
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
    return allGroups(
        [&](auto D, const SocList& c) { return socInteriorRun<decltype(D)::value>(c, u); },
        [&](int k) {
            const double* a = u + socStart_[k];
            return a[0] > 0 && lorentzDet(a, socSize_[k]) > 0;
        });
}

bool ConeSet::updateScaling(const double* s, const double* z) {
    for (int i = 0; i < nonneg_; ++i) {
        if (!(s[i] > 0) || !(z[i] > 0)) return false;
        w_[i] = std::sqrt(s[i] / z[i]);
        lambda_[i] = w_[i] * z[i];  // λ = W z
    }
    auto fixed = [&](auto D, const SocList& c) {
        return socScalingRun<decltype(D)::value>(c, s, z, w_.data(), eta_.data(), sDet_.data(),
                                                 zDet_.data(), lambda_.data());
    };
    auto generic = [&](int k) {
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
        socW(w, eta_[k], zk, zbar, d);
        return true;
    };
    return allGroups(fixed, generic);
}

void ConeSet::applyW(const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = w_[i] * v[i];
    allGroups(
        [&](auto D, const SocList& c) { socWRun<decltype(D)::value>(c, w_.data(), eta_.data(), v, out); },
        [&](int k) {
            const int o = socStart_[k];
            socW(w_.data() + o, eta_[k], v + o, out + o, socSize_[k]);
        });
}

void ConeSet::applyWinv(const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = v[i] / w_[i];
    allGroups(
        [&](auto D, const SocList& c) { socWinvRun<decltype(D)::value>(c, w_.data(), eta_.data(), v, out); },
        [&](int k) {
            const int o = socStart_[k];
            socWinv(w_.data() + o, eta_[k], v + o, out + o, socSize_[k]);
        });
}

void ConeSet::applyW2(const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = w_[i] * w_[i] * v[i];
    allGroups(
        [&](auto D, const SocList& c) { socW2Run<decltype(D)::value>(c, w_.data(), eta_.data(), v, out); },
        [&](int k) {
            const int o = socStart_[k];
            socW2(w_.data() + o, eta_[k], v + o, out + o, socSize_[k]);
        });
}

void ConeSet::socKktBlocks(double delta, const int* pos, double* kx) const {
    allGroups(
        [&](auto D, const SocList& c) {
            socKktBlockRun<decltype(D)::value>(c, D, w_.data(), eta_.data(), socEntry_.data(), delta,
                                               pos, kx);
        },
        [&](int k) {
            const SocList one{&k, 1, socStart_.data()};
            socKktBlockRun<0>(one, socSize_[k], w_.data(), eta_.data(), socEntry_.data(), delta, pos,
                              kx);
        });
}

void ConeSet::product(const double* u, const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = u[i] * v[i];
    allGroups(
        [&](auto D, const SocList& c) { socProductRun<decltype(D)::value>(c, u, v, out); },
        [&](int k) {
            const int o = socStart_[k];
            socProduct(u + o, v + o, out + o, socSize_[k]);
        });
}

void ConeSet::inverseProduct(const double* u, const double* v, double* out) const {
    for (int i = 0; i < nonneg_; ++i) out[i] = v[i] / u[i];
    allGroups(
        [&](auto D, const SocList& c) { socInverseProductRun<decltype(D)::value>(c, u, v, out); },
        [&](int k) {
            const int o = socStart_[k];
            socInverseProduct(u + o, v + o, out + o, socSize_[k]);
        });
}

double ConeSet::stepLength(const double* s, const double* ds, const double* z, const double* dz,
                           double alphaMax) const {
    double alpha = orthantStep(z, dz, nonneg_, orthantStep(s, ds, nonneg_, alphaMax));
    allGroups(
        [&](auto D, const SocList& c) {
            alpha = socStepRun<decltype(D)::value>(c, s, ds, z, dz, sDet_.data(), zDet_.data(),
                                                   alpha);
        },
        [&](int k) {
            const int o = socStart_[k];
            alpha = std::min(alpha, socStep(s + o, ds + o, sDet_[k], socSize_[k], alpha));
            alpha = std::min(alpha, socStep(z + o, dz + o, zDet_[k], socSize_[k], alpha));
        });
    return std::max(0.0, alpha);
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
