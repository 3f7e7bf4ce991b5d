#include "problem.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace cv {
namespace globalopt {
namespace conic {

int Cones::rows() const {
    int r = nonneg;
    for (int d : soc) r += d;
    for (int d : rsoc) r += d;
    return r;
}

int Cones::degree() const { return nonneg + static_cast<int>(soc.size() + rsoc.size()); }

namespace {

/// Throws the message made of the parts (each streamed as is). The stream is only made here: making
/// one costs more than checking a small problem.
template <typename... Parts>
[[noreturn]] void badArg(const Parts&... parts) {
    std::ostringstream os;
    (os << ... << parts);
    CV_Error(cv::Error::StsBadArg, "conic::Problem: " + os.str());
}

void requireFinite(const char* name, const double* v, Eigen::Index n) {
    for (Eigen::Index i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) badArg(name, " has a non-finite value ", v[i], " at index ", i);
}

void requireFinite(const char* name, const SparseMatrix& M) {
    // InnerIterator: also right for uncompressed matrices (filled with insert()).
    for (int j = 0; j < M.outerSize(); ++j)
        for (SparseMatrix::InnerIterator it(M, j); it; ++it)
            if (!std::isfinite(it.value()))
                badArg(name, " has a non-finite value ", it.value(), " at (", it.row(), ", ", it.col(), ")");
}

}  // namespace

void Problem::validate() const {
    const Eigen::Index n = c.size();
    if (cones.nonneg < 0) badArg("cones.nonneg must be >= 0, got ", cones.nonneg);
    for (size_t k = 0; k < cones.soc.size(); ++k)
        if (cones.soc[k] < 1)
            badArg("cones.soc[", k, "] (a second-order cone size) must be >= 1, got ", cones.soc[k]);
    for (size_t k = 0; k < cones.rsoc.size(); ++k)
        if (cones.rsoc[k] < 3) badArg("cones.rsoc[", k, "] (a rotated cone size) must be >= 3, got ", cones.rsoc[k]);
    if (A.rows() != b.size()) badArg("A has ", A.rows(), " rows but b has ", b.size(), " entries");
    if (A.rows() > 0 && A.cols() != n) badArg("A has ", A.cols(), " columns but c has ", n, " entries");
    if (G.rows() != h.size()) badArg("G has ", G.rows(), " rows but h has ", h.size(), " entries");
    if (G.cols() != n) badArg("G has ", G.cols(), " columns but c has ", n, " entries");
    if (cones.rows() != h.size())
        badArg("the cones cover ", cones.rows(), " rows (nonneg ", cones.nonneg, ", ", cones.soc.size(),
               " second-order, ", cones.rsoc.size(), " rotated) but G and h have ", h.size());
    if (xlo.size() != 0 && xlo.size() != n) badArg("xlo has ", xlo.size(), " entries, expected 0 or ", n);
    if (xhi.size() != 0 && xhi.size() != n) badArg("xhi has ", xhi.size(), " entries, expected 0 or ", n);
    requireFinite("c", c.data(), c.size());
    requireFinite("b", b.data(), b.size());
    requireFinite("h", h.data(), h.size());
    requireFinite("A", A);
    requireFinite("G", G);
    for (Eigen::Index j = 0; j < xlo.size(); ++j)
        if (std::isnan(xlo[j]) || xlo[j] == std::numeric_limits<double>::infinity())
            badArg("xlo[", j, "] must be a number or -inf, got ", xlo[j]);
    for (Eigen::Index j = 0; j < xhi.size(); ++j)
        if (std::isnan(xhi[j]) || xhi[j] == -std::numeric_limits<double>::infinity())
            badArg("xhi[", j, "] must be a number or +inf, got ", xhi[j]);
    if (xlo.size() == n && xhi.size() == n)
        for (Eigen::Index j = 0; j < n; ++j)
            if (xlo[j] > xhi[j]) badArg("xlo[", j, "] = ", xlo[j], " > xhi[", j, "] = ", xhi[j]);
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
