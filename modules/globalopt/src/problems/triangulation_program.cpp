#include "problems/triangulation_program.hpp"

#include "problems/linear_triangulation.hpp"

#include <opencv2/core.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace problems {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d mean(const std::vector<Eigen::Vector3d>& pts) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& p : pts)
        m += p;
    return m / double(pts.size());
}

// The cost of one residual under the norm, in pixels (px² for L2_L2).
double residualCost(bnb::Norm norm, const Eigen::Vector2d& r) {
    switch (norm) {
    case bnb::Norm::L2_L2:
        return r.squaredNorm();
    case bnb::Norm::L2_L1:
        return r.norm();
    case bnb::Norm::L1_L1:
        return r.lpNorm<1>();
    }
    return kInf;
}

// The reprojection cost of the point Z in a camera Q whatever the sign of Z (the ratio is homogeneous
// of degree 0); +inf on Q's principal plane.
double signFreeCost(bnb::Norm norm, const Matrix34d& Q, const Eigen::Vector2d& uv, const Eigen::Vector4d& Z) {
    const Eigen::Vector3d q = Q * Z;
    if (std::abs(q[2]) <= 1e-15 * Q.row(2).norm() * Z.norm())
        return kInf;
    return residualCost(norm, q.head<2>() / q[2] - uv);
}

}  // namespace

Eigen::Vector4d cameraCentre(const Matrix34d& P) {
    auto minor = [&](int a, int b, int c) {
        Eigen::Matrix3d M;
        M << P.col(a), P.col(b), P.col(c);
        return M.determinant();
    };
    Eigen::Vector4d C(minor(1, 2, 3), -minor(0, 2, 3), minor(0, 1, 3), -minor(0, 1, 2));
    return C.normalized();
}

bool camerasShareCentre(const std::vector<Matrix34d>& P) {
    const Eigen::Vector4d C0 = cameraCentre(P[0]);
    for (size_t i = 1; i < P.size(); ++i) {
        const Eigen::Vector4d C = cameraCentre(P[i]);
        if ((C - C.dot(C0) * C0).norm() > 1e-10)
            return false;
    }
    return true;
}

TriangulationProgram buildTriangulationProgram(const std::vector<Matrix34d>& P,
                                               const std::vector<Eigen::Vector2d>& uv, bnb::Norm norm,
                                               const Eigen::Vector4d& incumbent,
                                               const TriangulationProgramOptions& options) {
    validateObservations(P, uv);
    if (norm != bnb::Norm::L2_L2 && norm != bnb::Norm::L2_L1 && norm != bnb::Norm::L1_L1)
        CV_Error(Error::StsBadArg, cv::format("norm is not a Norm value (%d)", static_cast<int>(norm)));
    if (!(options.residualFloor > 0) || !std::isfinite(options.residualFloor))
        CV_Error(Error::StsBadArg,
                 cv::format("options.residualFloor must be finite and > 0, got %g", options.residualFloor));
    if (!incumbent.allFinite() || incumbent.norm() == 0)
        CV_Error(Error::StsBadArg, "incumbent must be a finite, non-zero homogeneous 4-vector");
    const int n = static_cast<int>(P.size());

    std::vector<Eigen::Vector4d> C(n);
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d sv = Eigen::JacobiSVD<Matrix34d>(P[i]).singularValues();
        if (!(sv[2] > 1e-12 * sv[0]))
            CV_Error(Error::StsBadArg,
                     cv::format("P[%d] must have rank 3, its singular values are %g, %g, %g", i, sv[0], sv[1],
                                sv[2]));
        C[i] = cameraCentre(P[i]);
    }
    const Eigen::Vector4d Xn = incumbent.normalized();
    for (int i = 0; i < n; ++i) {
        const double depth = P[i].row(2).dot(Xn);
        // Relative test: a point at a camera centre has depth ~1e-17, not 0.
        if (!(depth > 1e-12 * P[i].row(2).norm()))
            CV_Error(Error::StsBadArg,
                     cv::format("incumbent must be strictly in front of every camera (P[i].row(2)·X > 0); "
                                "view %d gives %g (X normalised to unit norm)",
                                i, depth));
    }
    if (camerasShareCentre(P))
        CV_Error(Error::StsBadArg, "P: all camera centres coincide (no parallax): the point's depth is not "
                                   "observable");

    // σ: the side of the plane at infinity the B&B keeps (X₄ ≥ 0 for the usual K[R|t] cameras).
    const double sigma = Xn[3] < 0 ? -1.0 : 1.0;

    // S: centre and scale the world on the finite camera centres and the incumbent, so that the chart
    // does not inherit a far-off origin or odd units. S's last row is (0, 0, 0, 1): X₄ is unchanged.
    Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
    {
        std::vector<Eigen::Vector3d> pts;
        for (int i = 0; i < n; ++i)
            if (std::abs(C[i][3]) > 1e-12)
                pts.push_back(C[i].head<3>() / C[i][3]);
        // The incumbent counts only when it is not far beyond the cameras: a point near infinity (distant
        // points over a short baseline) would otherwise set the scale (measured: 1e11 world units per
        // chart unit, and a γ-region no trial box up to 1e9 contained).
        if (std::abs(Xn[3]) > 1e-12) {
            const Eigen::Vector3d x = Xn.head<3>() / Xn[3];
            bool near = pts.size() < 2;
            if (!near) {
                const Eigen::Vector3d mc = mean(pts);
                double spread = 0;
                for (const auto& p : pts)
                    spread = std::max(spread, (p - mc).norm());
                near = (x - mc).norm() <= 100 * spread;
            }
            if (near)
                pts.push_back(x);
        }
        if (!pts.empty()) {
            const Eigen::Vector3d m = mean(pts);
            double rms = 0;
            for (const auto& p : pts)
                rms += (p - m).squaredNorm();
            rms = std::sqrt(rms / double(pts.size()));
            const double rho = rms > 0 && std::isfinite(rms) ? rms : 1.0;
            S.topLeftCorner<3, 3>() *= rho;
            S.topRightCorner<3, 1>() = m;
        }
    }
    Eigen::Matrix4d Sinv = Eigen::Matrix4d::Identity();
    Sinv.topLeftCorner<3, 3>() /= S(0, 0);
    Sinv.topRightCorner<3, 1>() = -S.topRightCorner<3, 1>() / S(0, 0);

    TriangulationProgram tp;
    const Eigen::Vector4d Xhat = (Sinv * Xn).normalized();  // the incumbent in the normalised frame
    // Q_i = s_i·P_i·S with depth 1 at X̂ (DESIGN §2: O(1) numbers; a camera is defined up to scale > 0).
    std::vector<Matrix34d> Q(n);
    tp.cameraScale.resize(n);
    for (int i = 0; i < n; ++i) {
        const Matrix34d PS = P[i] * S;
        tp.cameraScale[i] = 1.0 / PS.row(2).dot(Xhat);
        Q[i] = tp.cameraScale[i] * PS;
    }

    // The reference view (DESIGN §2). In the chart the reference's principal plane is at infinity, and
    // the only point of that plane whose reference residual can be small is the reference centre C_r
    // (P_r·X = 0 there and nowhere else on the plane): the γ-region is bounded iff C_r is outside its
    // closure. C_r strictly behind some other camera j (on the other side of j's principal plane from
    // the point) excludes a neighbourhood of C_r by cheirality, whatever the costs — forward motion
    // with a point near the focus of expansion is exactly the case where the closest camera's centre
    // is in front of all others and has near-zero residual in every view. Rule: among the views whose
    // centre is behind another camera, the one that is most behind, in units of the point's depth:
    // max over r of −min_{j≠r} depth_j(C_r)/depth_j(X). If no centre is behind any camera (or every
    // candidate centre is at infinity), fall back to the view whose centre costs most in the other
    // views (Σ_{j≠r} of the reprojection cost of C_r): C_r is outside the γ-region once that exceeds
    // UB, and the margin only grows as UB decreases.
    {
        int bestBehind = -1, bestCost = 0;
        double behindScore = 0, costScore = -1;
        for (int r = 0; r < n; ++r) {
            const Eigen::Vector4d Cr = Sinv * C[r];
            if (std::abs(Cr[3]) > 1e-12 * Cr.norm()) {
                // Oriented on X̂'s side of the plane at infinity; Q_j·X̂ = 1, so the ratio is Q_j·Ĉ up to
                // a factor common to every r and j.
                const Eigen::Vector4d Chat = Cr * (sigma / Cr[3]);
                double minRatio = kInf;
                for (int j = 0; j < n; ++j)
                    if (j != r)
                        minRatio = std::min(minRatio, Q[j].row(2).dot(Chat));
                if (-minRatio > 1e-12 && -minRatio > behindScore) {
                    behindScore = -minRatio;
                    bestBehind = r;
                }
            }
            double cost = 0;
            for (int j = 0; j < n; ++j)
                if (j != r)
                    cost += signFreeCost(norm, Q[j], uv[j], Cr);
            if (cost > costScore) {
                costScore = cost;
                bestCost = r;
            }
        }
        tp.referenceCentreBehind = bestBehind >= 0;
        tp.reference = tp.referenceCentreBehind ? bestBehind : bestCost;
        if (options.reference >= 0 && options.reference < n)
            tp.reference = options.reference;
    }
    const int ref = tp.reference;

    // The chart: N an orthonormal basis of q⊥ (q the reference's scaled third row), so qᵀ[N | X̂] =
    // (0, 0, 0, 1) because qᵀX̂ = 1; T = S·[N | X̂] and the incumbent is y = 0.
    const Eigen::Vector4d q = Q[ref].row(2).transpose();
    // One Householder reflector H = I − 2vvᵀ/vᵀv mapping q̂ to ∓e₁: H is orthogonal and symmetric, its
    // first column is ∓q̂, so its other three columns are an orthonormal basis of q⊥.
    const Eigen::Vector4d qhat = q.normalized();
    Eigen::Vector4d v = qhat;
    v[0] += qhat[0] >= 0 ? 1.0 : -1.0;
    const Eigen::Matrix4d H = Eigen::Matrix4d::Identity() - (2.0 / v.squaredNorm()) * v * v.transpose();
    const Eigen::Matrix<double, 4, 3> N = H.rightCols<3>();
    Eigen::Matrix4d Tc;
    Tc << N, Xhat;
    tp.T = S * Tc;
    tp.yIncumbent.setZero();

    // UB and γ: residuals at X̂ are Q_i's rows applied to X̂ (every depth is 1 there).
    std::vector<Eigen::Matrix<double, 2, 4>> A(n);
    double ub = 0, imageScale = 1;
    for (int i = 0; i < n; ++i) {
        A[i].row(0) = Q[i].row(0) - uv[i][0] * Q[i].row(2);
        A[i].row(1) = Q[i].row(1) - uv[i][1] * Q[i].row(2);
        ub += residualCost(norm, A[i] * Xhat / Q[i].row(2).dot(Xhat));
        imageScale = std::max(imageScale, uv[i].cwiseAbs().maxCoeff());
    }
    tp.incumbentCost = ub;
    tp.residualFloor = options.residualFloor * imageScale;
    const double gammaRaw = norm == bnb::Norm::L2_L2 ? std::sqrt(ub) : ub;
    tp.residualScale = std::max(gammaRaw, tp.residualFloor);
    tp.costScale = norm == bnb::Norm::L2_L2 ? tp.residualScale * tp.residualScale : tp.residualScale;

    bnb::FractionalProgram& fp = tp.program;
    fp.d = 3;
    fp.norm = norm;
    fp.terms.resize(n);
    for (int i = 0; i < n; ++i) {
        bnb::Term& t = fp.terms[i];
        t.E = (A[i] * N) / tp.residualScale;
        t.e0 = (A[i] * Xhat) / tp.residualScale;
        t.convex = i == ref;
        if (t.convex) {
            // Exactly (0, 1): qᵀN = 0 and qᵀX̂ = 1 by construction, up to rounding.
            t.a = Eigen::VectorXd::Zero(3);
            t.a0 = 1.0;
        } else {
            t.a = (Q[i].row(2) * N).transpose();
            t.a0 = Q[i].row(2).dot(Xhat);
        }
    }
    fp.validate();

    // σ·X₄ ≥ 0 in y: X₄ = T.row(3)·(y, 1).
    tp.w = sigma * tp.T.block<1, 3>(3, 0).transpose();
    tp.w0 = sigma * tp.T(3, 3);
    tp.program.inequalities.push_back({tp.w, tp.w0});
    return tp;
}

Eigen::Vector4d pointFromChart(const TriangulationProgram& tp, const Eigen::Vector3d& y) {
    return tp.T * Eigen::Vector4d(y[0], y[1], y[2], 1.0);
}

bool chartFromPoint(const TriangulationProgram& tp, const Eigen::Vector4d& X, Eigen::Vector3d* y) {
    CV_Assert(y != nullptr);
    const Eigen::Vector4d Z = tp.T.partialPivLu().solve(X);
    // Z = λ·(y, 1) with λ = g_ref(X) = s_ref·P_ref.row(2)·X: the chart holds only λ > 0.
    if (!(Z[3] > 0) || !Z.allFinite())
        return false;
    const Eigen::Vector3d candidate = Z.head<3>() / Z[3];
    if (!candidate.allFinite())
        return false;
    *y = candidate;
    return true;
}

double pixelCost(const TriangulationProgram& tp, const Eigen::Vector3d& y) {
    const Eigen::VectorXd x = y;
    return bnb::cost(tp.program, x) * tp.costScale;
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
