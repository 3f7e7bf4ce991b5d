#include "api/point_arrays.hpp"

namespace cv {
namespace globalopt {

Eigen::MatrixXd pointRows(InputArray a, const char* name, int k) {
    Mat m = a.getMat();
    if (m.empty())
        CV_Error(Error::StsBadArg, cv::format("%s is empty", name));
    if (m.depth() != CV_32F && m.depth() != CV_64F)
        CV_Error(Error::StsBadArg, cv::format("%s must be CV_32F or CV_64F, got depth %d", name, m.depth()));
    const bool multi = m.channels() > 1 && m.dims == 2 && (m.rows == 1 || m.cols == 1);
    const bool single = m.channels() == 1 && m.dims == 2;
    if (!(multi || single) || (k > 0 && (multi ? m.channels() : m.cols) != k)) {
        if (k > 0)
            CV_Error(Error::StsBadArg, cv::format("%s must be Nx%d, 1xNx%d or Nx1x%d, got %dx%d with %d channel(s)",
                                                  name, k, k, k, m.rows, m.cols, m.channels()));
        CV_Error(Error::StsBadArg, cv::format("%s must be NxK, Nx1xK or 1xNxK (a multi-channel array Nx1 or 1xN)",
                                              name));
    }
    if (multi)
        m = m.reshape(1, static_cast<int>(m.total()));
    Mat d;
    m.convertTo(d, CV_64F);
    Eigen::MatrixXd out(d.rows, d.cols);
    for (int r = 0; r < d.rows; ++r)
        for (int c = 0; c < d.cols; ++c)
            out(r, c) = d.at<double>(r, c);
    if (!out.allFinite())
        CV_Error(Error::StsBadArg, cv::format("%s has a non-finite entry", name));
    return out;
}

}  // namespace globalopt
}  // namespace cv
