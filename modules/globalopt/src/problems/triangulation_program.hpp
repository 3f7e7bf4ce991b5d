// N-view triangulation of one point as the fractional program of DESIGN.md §2, in the projective chart:
// X = T·(y, 1) with a fixed 4×4 T that sends the reference camera's third row to (0, 0, 0, 1), so the
// reference term's denominator is ≡ 1 (a convex term) and the other terms are ratios of affine functions
// of y ∈ R³. Every number the SOCP sees is O(1): each camera is scaled so its depth at the incumbent is
// 1, and residuals are measured in units of the incumbent's γ, so the incumbent costs about 1.
#pragma once

#include "bnb/fractional_program.hpp"

#include <Eigen/Core>

#include <vector>

namespace cv {
namespace globalopt {
namespace problems {

using Matrix34d = Eigen::Matrix<double, 3, 4>;

struct TriangulationProgramOptions {
    /// γ ≥ residualFloor · imageScale, imageScale = max(1, max_i ‖(u_i, v_i)‖∞) (pixels): keeps the
    /// residual scale positive when the incumbent fits exactly. > 0.
    double residualFloor = 1e-9;
    /// ≥ 0: use this view as the reference instead of the rule of DESIGN §2 (a retry when the rule's
    /// chart leaves the γ-region unbounded). −1: the rule.
    int reference = -1;
};

struct TriangulationProgram {
    /// d = 3 (the chart coordinates y); terms[i] is view i of the input, terms[reference].convex.
    /// The cost of program.terms is in units of γ (residualScale): pixel cost = cost · costScale.
    bnb::FractionalProgram program;
    /// World point X = T·(y, 1). T = S·[N | X̂]: S a similarity that centres and scales the world
    /// (camera centres and the incumbent), N an orthonormal basis of the null space of the reference's
    /// (scaled) third row, X̂ the unit-norm incumbent in that frame — so yIncumbent = 0.
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    int reference = -1;  ///< the view whose term is the convex one (g ≡ 1)
    /// true when the reference view's centre lies strictly behind at least one other camera (the rule
    /// of DESIGN §2 held); false when no view's centre is behind another (the fallback was used).
    bool referenceCentreBehind = false;
    /// s_i > 0: the program's camera i is s_i·P_i, so that s_i · P_i.row(2) · pointFromChart(yIncumbent) = 1.
    Eigen::VectorXd cameraScale;
    double residualScale = 1;  ///< γ in pixels: √UB (L2_L2) or UB (L2_L1, L1_L1), at least the floor
    double residualFloor = 0;  ///< the floor applied to γ (residualFloor · imageScale), pixels
    double costScale = 1;      ///< pixel cost = program cost · costScale (γ² for L2_L2, γ otherwise)
    double incumbentCost = 0;  ///< UB: the incumbent's cost in pixels (px² for L2_L2)
    Eigen::Vector3d yIncumbent = Eigen::Vector3d::Zero();
    /// The one linear constraint wᵀy + w0 ≥ 0 (also program.inequalities[0]): σ·X₄ ≥ 0, X₄ the fourth homogeneous
    /// coordinate of X in the caller's frame, σ = +1 unless the incumbent has X₄ < 0 (then −1: the
    /// incumbent's side of the plane at infinity is kept). Needed for cheirality of the reference view
    /// and for boundedness (DESIGN §2).
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    double w0 = 0;
};

/// Builds the program for one point seen in P.size() ≥ 2 views.
/// @param P cameras, 3×4, finite, rank 3; their sign matters: "in front" means P_i.row(2)·X > 0.
/// @param uv the observation (pixels) in each view, same length as P.
/// @param norm the cost.
/// @param incumbent homogeneous 4-vector, finite, non-zero, strictly in front of every camera.
/// Throws cv::Exception naming the argument: fewer than 2 views, sizes, non-finite entries, a camera of
/// rank < 3, an incumbent not in front of every camera (or at a camera centre), all camera centres
/// coincident (no parallax: the point's depth is not observable and the chart's γ-region is unbounded).
TriangulationProgram buildTriangulationProgram(const std::vector<Matrix34d>& P,
                                               const std::vector<Eigen::Vector2d>& uv, bnb::Norm norm,
                                               const Eigen::Vector4d& incumbent,
                                               const TriangulationProgramOptions& options = {});

/// The centre of a rank-3 camera (P·C = 0: the generalised cross product of its rows), unit norm.
Eigen::Vector4d cameraCentre(const Matrix34d& P);

/// True when every camera has the same centre (no parallax: the depth is not observable). P non-empty.
bool camerasShareCentre(const std::vector<Matrix34d>& P);

/// X = T·(y, 1), in the caller's world frame.
Eigen::Vector4d pointFromChart(const TriangulationProgram& tp, const Eigen::Vector3d& y);

/// The inverse of pointFromChart up to a positive factor: false (y untouched) when X is on the
/// reference camera's principal plane or behind it (s_ref·P_ref.row(2)·X ≤ 0 — not in the chart).
bool chartFromPoint(const TriangulationProgram& tp, const Eigen::Vector4d& X, Eigen::Vector3d* y);

/// The cost at y in the caller's units: Σ‖r_i‖² px² (L2_L2), Σ‖r_i‖ px (L2_L1), Σ‖r_i‖₁ px (L1_L1),
/// r_i the reprojection error of pointFromChart(y) in view i; +inf when X is not strictly in front of a
/// non-reference camera or on the wrong side of the plane at infinity (wᵀy + w0 < 0: program.inequalities).
double pixelCost(const TriangulationProgram& tp, const Eigen::Vector3d& y);

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
