// solvePnPGlobal (include/opencv2/globalopt/pnp.hpp).
#include "opencv2/globalopt/pnp.hpp"

#include "api/report_fill.hpp"
#include "problems/pnp.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace cv {
namespace globalopt {

namespace {

// N×k points (N×k one channel, or N×1 / 1×N with k channels), CV_32F/CV_64F → N×k CV_64F.
Mat pointMat(InputArray a, int k, const char* name) {
    Mat m = a.getMat();
    if (m.empty())
        CV_Error(Error::StsBadArg, cv::format("%s is empty", name));
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error(Error::StsBadArg, cv::format("%s must be CV_32F or CV_64F, got depth %d", name, m.depth()));
    if (m.channels() == k && (m.rows == 1 || m.cols == 1))
        m = m.reshape(1, static_cast<int>(m.total()));
    else if (m.channels() != 1 || m.cols != k)
        CV_Error(Error::StsBadArg, cv::format("%s must be Nx%d, 1xNx%d or Nx1x%d, got %dx%d with %d channel(s)", name,
                                              k, k, k, m.rows, m.cols, m.channels()));
    Mat d;
    m.convertTo(d, CV_64F);
    if (!cv::checkRange(d))
        CV_Error(Error::StsBadArg, cv::format("%s has a non-finite entry", name));
    return d;
}

}  // namespace

bool solvePnPGlobal(InputArray objectPoints, InputArray imagePoints, InputArray cameraMatrix, InputArray distCoeffs,
                    OutputArray rvec, OutputArray tvec, const Params& params, Report& report) {
    std::string why;
    if (!params.isValid(&why))
        CV_Error(Error::StsBadArg, why);
    const Mat X = pointMat(objectPoints, 3, "objectPoints"), u = pointMat(imagePoints, 2, "imagePoints");
    if (X.rows != u.rows)
        CV_Error(Error::StsBadArg, cv::format("objectPoints and imagePoints must hold the same number of points, got "
                                              "%d and %d", X.rows, u.rows));
    if (X.rows < 4)
        CV_Error(Error::StsBadArg, cv::format("objectPoints must hold at least 4 points, got %d", X.rows));
    Mat K = cameraMatrix.getMat();
    if (K.rows != 3 || K.cols != 3 || K.channels() != 1)
        CV_Error(Error::StsBadArg, cv::format("cameraMatrix must be 3x3, got %dx%d", K.rows, K.cols));
    K.convertTo(K, CV_64F);
    if (!cv::checkRange(K) || K.at<double>(2, 0) != 0 || K.at<double>(2, 1) != 0 || K.at<double>(2, 2) != 1 ||
        K.at<double>(1, 0) != 0 || !(K.at<double>(0, 0) > 0) || !(K.at<double>(1, 1) > 0))
        CV_Error(Error::StsBadArg, "cameraMatrix must be finite, upper triangular with positive focal lengths and "
                                   "third row (0, 0, 1)");
    Mat normalised;
    cv::undistortPoints(u.reshape(2, u.rows), normalised, K, distCoeffs);
    normalised = normalised.reshape(1, u.rows);
    Eigen::MatrixXd Xe(X.rows, 3), me(X.rows, 2);
    for (int j = 0; j < X.rows; ++j) {
        for (int c = 0; c < 3; ++c)
            Xe(j, c) = X.at<double>(j, c);
        for (int c = 0; c < 2; ++c)
            me(j, c) = normalised.at<double>(j, c);
    }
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
