// solvePnPGlobal (include/opencv2/globalopt/pnp.hpp).
#include "opencv2/globalopt/pnp.hpp"

#include "api/point_arrays.hpp"
#include "api/report_fill.hpp"
#include "problems/pnp.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace cv {
namespace globalopt {


bool solvePnPGlobal(InputArray objectPoints, InputArray imagePoints, InputArray cameraMatrix, InputArray distCoeffs,
                    OutputArray rvec, OutputArray tvec, const Params& params, Report& report) {
    std::string why;
    if (!params.isValid(&why))
        CV_Error(Error::StsBadArg, why);
    const Eigen::MatrixXd Xe = pointRows(objectPoints, "objectPoints", 3), ue = pointRows(imagePoints, "imagePoints", 2);
    const int N = static_cast<int>(Xe.rows());
    if (ue.rows() != N)
        CV_Error(Error::StsBadArg, cv::format("objectPoints and imagePoints must hold the same number of points, got "
                                              "%d and %d", N, int(ue.rows())));
    if (N < 4)
        CV_Error(Error::StsBadArg, cv::format("objectPoints must hold at least 4 points, got %d", N));
    Mat K = cameraMatrix.getMat();
    if (K.rows != 3 || K.cols != 3 || K.channels() != 1)
        CV_Error(Error::StsBadArg, cv::format("cameraMatrix must be 3x3, got %dx%d", K.rows, K.cols));
    K.convertTo(K, CV_64F);
    if (!cv::checkRange(K) || K.at<double>(2, 0) != 0 || K.at<double>(2, 1) != 0 || K.at<double>(2, 2) != 1 ||
        K.at<double>(1, 0) != 0 || !(K.at<double>(0, 0) > 0) || !(K.at<double>(1, 1) > 0))
        CV_Error(Error::StsBadArg, "cameraMatrix must be finite, upper triangular with positive focal lengths and "
                                   "third row (0, 0, 1)");
    Mat u(N, 1, CV_64FC2), normalised;
    for (int j = 0; j < N; ++j)
        u.at<Vec2d>(j) = Vec2d(ue(j, 0), ue(j, 1));
    cv::undistortPoints(u, normalised, K, distCoeffs);
    Eigen::MatrixXd me(N, 2);
    for (int j = 0; j < N; ++j)
        me.row(j) << normalised.at<Vec2d>(j)[0], normalised.at<Vec2d>(j)[1];
    Eigen::Matrix2d A;
    A << K.at<double>(0, 0), K.at<double>(0, 1), 0, K.at<double>(1, 1);
    const problems::PoseSolution s = problems::solvePose(Xe, me, A, params);
    fillReport(s, report);
    if (!std::isfinite(s.cost))
        return false;
    Mat R(3, 3, CV_64F), rv;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            R.at<double>(r, c) = s.R(r, c);
    cv::Rodrigues(R, rv);
    rv.copyTo(rvec);
    Mat(3, 1, CV_64F, const_cast<double*>(s.t.data())).clone().copyTo(tvec);
    return true;
}

}  // namespace globalopt
}  // namespace cv
