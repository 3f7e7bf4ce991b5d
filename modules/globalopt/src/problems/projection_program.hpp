// Estimating a projective map P^n → P^m, n ≥ m ≥ 1, from point correspondences (DESIGN.md §2, paper §4.2)
// as the core's fractional program: unknowns the entries of H ((m+1)×(n+1)) but the last, in a frame
// where both point sets are normalised (Hartley: centroid at the origin, mean distance √dim), the
// reference source point is the origin and H_{m+1,n+1} = 1 — so the reference term's denominator is ≡ 1
// and every other denominator g_i = h_{m+1,1..n}·(X_i − X_ref) + 1 depends on n unknowns only.
// Residuals are measured in units of the incumbent's γ (the incumbent costs about 1).
#pragma once

#include "bnb/fractional_program.hpp"

#include <Eigen/Core>

namespace cv {
namespace globalopt {
namespace problems {

/// The data normalisation, independent of any estimate.
struct ProjectionFrame {
    int n = 0, m = 0;          ///< source and target dimensions
    int reference = -1;        ///< the source point moved to the origin (the one nearest the centroid)
    Eigen::MatrixXd A;         ///< (n+1)×(n+1): caller's homogeneous source → frame (normalise, then translate)
    Eigen::MatrixXd B;         ///< (m+1)×(m+1): caller's homogeneous target → normalised target
    double targetScale = 1;    ///< normalised residual = targetScale · pixel residual
    Eigen::MatrixXd Xs;        ///< N×(n+1): the source points in the frame, homogeneous (last column 1)
    Eigen::MatrixXd Yn;        ///< N×m: the target points, normalised
    int numUnknowns() const { return (m + 1) * (n + 1) - 1; }
};

/// Throws cv::Exception naming the argument: sizes (src N×n, dst N×m, n ≥ m ≥ 1, N ≥ 2), non-finite entries.
ProjectionFrame makeProjectionFrame(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst);

struct ProjectionProgram {
    ProjectionFrame frame;
    bnb::FractionalProgram program;  ///< d = (m+1)(n+1) − 1; terms[i] is correspondence i
    double residualScale = 1;        ///< γ in normalised target units
    double costScale = 1;            ///< caller's cost = program cost · costScale
    Eigen::VectorXd xIncumbent;
};

/// The unknowns x of the frame's matrix H' (row-major, H'_{m+1,n+1} = 1 left out) → the frame's H'.
Eigen::MatrixXd frameMatrix(const ProjectionFrame& f, const Eigen::VectorXd& x);
/// H' = B·H·A⁻¹ scaled so that H'_{m+1,n+1} = 1; false when that entry (the reference point's depth) is
/// not positive, i.e. H does not keep the reference point in front.
bool unknownsFromMatrix(const ProjectionFrame& f, const Eigen::MatrixXd& H, Eigen::VectorXd* x);
/// The caller's H = B⁻¹·H'(x)·A, scaled to unit Frobenius norm with the sign that keeps depths positive.
Eigen::MatrixXd callerMatrix(const ProjectionFrame& f, const Eigen::VectorXd& x);

/// The program at unit residual scale (γ = 1 normalised unit): for the start (DLT fallback, polish).
bnb::FractionalProgram frameProgram(const ProjectionFrame& f, bnb::Norm norm, double residualScale = 1.0);

/// The program scaled at the incumbent x0 (frame unknowns): residuals in units of its γ (√UB or UB,
/// floored at floor·(1 + ‖Yn‖∞)). x0 must give every point a positive depth.
ProjectionProgram buildProjectionProgram(const ProjectionFrame& f, bnb::Norm norm, const Eigen::VectorXd& x0,
                                         double floor = 1e-9);

/// Caller's cost (pixel units: Σ‖r‖², Σ‖r‖ or Σ‖r‖₁) at frame unknowns x; +inf if a depth is ≤ 0.
double callerCost(const ProjectionFrame& f, bnb::Norm norm, const Eigen::VectorXd& x);

/// Normalised DLT in the frame: the (N·m)×((m+1)(n+1)) system (y_k h_{m+1} − h_k)ᵀX = 0, its right
/// singular vector, signed so that most depths are positive. *nullity: how many singular values are
/// below 1e-9 of the largest (> 1 means the configuration does not determine H).
Eigen::MatrixXd frameDLT(const ProjectionFrame& f, int* nullity = nullptr);

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
