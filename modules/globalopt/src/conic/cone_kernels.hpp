// The second-order-cone operations of ConeSet (cones.hpp) for a list of cones of one size D = 3
// or 4 (every cone of, e.g., triangulation and resection problems), with the loops over the size
// written out, and those with divisions and square roots several cones at a time in SIMD lanes
// where there are AVX2 and FMA. They give the bits of cones.cpp's loops over a runtime size, see
// cone_kernels.cpp.
// Per cone k: rows start[k] … start[k] + D − 1 of the vectors (w̄ at those of w), η at eta[k],
// det s and det z at sDet[k], zDet[k].
#pragma once

namespace cv {
namespace globalopt {
namespace conic {

/// The cones cones[0 … n − 1], their first rows start[k].
struct SocList {
    const int* cones;
    int n;
    const int* start;
};

/// ConeSet::updateScaling on the cones: false at the first cone where s or z left the cone.
template <int D>
bool socScalingRun(const SocList& c, const double* s, const double* z, double* w, double* eta,
                   double* sDet, double* zDet, double* lambda);
/// out ← W v, W⁻¹ v, W² v on the cones (out may not alias v).
template <int D>
void socWRun(const SocList& c, const double* w, const double* eta, const double* v, double* out);
template <int D>
void socWinvRun(const SocList& c, const double* w, const double* eta, const double* v, double* out);
template <int D>
void socW2Run(const SocList& c, const double* w, const double* eta, const double* v, double* out);
/// out ← u ∘ v, u \ v on the cones.
template <int D>
void socProductRun(const SocList& c, const double* u, const double* v, double* out);
template <int D>
void socInverseProductRun(const SocList& c, const double* u, const double* v, double* out);
/// True if u is strictly inside each of the cones.
template <int D>
bool socInteriorRun(const SocList& c, const double* u);
/// min(alpha, largest step in the SOC) for s + α·ds then z + α·dz in each of the cones in turn.
template <int D>
double socStepRun(const SocList& c, const double* s, const double* ds, const double* z, const double* dz,
                  const double* sDet, const double* zDet, double alpha);

/// kx[pos[entry[k] + q]] ← entry q of the upper triangle, row by row, of −(W² + δI) of each of
/// the cones (of size D, or of size d when D = 0): the KKT system's blocks.
template <int D>
void socKktBlockRun(const SocList& c, int d, const double* w, const double* eta, const int* entry,
                    double delta, const int* pos, double* kx);

/// min(alpha, the smallest positive root of aα² + bα + c) for c = max(0, det u) at the current
/// point u and a, b of the direction (socStep); 0 if c = 0.
double socStepRoot(double alpha, double a, double b, double c);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
