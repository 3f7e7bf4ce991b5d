// The second-order-cone operations of ConeSet (cones.hpp) for a run of cones of size D = 3 or 4
// at consecutive rows (every cone of, e.g., triangulation and resection problems), with the loops
// over the size written out. They give the bits of cones.cpp's loops over a runtime size, see
// cone_kernels.cpp. Per cone k of the run (rows o = D·k of the run's arrays): w̄ at w + o, η at
// eta[k], det s and det z at sDet[k], zDet[k].
#pragma once

namespace cv {
namespace globalopt {
namespace conic {

/// ConeSet::updateScaling on n cones: false at the first cone where s or z left the cone.
template <int D>
bool socScalingRun(const double* s, const double* z, double* w, double* eta, double* sDet,
                   double* zDet, double* lambda, int n);
/// out ← W v, W⁻¹ v, W² v on n cones (out may not alias v).
template <int D>
void socWRun(const double* w, const double* eta, const double* v, double* out, int n);
template <int D>
void socWinvRun(const double* w, const double* eta, const double* v, double* out, int n);
template <int D>
void socW2Run(const double* w, const double* eta, const double* v, double* out, int n);
/// out ← u ∘ v, u \ v on n cones.
template <int D>
void socProductRun(const double* u, const double* v, double* out, int n);
template <int D>
void socInverseProductRun(const double* u, const double* v, double* out, int n);
/// True if u is strictly inside each of the n cones.
template <int D>
bool socInteriorRun(const double* u, int n);
/// min(alpha, largest step in the SOC) for s + α·ds then z + α·dz in each of the n cones in turn.
template <int D>
double socStepRun(const double* s, const double* ds, const double* z, const double* dz,
                  const double* sDet, const double* zDet, int n, double alpha);

/// kx[*pos++] ← the upper triangle, row by row, of −(W² + δI) of each of n cones of size D (of
/// size d when D = 0): the KKT system's blocks. Returns the advanced pos.
template <int D>
const int* socKktBlockRun(const double* w, const double* eta, int d, int n, double delta,
                          const int* pos, double* kx);

/// min(alpha, the smallest positive root of aα² + bα + c) for c = max(0, det u) at the current
/// point u and a, b of the direction (socStep); 0 if c = 0.
double socStepRoot(double alpha, double a, double b, double c);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
