#include "bnb/fractional_program.hpp"

#include <opencv2/core.hpp>
#include <opencv2/globalopt/params.hpp>

#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {
namespace bnb {

static_assert(static_cast<int>(Norm::L2_L2) == NORM_L2_L2 && static_cast<int>(Norm::L2_L1) == NORM_L2_L1 &&
                  static_cast<int>(Norm::L1_L1) == NORM_L1_L1,
              "bnb::Norm must match cv::globalopt::ErrorNorm");

void FractionalProgram::validate() const {
    if (d < 1)
        CV_Error(Error::StsBadArg, cv::format("program.d must be >= 1, got %d", d));
    if (norm != Norm::L2_L2 && norm != Norm::L2_L1 && norm != Norm::L1_L1)
        CV_Error(Error::StsBadArg,
                 cv::format("program.norm is not a Norm value (%d)", static_cast<int>(norm)));
    if (terms.empty())
        CV_Error(Error::StsBadArg, "program.terms is empty");
    for (int i = 0; i < numTerms(); ++i) {
        const Term& t = terms[i];
        if (t.E.cols() != d || t.E.rows() < 1 || t.e0.size() != t.E.rows())
            CV_Error(
                Error::StsBadArg,
                cv::format("program.terms[%d]: E must be m×%d (m ≥ 1) and e0 of size m, got E %dx%d, e0 %d",
                           i, d, int(t.E.rows()), int(t.E.cols()), int(t.e0.size())));
        if (!t.convex && t.a.size() != d)
            CV_Error(Error::StsBadArg,
                     cv::format("program.terms[%d].a must have size %d, got %d", i, d, int(t.a.size())));
        if (!t.E.allFinite() || !t.e0.allFinite() ||
            (!t.convex && (!t.a.allFinite() || !std::isfinite(t.a0))))
            CV_Error(Error::StsBadArg, cv::format("program.terms[%d] has a non-finite entry", i));
    }
    for (size_t k = 0; k < inequalities.size(); ++k) {
        const Inequality& q = inequalities[k];
        if (q.a.size() != d || !q.a.allFinite() || !std::isfinite(q.a0))
            CV_Error(Error::StsBadArg,
                     cv::format("program.inequalities[%d] must have a finite a of size %d and a finite a0",
                                int(k), d));
    }
}

bool satisfiesInequalities(const FractionalProgram& program, const Eigen::VectorXd& x) {
    for (const Inequality& q : program.inequalities) {
        double v = q.a0;
        for (int c = 0; c < x.size(); ++c)
            v += q.a[c] * x[c];
        if (!(v >= 0))
            return false;
    }
    return true;
}

Eigen::VectorXd numerator(const Term& term, const Eigen::VectorXd& x) {
    return term.E * x + term.e0;
}

// Plain loops below: GCC 12 with AVX-512 warns (falsely, -Wmaybe-uninitialized) inside Eigen's
// dynamic-size reductions (dot, squaredNorm, lpNorm).
double denominator(const Term& term, const Eigen::VectorXd& x) {
    if (term.convex)
        return 1.0;
    double g = term.a0;
    for (int c = 0; c < x.size(); ++c)
        g += term.a[c] * x[c];
    return g;
}

double fValue(Norm norm, const Eigen::VectorXd& e, double g) {
    double sq = 0, l1 = 0;
    for (int j = 0; j < e.size(); ++j) {
        sq += e[j] * e[j];
        l1 += std::abs(e[j]);
    }
    switch (norm) {
    case Norm::L2_L2:
        return sq / g;
    case Norm::L2_L1:
        return std::sqrt(sq);
    case Norm::L1_L1:
        return l1;
    }
    return std::numeric_limits<double>::quiet_NaN();
}

double cost(const FractionalProgram& program, const Eigen::VectorXd& x) {
    CV_Assert(x.size() == program.d);
    if (!satisfiesInequalities(program, x))
        return std::numeric_limits<double>::infinity();
    double total = 0;
    for (const Term& t : program.terms) {
        const double g = denominator(t, x);
        if (g <= 0)
            return std::numeric_limits<double>::infinity();
        total += fValue(program.norm, numerator(t, x), g) / g;
    }
    return total;
}

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
