#include "cone_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

// This file compiles with -ffp-contract=off (CMakeLists.txt): every fused multiply-add here is
// an explicit std::fma, placed where GCC (-march=native) fuses in cones.cpp's loops over a
// runtime size. Those vectorise their reductions (a packet of unfused products, summed in order)
// and fuse only the scalar remainders; unrolled for a known size, the compiler would fuse other
// products and change the bits.

namespace cv {
namespace globalopt {
namespace conic {

namespace {

/// Σ_{i<D} u_i v_i as cones.cpp's dot loop over D entries: a packet of products summed in order
/// to 0, for D = 3 a pair and the third fused.
template <int D>
double dotAll(const double* u, const double* v) {
    if (D == 3) return std::fma(u[2], v[2], (0.0 + u[0] * v[0]) + u[1] * v[1]);
    return (((0.0 + u[0] * v[0]) + u[1] * v[1]) + u[2] * v[2]) + u[3] * v[3];
}

/// u₁ᵀv₁ (D − 1 entries) as the dot loop: a pair of products summed to 0, the third fused.
template <int D>
double dotTail(const double* u, const double* v) {
    const double r = (0.0 + u[1] * v[1]) + u[2] * v[2];
    return D == 4 ? std::fma(u[3], v[3], r) : r;
}

/// ‖u₁‖² as the norm loop computes it for these sizes: every term fused (the first, fused with 0,
/// is the rounded product).
template <int D>
double norm2Tail(const double* u) {
    const double r = std::fma(u[2], u[2], u[1] * u[1]);
    return D == 4 ? std::fma(u[3], u[3], r) : r;
}

/// u₀² − ‖u₁‖² as (u₀ − ‖u₁‖)(u₀ + ‖u₁‖) (lorentzDet).
template <int D>
double det(const double* u) {
    const double n1 = std::sqrt(norm2Tail<D>(u));
    return (u[0] - n1) * (u[0] + n1);
}

template <int D>
void applyW(const double* w, double eta, const double* v, double* out) {
    const double w1v1 = dotTail<D>(w, v);
    const double f = v[0] + w1v1 / (1 + w[0]);
    out[0] = eta * std::fma(w[0], v[0], w1v1);
    for (int i = 1; i < D; ++i) out[i] = eta * std::fma(f, w[i], v[i]);
}

template <int D>
double socStep(const double* u, const double* du, double uDet, double alpha) {
    // The first coordinate must stay non-negative.
    if (du[0] < 0) alpha = std::min(alpha, -u[0] / du[0]);
    const double b = 2 * (u[0] * du[0] - dotTail<D>(u, du));
    return socStepRoot(alpha, det<D>(du), b, std::max(0.0, uDet));
}

}  // namespace

template <int D>
bool socScalingRun(const SocList& c, const double* s0, const double* z0, double* w0, double* eta,
                   double* sDet, double* zDet, double* lambda0) {
    for (int j = 0; j < c.n; ++j) {
        const int k = c.cones[j], o = c.start[k];
        const double* s = s0 + o;
        const double* z = z0 + o;
        double* w = w0 + o;
        const double sdet = det<D>(s), zdet = det<D>(z);
        if (!(s[0] > 0) || !(z[0] > 0) || !(sdet > 0) || !(zdet > 0)) return false;
        sDet[k] = sdet;
        zDet[k] = zdet;
        const double ss = std::sqrt(sdet), zs = std::sqrt(zdet);
        double zbar[D];
        for (int i = 0; i < D; ++i) {
            w[i] = s[i] / ss;
            zbar[i] = z[i] / zs;
        }
        const double gamma = std::sqrt(0.5 * (1 + dotAll<D>(w, zbar)));
        w[0] = (w[0] + zbar[0]) / (2 * gamma);
        for (int i = 1; i < D; ++i) w[i] = (w[i] - zbar[i]) / (2 * gamma);
        w[0] = std::sqrt(1 + norm2Tail<D>(w));
        eta[k] = std::sqrt(ss / zs);
        applyW<D>(w, eta[k], z, lambda0 + o);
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
void socInverseProductRun(const SocList& c, const double* u0, const double* v0, double* out0) {
    for (int j = 0; j < c.n; ++j) {
        const int o = c.start[c.cones[j]];
        const double* u = u0 + o;
        const double* v = v0 + o;
        double* out = out0 + o;
        const double rho = det<D>(u);
        const double o0 = std::fma(u[0], v[0], -dotTail<D>(u, v)) / rho;
        out[0] = o0;
        for (int i = 1; i < D; ++i) out[i] = std::fma(-o0, u[i], v[i]) / u[0];
    }
}

template <int D>
bool socInteriorRun(const SocList& c, const double* u0) {
    for (int j = 0; j < c.n; ++j) {
        const double* u = u0 + c.start[c.cones[j]];
        if (!(u[0] > 0) || !(det<D>(u) > 0)) return false;
    }
    return true;
}

template <int D>
double socStepRun(const SocList& c, const double* s, const double* ds, const double* z, const double* dz,
                  const double* sDet, const double* zDet, double alpha) {
    for (int j = 0; j < c.n; ++j) {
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
