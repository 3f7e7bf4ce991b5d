// Random triangulation scenes and direct reprojection costs shared by the triangulation tests.
#pragma once

#include "test_rng.hpp"

#include "bnb/fractional_program.hpp"
#include "problems/triangulation_program.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace globalopt_test {

using cv::globalopt::bnb::Norm;
using cv::globalopt::problems::Matrix34d;

const Norm kNorms[] = {Norm::L2_L2, Norm::L2_L1, Norm::L1_L1};
constexpr double kInf = std::numeric_limits<double>::infinity();

// K[R|t] with focal f, centre C, looking at `target`.
inline Matrix34d lookAt(const Eigen::Vector3d& C, const Eigen::Vector3d& target, double f,
                 const Eigen::Vector3d& up) {
    const Eigen::Vector3d z = (target - C).normalized();
    const Eigen::Vector3d x = z.cross(up).normalized();
    Eigen::Matrix3d R;
    R.row(0) = x.transpose();
    R.row(1) = z.cross(x).transpose();
    R.row(2) = z.transpose();
    Eigen::Matrix3d K;
    K << f, 0, 320, 0, f, 240, 0, 0, 1;
    Matrix34d P;
    P.leftCols<3>() = K * R;
    P.col(3) = -K * R * C;
    return P;
}

inline Eigen::Vector3d randomUnit(TestRng& rng) {
    return Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
}

struct Scene {
    std::vector<Matrix34d> P;
    std::vector<Eigen::Vector2d> uv;
    Eigen::Vector4d truth;  // (x, 1)
};

inline Eigen::Vector2d project(const Matrix34d& P, const Eigen::Vector4d& X) {
    const Eigen::Vector3d p = P * X;
    return p.head<2>() / p[2];
}

// The centre of P (P·C = 0), unit norm.
inline Eigen::Vector4d centreOf(const Matrix34d& P) {
    Eigen::Matrix4d M;
    M.topRows<3>() = P;
    M.row(3).setZero();
    return Eigen::JacobiSVD<Eigen::Matrix4d>(M, Eigen::ComputeFullV).matrixV().col(3);
}

// n cameras 4–8 units from the origin looking near it (f ≈ 500), a point in [−1, 1]³, `sigma` px noise.
// `offset` moves the whole world (a far-off origin) and then every camera gets a random positive scale.
inline Scene randomScene(TestRng& rng, int n, double sigma, double offset = 0) {
    Scene s;
    const Eigen::Vector3d shift = offset * randomUnit(rng);
    const Eigen::Vector3d x(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    s.truth << x + shift, 1.0;
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d C = randomUnit(rng) * rng.uniform(4, 8);
        const Eigen::Vector3d target(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
        Matrix34d P = lookAt(C + shift, target + shift, rng.uniform(450, 550), randomUnit(rng));
        if (offset != 0)
            P *= std::exp(rng.uniform(-3, 3));
        s.P.push_back(P);
        s.uv.push_back(project(P, s.truth) + sigma * Eigen::Vector2d(rng.normal(), rng.normal()));
    }
    return s;
}

inline double termCost(Norm norm, const Eigen::Vector2d& r) {
    return norm == Norm::L2_L2 ? r.squaredNorm() : norm == Norm::L2_L1 ? r.norm() : r.lpNorm<1>();
}

// The reprojection cost straight from the cameras; +inf if X is not in front of some camera.
inline double directCost(const Scene& s, const Eigen::Vector4d& X, Norm norm) {
    double total = 0;
    for (size_t i = 0; i < s.P.size(); ++i) {
        if (!(s.P[i].row(2).dot(X) > 0))
            return kInf;
        total += termCost(norm, project(s.P[i], X) - s.uv[i]);
    }
    return total;
}

inline void expectThrowNaming(const std::function<void()>& f, const std::string& name) {
    try {
        f();
        ADD_FAILURE() << "no exception; expected one naming '" << name << "'";
    } catch (const cv::Exception& e) {
        EXPECT_NE(e.err.find(name), std::string::npos) << "message: " << e.err;
    }
}

}  // namespace globalopt_test
