#include "problems/projection_program.hpp"

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace problems {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

// Hartley normalisation of N points in R^k: T·(p, 1) has centroid 0 and mean distance √k.
Eigen::MatrixXd normaliser(const Eigen::MatrixXd& p) {
    const int k = static_cast<int>(p.cols());
    const Eigen::RowVectorXd c = p.colwise().mean();
    double mean = 0;
    for (int i = 0; i < p.rows(); ++i)
        mean += (p.row(i) - c).norm();
    mean /= std::max<Eigen::Index>(1, p.rows());
    const double s = mean > 0 ? std::sqrt(double(k)) / mean : 1.0;
    Eigen::MatrixXd T = Eigen::MatrixXd::Identity(k + 1, k + 1);
    T.topLeftCorner(k, k) *= s;
    T.topRightCorner(k, 1) = -s * c.transpose();
    return T;
}

}  // namespace

ProjectionFrame makeProjectionFrame(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst) {
    const int N = static_cast<int>(src.rows()), n = static_cast<int>(src.cols()), m = static_cast<int>(dst.cols());
    if (N < 2 || dst.rows() != N)
        CV_Error(Error::StsBadArg, cv::format("src and dst must hold the same number N ≥ 2 of points, got %d and %d",
                                              N, int(dst.rows())));
    if (m < 1 || n < m)
        CV_Error(Error::StsBadArg, cv::format("the source dimension n (src columns, %d) must be ≥ the target "
                                              "dimension m (dst columns, %d) ≥ 1", n, m));
    if (!src.allFinite())
        CV_Error(Error::StsBadArg, "src has a non-finite entry");
    if (!dst.allFinite())
        CV_Error(Error::StsBadArg, "dst has a non-finite entry");
    ProjectionFrame f;
    f.n = n;
    f.m = m;
    const Eigen::MatrixXd Ts = normaliser(src);
    f.B = normaliser(dst);
    f.targetScale = f.B(0, 0);
    Eigen::MatrixXd Xn(N, n), Yn(N, m);
    for (int i = 0; i < N; ++i) {
        Xn.row(i) = (Ts.topLeftCorner(n, n) * src.row(i).transpose() + Ts.topRightCorner(n, 1)).transpose();
        Yn.row(i) = (f.B.topLeftCorner(m, m) * dst.row(i).transpose() + f.B.topRightCorner(m, 1)).transpose();
    }
    // The reference: nearest the centroid (the origin of the normalised frame), so depths vary about it
    // symmetrically.
    Xn.rowwise().squaredNorm().minCoeff(&f.reference);
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n + 1, n + 1);
    S.topRightCorner(n, 1) = -Xn.row(f.reference).transpose();
    f.A = S * Ts;
    f.Xs.resize(N, n + 1);
    for (int i = 0; i < N; ++i) {
        f.Xs.row(i).head(n) = Xn.row(i) - Xn.row(f.reference);
        f.Xs(i, n) = 1.0;
    }
    f.Yn = Yn;
    return f;
}

Eigen::MatrixXd frameMatrix(const ProjectionFrame& f, const Eigen::VectorXd& x) {
    Eigen::MatrixXd H(f.m + 1, f.n + 1);
    for (int r = 0, k = 0; r <= f.m; ++r)
        for (int c = 0; c <= f.n; ++c)
            H(r, c) = (r == f.m && c == f.n) ? 1.0 : x[k++];
    return H;
}

bool unknownsFromMatrix(const ProjectionFrame& f, const Eigen::MatrixXd& H, Eigen::VectorXd* x) {
    const Eigen::MatrixXd Hf = f.B * H * f.A.inverse();
    const double w = Hf(f.m, f.n);
    if (!(w > 0) || !Hf.allFinite())
        return false;
    x->resize(f.numUnknowns());
    for (int r = 0, k = 0; r <= f.m; ++r)
        for (int c = 0; c <= f.n; ++c)
            if (!(r == f.m && c == f.n))
                (*x)[k++] = Hf(r, c) / w;
    return true;
}

Eigen::MatrixXd callerMatrix(const ProjectionFrame& f, const Eigen::VectorXd& x) {
    Eigen::MatrixXd H = f.B.inverse() * frameMatrix(f, x) * f.A;
    return H / H.norm();  // positive multiple: depths keep their sign
}

bnb::FractionalProgram frameProgram(const ProjectionFrame& f, bnb::Norm norm, double residualScale) {
    const int N = static_cast<int>(f.Xs.rows()), n = f.n, m = f.m, d = f.numUnknowns();
    bnb::FractionalProgram P;
    P.d = d;
    P.norm = norm;
    P.terms.resize(N);
    const int g0 = m * (n + 1);  // first unknown of the last row
    for (int i = 0; i < N; ++i) {
        bnb::Term& t = P.terms[i];
        t.convex = i == f.reference;
        t.a = Eigen::VectorXd::Zero(d);
        for (int c = 0; c < n; ++c)
            t.a[g0 + c] = f.Xs(i, c);
        t.a0 = 1.0;
        t.E = Eigen::MatrixXd::Zero(m, d);
        t.e0.resize(m);
        for (int k = 0; k < m; ++k) {
            for (int c = 0; c <= n; ++c)
                t.E(k, k * (n + 1) + c) = f.Xs(i, c);
            t.E.row(k) -= f.Yn(i, k) * t.a.transpose();
            t.e0[k] = -f.Yn(i, k);  // −y·(last entry of the last row, ≡ 1)
        }
        if (t.convex) {  // X_ref = 0: g ≡ 1 exactly
            t.a.setZero();
        }
        t.E /= residualScale;
        t.e0 /= residualScale;
    }
    return P;
}

double callerCost(const ProjectionFrame& f, bnb::Norm norm, const Eigen::VectorXd& x) {
    const bnb::FractionalProgram P = frameProgram(f, norm);
    const double c = bnb::cost(P, x);
    // Normalised residuals are targetScale × pixel ones; the L2_L2 cost scales by its square.
    return norm == bnb::Norm::L2_L2 ? c / (f.targetScale * f.targetScale) : c / f.targetScale;
}

ProjectionProgram buildProjectionProgram(const ProjectionFrame& f, bnb::Norm norm, const Eigen::VectorXd& x0,
                                         double floor) {
    ProjectionProgram pp;
    pp.frame = f;
    pp.xIncumbent = x0;
    const bnb::FractionalProgram unit = frameProgram(f, norm);
    const double ub = bnb::cost(unit, x0);
    if (!std::isfinite(ub))
        CV_Error(Error::StsBadArg, "the incumbent must give every point a positive depth");
    const double gammaRaw = norm == bnb::Norm::L2_L2 ? std::sqrt(ub) : ub;
    pp.residualScale = std::max(gammaRaw, floor * (1.0 + f.Yn.cwiseAbs().maxCoeff()));
    pp.program = frameProgram(f, norm, pp.residualScale);
    // program cost × residualScale^q = normalised cost; ÷ targetScale^q = caller's.
    const double unitToCaller = pp.residualScale / f.targetScale;
    pp.costScale = norm == bnb::Norm::L2_L2 ? unitToCaller * unitToCaller : unitToCaller;
    return pp;
}

Eigen::MatrixXd frameDLT(const ProjectionFrame& f, int* nullity) {
    const int N = static_cast<int>(f.Xs.rows()), n = f.n, m = f.m, D = (m + 1) * (n + 1);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N * m, D);
    for (int i = 0; i < N; ++i)
        for (int k = 0; k < m; ++k) {
            for (int c = 0; c <= n; ++c) {
                M(i * m + k, k * (n + 1) + c) = f.Xs(i, c);
                M(i * m + k, m * (n + 1) + c) = -f.Yn(i, k) * f.Xs(i, c);
            }
        }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullV);
    const Eigen::VectorXd h = svd.matrixV().col(D - 1);
    if (nullity) {
        const Eigen::VectorXd& sv = svd.singularValues();
        // Rows may be fewer than unknowns (the minimal case): missing singular values count as zero.
        int z = D - static_cast<int>(sv.size());
        for (int k = 0; k < sv.size(); ++k)
            z += sv[k] <= 1e-9 * sv[0];
        *nullity = z;
    }
    Eigen::MatrixXd H(m + 1, n + 1);
    for (int r = 0; r <= m; ++r)
        H.row(r) = h.segment(r * (n + 1), n + 1).transpose();
    int positive = 0;
    for (int i = 0; i < N; ++i)
        positive += H.row(m).dot(f.Xs.row(i)) > 0;
    if (2 * positive < N)
        H = -H;
    return H;
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
