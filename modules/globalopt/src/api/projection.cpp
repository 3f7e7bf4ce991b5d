// estimateProjectionGlobal and findHomographyGlobal (include/opencv2/globalopt/projection.hpp).
#include "opencv2/globalopt/projection.hpp"

#include "api/point_arrays.hpp"
#include "api/report_fill.hpp"
#include "problems/estimate_projection.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <limits>

namespace cv {
namespace globalopt {

namespace {

Mat toMat(const Eigen::MatrixXd& H) {
    Mat out(static_cast<int>(H.rows()), static_cast<int>(H.cols()), CV_64F);
    for (int r = 0; r < out.rows; ++r)
        for (int c = 0; c < out.cols; ++c)
            out.at<double>(r, c) = H(r, c);
    return out;
}

}  // namespace

Mat estimateProjectionGlobal(InputArray src, InputArray dst, const Params& params, Report& report) {
    std::string why;
    if (!params.isValid(&why))
        CV_Error(Error::StsBadArg, why);
    const Eigen::MatrixXd S = pointRows(src, "src"), D = pointRows(dst, "dst");
    if (S.rows() != D.rows())
        CV_Error(Error::StsBadArg, cv::format("src and dst must hold the same number of points, got %d and %d",
                                              int(S.rows()), int(D.rows())));
    const problems::ProjectionSolution s = problems::estimateProjection(S, D, params);
    fillReport(s, report);
    return s.H.size() ? toMat(s.H) : Mat();
}

Mat findHomographyGlobal(InputArray srcPoints, InputArray dstPoints, int method, double ransacReprojThreshold,
                         OutputArray mask, int maxIters, double confidence, const Params& params, Report& report) {
    std::string why;
    if (!params.isValid(&why))
        CV_Error(Error::StsBadArg, why);
    const Eigen::MatrixXd S = pointRows(srcPoints, "srcPoints"), D = pointRows(dstPoints, "dstPoints");
    if (S.cols() != 2 || D.cols() != 2)
        CV_Error(Error::StsBadArg, cv::format("srcPoints and dstPoints must be 2-D points, got %d and %d coordinates",
                                              int(S.cols()), int(D.cols())));
    if (S.rows() != D.rows())
        CV_Error(Error::StsBadArg, cv::format("srcPoints and dstPoints must hold the same number of points, got %d and %d",
                                              int(S.rows()), int(D.rows())));
    const int N = static_cast<int>(S.rows());
    if (N < 4)  // cv::findHomography raises too, whatever the method
        CV_Error(Error::StsBadArg, cv::format("srcPoints must hold at least 4 points, got %d", N));
    Mat inliers(N, 1, CV_8U, Scalar(1));
    report = Report();
    if (method != 0) {
        Mat s32, d32;
        srcPoints.getMat().convertTo(s32, CV_32F);
        dstPoints.getMat().convertTo(d32, CV_32F);
        const Mat H0 = cv::findHomography(s32.reshape(2, N), d32.reshape(2, N), method, ransacReprojThreshold,
                                          inliers, maxIters, confidence);
        if (H0.empty()) {
            report.message = "cv::findHomography found no model";
            if (mask.needed())
                inliers.copyTo(mask);
            return Mat();
        }
    }
    std::vector<int> use;
    for (int i = 0; i < N; ++i)
        if (inliers.at<uchar>(i))
            use.push_back(i);
    Eigen::MatrixXd Si(use.size(), 2), Di(use.size(), 2);
    for (size_t k = 0; k < use.size(); ++k) {
        Si.row(k) = S.row(use[k]);
        Di.row(k) = D.row(use[k]);
    }
    if (use.size() < 4) {
        report.message = "fewer than 4 inliers";
        if (mask.needed())
            Mat(N, 1, CV_8U, Scalar(0)).copyTo(mask);
        return Mat();
    }
    const problems::ProjectionSolution s = problems::estimateProjection(Si, Di, params);
    fillReport(s, report);
    if (!s.H.size()) {  // as cv::findHomography: an empty H comes with an all-zero mask
        if (mask.needed())
            Mat(N, 1, CV_8U, Scalar(0)).copyTo(mask);
        return Mat();
    }
    if (mask.needed())
        inliers.copyTo(mask);
    Mat H = toMat(s.H);
    const double h22 = H.at<double>(2, 2);
    if (std::abs(h22) > 1e-12 * cv::norm(H))
        H /= h22;
    return H;
}

Mat findHomographyGlobal(InputArray srcPoints, InputArray dstPoints, int method, double ransacReprojThreshold,
                         OutputArray mask, int maxIters, double confidence, const Params& params) {
    Report report;
    return findHomographyGlobal(srcPoints, dstPoints, method, ransacReprojThreshold, mask, maxIters, confidence,
                                params, report);
}

}  // namespace globalopt
}  // namespace cv
