#include "cone_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#if defined(__AVX2__) && defined(__FMA__)
// GCC 12's intrinsics leave their unused vector operands as self-initialised variables, which its
// -Wuninitialized reports once inlined (a false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#define GLOBALOPT_SOC_LANES 1
#else
#define GLOBALOPT_SOC_LANES 0
#endif

// This file compiles with -ffp-contract=off (CMakeLists.txt): every fused multiply-add here is
// explicit (std::fma, or fmadd for doubles and lane vectors alike), placed where GCC
// (-march=native) fuses in cones.cpp's loops over a runtime size. Those vectorise their
// reductions (a packet of unfused products, summed in order) and fuse only the scalar remainders;
// unrolled for a known size, the compiler would fuse other products and change the bits.
//
// With AVX2 and FMA, the kernels with divisions and square roots take 4 cones at a time, one per
// lane: their rows gathered into vectors, each lane doing exactly the scalar sequence of IEEE
// operations (the arithmetic is written once, for T = double and for a lane vector T), so a cone's
// bits do not depend on the path it took. (The 8-lane AVX-512 form went with AVX-512 itself,
// which the build leaves off: CMakeLists.txt.)

namespace cv {
namespace globalopt {
namespace conic {

namespace {

double fmadd(double a, double b, double c) { return std::fma(a, b, c); }
double root(double a) { return std::sqrt(a); }

#if GLOBALOPT_SOC_LANES
// Lane vectors of 4 doubles (AVX2): +, −, ×, ÷ are the compiler's vector operators (exact per
// lane), the rest below. lmin and lmax are std::min and std::max lane by lane (NaN and signed
// zeros included).
// (The vector types without the intrinsics' alignment and aliasing attributes, which template
// arguments would drop.)
using Lanes4 = double __attribute__((vector_size(32)));
using Mask4 = Lanes4;
Lanes4 fmadd(Lanes4 a, Lanes4 b, Lanes4 c) { return _mm256_fmadd_pd(a, b, c); }
Lanes4 root(Lanes4 a) { return _mm256_sqrt_pd(a); }
Lanes4 lmin(Lanes4 a, Lanes4 b) { return _mm256_min_pd(b, a); }
Lanes4 lmax(Lanes4 a, Lanes4 b) { return _mm256_max_pd(b, a); }
template <int P>
Mask4 cmp(Lanes4 a, Lanes4 b) { return _mm256_cmp_pd(a, b, P); }
Mask4 both(Mask4 a, Mask4 b) { return _mm256_and_pd(a, b); }
Mask4 either(Mask4 a, Mask4 b) { return _mm256_or_pd(a, b); }
bool all(Mask4 m) { return _mm256_movemask_pd(m) == 0xf; }
bool any(Mask4 m) { return _mm256_movemask_pd(m) != 0; }
/// m ? a : b lane by lane.
Lanes4 select(Mask4 m, Lanes4 a, Lanes4 b) { return _mm256_blendv_pd(b, a, m); }
Lanes4 copySign(Lanes4 mag, Lanes4 sign) {
    const Lanes4 bit = _mm256_set1_pd(-0.0);
    return _mm256_or_pd(_mm256_andnot_pd(bit, mag), _mm256_and_pd(bit, sign));
}

template <class V>
constexpr int kWidth = sizeof(V) / sizeof(double);

template <class V>
V splat(double x) {
    V v;
    for (int l = 0; l < kWidth<V>; ++l) v[l] = x;
    return v;
}

/// kWidth<V> cones of a list from the j-th: their indices k and first rows o, the last cone of
/// the list repeated past its end (a repeated cone computes and stores the same values again).
template <class V>
struct LaneCones {
    using Lanes = V;
    alignas(32) int k[kWidth<V>];
    alignas(32) int o[kWidth<V>];

    LaneCones(const SocList& c, int j) {
        for (int l = 0; l < kWidth<V>; ++l) {
            k[l] = c.cones[std::min(j + l, c.n - 1)];
            o[l] = c.start[k[l]];
        }
    }
    static V gather(const double* base, const int* index) {
        return _mm256_i32gather_pd(base, _mm_load_si128(reinterpret_cast<const __m128i*>(index)), 8);
    }
    static void scatter(double* base, const int* index, V v) {
        for (int l = 0; l < kWidth<V>; ++l) base[index[l]] = v[l];
    }
    template <int D>
    void load(const double* base, V* u) const {
        for (int i = 0; i < D; ++i) u[i] = gather(base + i, o);
    }
    template <int D>
    void store(double* base, const V* u) const {
        for (int i = 0; i < D; ++i) scatter(base + i, o, u[i]);
    }
    V perCone(const double* x) const { return gather(x, k); }
    void storePerCone(double* x, V v) const { scatter(x, k, v); }
};

/// body(LaneCones) on the cones of the list, 4 at a time while 3 remain. Returns the first cone
/// left to the scalar code, or that of the first set where body returned false.
template <class Body>
int laneSets(const SocList& c, Body body) {
    int j = 0;
    for (; c.n - j >= 3; j += 4)
        if (!body(LaneCones<Lanes4>(c, j))) return j;
    return std::min(j, c.n);
}

/// laneSets, the test for fewer than 3 cones (all scalar) inlined where a call would cost more
/// than it saves (a problem with one or two cones of a size).
template <class Body>
int lanesRun(const SocList& c, Body body) {
    return c.n < 3 ? 0 : laneSets(c, body);
}
#endif  // GLOBALOPT_SOC_LANES

/// Σ_{i<D} u_i v_i as cones.cpp's dot loop over D entries: a packet of products summed in order
/// to 0, for D = 3 a pair and the third fused.
template <int D, class T>
T dotAll(const T* u, const T* v) {
    if (D == 3) return fmadd(u[2], v[2], (0.0 + u[0] * v[0]) + u[1] * v[1]);
    return (((0.0 + u[0] * v[0]) + u[1] * v[1]) + u[2] * v[2]) + u[3] * v[3];
}

/// u₁ᵀv₁ (D − 1 entries) as the dot loop: a pair of products summed to 0, the third fused.
template <int D, class T>
T dotTail(const T* u, const T* v) {
    const T r = (0.0 + u[1] * v[1]) + u[2] * v[2];
    return D == 4 ? fmadd(u[3], v[3], r) : r;
}

/// ‖u₁‖² as the norm loop computes it for these sizes: every term fused (the first, fused with 0,
/// is the rounded product).
template <int D, class T>
T norm2Tail(const T* u) {
    const T r = fmadd(u[2], u[2], u[1] * u[1]);
    return D == 4 ? fmadd(u[3], u[3], r) : r;
}

/// u₀² − ‖u₁‖² as (u₀ − ‖u₁‖)(u₀ + ‖u₁‖) (lorentzDet).
template <int D, class T>
T det(const T* u) {
    const T n1 = root(norm2Tail<D>(u));
    return (u[0] - n1) * (u[0] + n1);
}

template <int D, class T>
void applyW(const T* w, T eta, const T* v, T* out) {
    const T w1v1 = dotTail<D>(w, v);
    const T f = v[0] + w1v1 / (1.0 + w[0]);
    out[0] = eta * fmadd(w[0], v[0], w1v1);
    for (int i = 1; i < D; ++i) out[i] = eta * fmadd(f, w[i], v[i]);
}

template <int D, class T>
void inverseProduct(const T* u, const T* v, T* out) {
    const T rho = det<D>(u);
    const T o0 = fmadd(u[0], v[0], -dotTail<D>(u, v)) / rho;
    out[0] = o0;
    for (int i = 1; i < D; ++i) out[i] = fmadd(-o0, u[i], v[i]) / u[0];
}

/// The NT scaling of a cone from s, z and their determinants (both > 0): w̄ at w, η, λ = W z.
template <int D, class T>
void scaling(const T* s, const T* z, T sdet, T zdet, T* w, T& eta, T* lambda) {
    const T ss = root(sdet), zs = root(zdet);
    T zbar[D];
    for (int i = 0; i < D; ++i) {
        w[i] = s[i] / ss;
        zbar[i] = z[i] / zs;
    }
    const T gamma = root(0.5 * (1.0 + dotAll<D>(w, zbar)));
    w[0] = (w[0] + zbar[0]) / (2.0 * gamma);
    for (int i = 1; i < D; ++i) w[i] = (w[i] - zbar[i]) / (2.0 * gamma);
    w[0] = root(1.0 + norm2Tail<D>(w));
    eta = root(ss / zs);
    applyW<D>(w, eta, z, lambda);
}

template <int D>
double socStep(const double* u, const double* du, double uDet, double alpha) {
    // The first coordinate must stay non-negative.
    if (du[0] < 0) alpha = std::min(alpha, -u[0] / du[0]);
    const double b = 2 * (u[0] * du[0] - dotTail<D>(u, du));
    return socStepRoot(alpha, det<D>(du), b, std::max(0.0, uDet));
}

/// The scalar updateScaling of one cone k at row o.
template <int D>
bool scalingCone(int k, int o, const double* s0, const double* z0, double* w0, double* eta,
                 double* sDet, double* zDet, double* lambda0) {
    const double* s = s0 + o;
    const double* z = z0 + o;
    const double sdet = det<D>(s), zdet = det<D>(z);
    if (!(s[0] > 0) || !(z[0] > 0) || !(sdet > 0) || !(zdet > 0)) return false;
    sDet[k] = sdet;
    zDet[k] = zdet;
    scaling<D>(s, z, sdet, zdet, w0 + o, eta[k], lambda0 + o);
    return true;
}

#if GLOBALOPT_SOC_LANES
/// socStep on a lane vector of cones, each lane's α its own: the operations of the scalar socStep
/// and socStepRoot, their branches as selects. Inlined: as a call its vectors went through the
/// stack (socStepRun 15 % slower).
template <int D, class V>
[[gnu::always_inline]] inline V socStepLanes(const V* u, const V* du, V uDet, V alphaIn) {
    const V zero = splat<V>(0.0);
    const V alpha = select(cmp<_CMP_LT_OQ>(du[0], zero), lmin(alphaIn, -u[0] / du[0]), alphaIn);
    const V b = 2.0 * (u[0] * du[0] - dotTail<D>(u, du));
    const V a = det<D>(du), c = lmax(zero, uDet);
    const V disc0 = fmadd(-(4.0 * a), c, b * b);
    const auto noRoot = either(both(cmp<_CMP_GE_OQ>(a, zero), cmp<_CMP_GE_OQ>(b, zero)),
                               both(cmp<_CMP_GT_OQ>(a, zero), cmp<_CMP_LT_OQ>(disc0, zero)));
    const V disc = lmax(disc0, zero);
    const V t = -0.5 * (b + copySign(root(disc), b));
    const V r1 = c / t, r2 = t / a;
    V rt = select(cmp<_CMP_GT_OQ>(r1, zero), r1, splat<V>(std::numeric_limits<double>::infinity()));
    rt = select(cmp<_CMP_GT_OQ>(r2, zero), lmin(rt, r2), rt);
    // The rare branches (t = 0, a = 0) only when a lane takes them: the divisions and square
    // roots are most of the time here.
    const auto tZero = cmp<_CMP_EQ_OQ>(t, zero), aZero = cmp<_CMP_EQ_OQ>(a, zero);
    if (any(tZero)) rt = select(tZero, root(-c / a), rt);
    if (any(aZero)) rt = select(aZero, -c / b, rt);
    const V step = select(cmp<_CMP_EQ_OQ>(c, zero), zero, select(noRoot, alpha, lmin(alpha, rt)));
    return lmin(alphaIn, step);
}
#endif  // GLOBALOPT_SOC_LANES

}  // namespace

// The lanes pay where divisions and square roots dominate (scaling, step, interior, inverse
// product). W, W⁻¹, W², u ∘ v and the KKT blocks stay scalar: gathering and scattering their rows
// costs more than their few operations (measured: 0.7–0.9 times as fast with 8 lanes).

template <int D>
bool socScalingRun(const SocList& c, const double* s, const double* z, double* w, double* eta,
                   double* sDet, double* zDet, double* lambda) {
    int j = 0;
#if GLOBALOPT_SOC_LANES
    // A set with a cone outside leaves it to the scalar code, which stops there.
    j = lanesRun(c, [&](const auto& lc) {
        using V = typename std::decay_t<decltype(lc)>::Lanes;
        V sl[D], zl[D], wl[D], ll[D], el;
        lc.template load<D>(s, sl);
        lc.template load<D>(z, zl);
        const V sdet = det<D>(sl), zdet = det<D>(zl), zero = splat<V>(0.0);
        if (!all(both(both(cmp<_CMP_GT_OQ>(sl[0], zero), cmp<_CMP_GT_OQ>(zl[0], zero)),
                      both(cmp<_CMP_GT_OQ>(sdet, zero), cmp<_CMP_GT_OQ>(zdet, zero)))))
            return false;
        scaling<D>(sl, zl, sdet, zdet, wl, el, ll);
        lc.storePerCone(sDet, sdet);
        lc.storePerCone(zDet, zdet);
        lc.storePerCone(eta, el);
        lc.template store<D>(w, wl);
        lc.template store<D>(lambda, ll);
        return true;
    });
#endif
    for (; j < c.n; ++j) {
        const int k = c.cones[j];
        if (!scalingCone<D>(k, c.start[k], s, z, w, eta, sDet, zDet, lambda)) return false;
    }
    return true;
}

template <int D>
void socWRun(const SocList& c, const double* w, const double* eta, const double* v, double* out) {
    for (int j = 0; j < c.n; ++j) {
        const int k = c.cones[j], o = c.start[k];
        applyW<D>(w + o, eta[k], v + o, out + o);
    }
}

template <int D>
void socWinvRun(const SocList& c, const double* w0, const double* eta, const double* v0, double* out0) {
    for (int j = 0; j < c.n; ++j) {
        const int k = c.cones[j], o = c.start[k];
        const double* w = w0 + o;
        const double* v = v0 + o;
        double* out = out0 + o;
        const double ieta = 1 / eta[k];
        const double w1v1 = dotTail<D>(w, v);
        const double f = w1v1 / (1 + w[0]) - v[0];
        out[0] = ieta * std::fma(w[0], v[0], -w1v1);
        for (int i = 1; i < D; ++i) out[i] = ieta * std::fma(f, w[i], v[i]);
    }
}

template <int D>
void socW2Run(const SocList& c, const double* w0, const double* eta, const double* v0, double* out0) {
    for (int j = 0; j < c.n; ++j) {
        const int k = c.cones[j], o = c.start[k];
        const double* w = w0 + o;
        const double* v = v0 + o;
        double* out = out0 + o;
        const double e2 = eta[k] * eta[k];
        const double wv = 2 * dotAll<D>(w, v);
        out[0] = e2 * std::fma(wv, w[0], -v[0]);
        for (int i = 1; i < D; ++i) out[i] = e2 * std::fma(wv, w[i], v[i]);
    }
}

template <int D>
void socProductRun(const SocList& c, const double* u0, const double* v0, double* out0) {
    for (int j = 0; j < c.n; ++j) {
        const int o = c.start[c.cones[j]];
        const double* u = u0 + o;
        const double* v = v0 + o;
        double* out = out0 + o;
        const double u0 = u[0], v0 = v[0];
        out[0] = dotAll<D>(u, v);
        for (int i = 1; i < D; ++i) out[i] = std::fma(u0, v[i], v0 * u[i]);
    }
}

template <int D>
void socInverseProductRun(const SocList& c, const double* u, const double* v, double* out) {
    int j = 0;
#if GLOBALOPT_SOC_LANES
    j = lanesRun(c, [&](const auto& lc) {
        using V = typename std::decay_t<decltype(lc)>::Lanes;
        V ul[D], vl[D], ol[D];
        lc.template load<D>(u, ul);
        lc.template load<D>(v, vl);
        inverseProduct<D>(ul, vl, ol);
        lc.template store<D>(out, ol);
        return true;
    });
#endif
    for (; j < c.n; ++j) {
        const int o = c.start[c.cones[j]];
        inverseProduct<D>(u + o, v + o, out + o);
    }
}

template <int D>
bool socInteriorRun(const SocList& c, const double* u0) {
    int j = 0;
#if GLOBALOPT_SOC_LANES
    j = lanesRun(c, [&](const auto& lc) {
        using V = typename std::decay_t<decltype(lc)>::Lanes;
        V ul[D];
        lc.template load<D>(u0, ul);
        const V zero = splat<V>(0.0);
        return all(both(cmp<_CMP_GT_OQ>(ul[0], zero), cmp<_CMP_GT_OQ>(det<D>(ul), zero)));
    });
#endif
    // (From a set with a cone outside on, the scalar loop finds it.)
    for (; j < c.n; ++j) {
        const double* u = u0 + c.start[c.cones[j]];
        if (!(u[0] > 0) || !(det<D>(u) > 0)) return false;
    }
    return true;
}

template <int D>
double socStepRun(const SocList& c, const double* s, const double* ds, const double* z, const double* dz,
                  const double* sDet, const double* zDet, double alpha) {
    int j = 0;
#if GLOBALOPT_SOC_LANES
    // Each lane keeps its own α; their minimum is the scalar loop's, every cone's step being
    // min(α, candidates that do not depend on α), never NaN (cones.hpp).
    if (c.n >= 1 && c.n <= 2) {
        // One or two cones, too few for lanes of cones: s and z side by side, (s₁, s₂, z₁, z₂)
        // (one cone: twice). 2.2–2.8 % of a two-view triangulation's solve, whose cones are two of
        // size 4 and one of size 3.
        const int k1 = c.cones[0], k2 = c.cones[c.n - 1];
        const int o1 = c.start[k1], o2 = c.start[k2];
        Lanes4 ul[D], dul[D];
        for (int i = 0; i < D; ++i) {
            ul[i] = Lanes4{s[o1 + i], s[o2 + i], z[o1 + i], z[o2 + i]};
            dul[i] = Lanes4{ds[o1 + i], ds[o2 + i], dz[o1 + i], dz[o2 + i]};
        }
        const Lanes4 uDet = {sDet[k1], sDet[k2], zDet[k1], zDet[k2]};
        const Lanes4 acc = socStepLanes<D>(ul, dul, uDet, splat<Lanes4>(alpha));
        for (int l = 0; l < 4; ++l) alpha = std::min(alpha, acc[l]);
        return alpha;
    }
    j = lanesRun(c, [&](const auto& lc) {
        using V = typename std::decay_t<decltype(lc)>::Lanes;
        V ul[D], dul[D];
        lc.template load<D>(s, ul);
        lc.template load<D>(ds, dul);
        V acc = socStepLanes<D>(ul, dul, lc.perCone(sDet), splat<V>(alpha));
        lc.template load<D>(z, ul);
        lc.template load<D>(dz, dul);
        acc = socStepLanes<D>(ul, dul, lc.perCone(zDet), acc);
        for (int l = 0; l < kWidth<V>; ++l) alpha = std::min(alpha, acc[l]);
        return true;
    });
#endif
    for (; j < c.n; ++j) {
        const int k = c.cones[j], o = c.start[k];
        alpha = std::min(alpha, socStep<D>(s + o, ds + o, sDet[k], alpha));
        alpha = std::min(alpha, socStep<D>(z + o, dz + o, zDet[k], alpha));
    }
    return alpha;
}

template <int D>
void socKktBlockRun(const SocList& c, int d, const double* w0, const double* eta, const int* entry,
                    double delta, const int* pos0, double* kx) {
    if (D > 0) d = D;
    // W̄² = 2 w̄ w̄ᵀ − J, the products rounded before the ±1 (as cones.cpp always had them).
    for (int j = 0; j < c.n; ++j) {
        const int k = c.cones[j];
        const double* w = w0 + c.start[k];
        const int* pos = pos0 + entry[k];
        const double e2 = eta[k] * eta[k];
        for (int a = 0; a < d; ++a) {
            kx[*pos++] = -(e2 * (2 * w[a] * w[a] + (a == 0 ? -1.0 : 1.0))) - delta;
            for (int b = a + 1; b < d; ++b) kx[*pos++] = -(e2 * (2 * w[a] * w[b]));
        }
    }
}

double socStepRoot(double alpha, double a, double b, double c) {
    if (c == 0) return 0;
    double disc = std::fma(-(4 * a), c, b * b);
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

#define GLOBALOPT_SOC_KERNELS(D)                                                                  \
    template bool socScalingRun<D>(const SocList&, const double*, const double*, double*, double*,     \
                                   double*, double*, double*);                                  \
    template void socWRun<D>(const SocList&, const double*, const double*, const double*, double*);     \
    template void socWinvRun<D>(const SocList&, const double*, const double*, const double*, double*);  \
    template void socW2Run<D>(const SocList&, const double*, const double*, const double*, double*);    \
    template void socProductRun<D>(const SocList&, const double*, const double*, double*);              \
    template void socInverseProductRun<D>(const SocList&, const double*, const double*, double*);       \
    template bool socInteriorRun<D>(const SocList&, const double*);                                     \
    template double socStepRun<D>(const SocList&, const double*, const double*, const double*,          \
                                  const double*, const double*, const double*, double);         \
    template void socKktBlockRun<D>(const SocList&, int, const double*, const double*, const int*,     \
                                    double, const int*, double*);
GLOBALOPT_SOC_KERNELS(3)
GLOBALOPT_SOC_KERNELS(4)
#undef GLOBALOPT_SOC_KERNELS
template void socKktBlockRun<0>(const SocList&, int, const double*, const double*, const int*, double,
                                const int*, double*);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
