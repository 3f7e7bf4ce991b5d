// The fractional program of DESIGN.md §2, in the branch-and-bound core's terms: unknowns
// x ∈ R^d and terms i with an affine numerator vector e_i(x) = E_i x + e0_i and an affine
// denominator g_i(x) = a_iᵀx + a0_i. Nothing here knows about cameras; the problem
// formulations build these terms (and do the normalisation and scaling of §2).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace cv {
namespace globalopt {
namespace bnb {

/// The cost, with the values of cv::globalopt::ErrorNorm (§2's table).
enum class Norm {
    L2_L2 = 0,  ///< Σ ‖e‖²/g²,  f = ‖e‖²/g
    L2_L1 = 1,  ///< Σ ‖e‖/g,    f = ‖e‖
    L1_L1 = 2,  ///< Σ ‖e‖₁/g,   f = ‖e‖₁
};

struct Term {
    Eigen::MatrixXd E;   ///< m×d
    Eigen::VectorXd e0;  ///< m
    Eigen::VectorXd a;   ///< d (ignored when convex)
    double a0 = 1;
    /// The term's ratio is taken with g ≡ 1 (the normalised reference term of §2): its cost is
    /// f(e) = ‖e‖², ‖e‖ or ‖e‖₁ directly, and it needs no envelope.
    bool convex = false;
};

/// A linear side constraint aᵀx + a0 ≥ 0 of the domain (e.g. triangulation's X₄ ≥ 0, §2).
struct Inequality {
    Eigen::VectorXd a;  ///< d
    double a0 = 0;
};

struct FractionalProgram {
    int d = 0;  ///< number of unknowns
    Norm norm = Norm::L2_L2;
    std::vector<Term> terms;
    /// Part of the domain: the cost is +inf where one is violated; every relaxation keeps them.
    std::vector<Inequality> inequalities;

    int numTerms() const { return static_cast<int>(terms.size()); }
    /// Throws cv::Exception naming the bad term/field: sizes, non-finite numbers, d < 1.
    void validate() const;
};

/// Every inequality holds at x (aᵀx + a0 ≥ 0; false for NaN).
bool satisfiesInequalities(const FractionalProgram& program, const Eigen::VectorXd& x);

/// e_i(x), and g_i(x) (1 for a convex term).
Eigen::VectorXd numerator(const Term& term, const Eigen::VectorXd& x);
double denominator(const Term& term, const Eigen::VectorXd& x);

/// f(e, g) of §2's table: ‖e‖²/g (L2_L2, g = 1 for a convex term), ‖e‖ or ‖e‖₁.
double fValue(Norm norm, const Eigen::VectorXd& e, double g);

/// The true cost Σ_i f_i/g_i at x; +inf if some non-convex term has g_i(x) ≤ 0 or an inequality
/// is violated (aᵀx + a0 < 0).
double cost(const FractionalProgram& program, const Eigen::VectorXd& x);

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
