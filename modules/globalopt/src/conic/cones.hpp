// The symmetric cones the interior-point method works in: the non-negative orthant and the
// second-order cone. (Rotated cones are mapped onto second-order cones before the solve, see
// rotated_cone.hpp.) Every operation works on one long vector laid out as the rows of G.
//
// Nesterov–Todd scaling (ECOS, Domahidi et al. 2013; Clarabel): for s, z in the interior there is
// W = Wᵀ ≻ 0 with W z = W⁻¹ s = λ. Orthant: W = diag(√(s/z)). SOC: W = η·W̄,
// W̄ = [w̄₀ w̄₁ᵀ; w̄₁ I + w̄₁w̄₁ᵀ/(1+w̄₀)], w̄ of unit Lorentz norm, built from the normalised
// s̄ = s/√det s and z̄ = z/√det z (DESIGN.md §7: normalised vectors, det as (a−‖b‖)(a+‖b‖)).
#pragma once

#include "problem.hpp"

#include <vector>

namespace cv {
namespace globalopt {
namespace conic {

class ConeSet {
public:
    ConeSet() = default;
    ConeSet(int nonneg, const std::vector<int>& socSizes);
    /// Whether this is the cone set the constructor would build from these arguments.
    bool hasShape(int nonneg, const std::vector<int>& socSizes) const {
        return nonneg == nonneg_ && socSizes == socSize_;
    }

    int rows() const { return rows_; }
    int degree() const { return nonneg_ + static_cast<int>(socStart_.size()); }
    int nonneg() const { return nonneg_; }
    int numSoc() const { return static_cast<int>(socStart_.size()); }
    int socStart(int k) const { return socStart_[k]; }
    int socSize(int k) const { return socSize_[k]; }

    /// u ← e (the identity element: 1 on the orthant, (1, 0, …, 0) on every SOC).
    void setIdentity(double* u) const;
    /// The largest α with u − α·e ∉ int K, i.e. −(min eigenvalue of u): positive when u ∉ int K.
    double maxViolation(const double* u) const;
    /// u ← u + α·e.
    void shift(double* u, double alpha) const;

    /// Computes the NT scaling at (s, z) ∈ int K × int K and λ = W z. False if s or z left the cone.
    bool updateScaling(const double* s, const double* z);
    /// out ← W v, W⁻¹ v (out may not alias v).
    void applyW(const double* v, double* out) const;
    void applyWinv(const double* v, double* out) const;
    /// out ← W² v.
    void applyW2(const double* v, double* out) const;
    /// kx[*pos++] ← the upper triangle, row by row (a ≤ b), of the block −(W² + δI) of each SOC
    /// in turn: d(d+1)/2 values each, the KKT system's.
    void socKktBlocks(double delta, const int* pos, double* kx) const;
    /// W² on orthant row i.
    double orthantW2(int i) const { return w_[i] * w_[i]; }
    const std::vector<double>& lambda() const { return lambda_; }

    /// Jordan product out ← u ∘ v; inverse product out ← u \ v (solves u ∘ out = v, u ∈ int K).
    void product(const double* u, const double* v, double* out) const;
    void inverseProduct(const double* u, const double* v, double* out) const;

    /// Largest α ∈ [0, alphaMax] with s + α·ds ∈ K and z + α·dz ∈ K, for the s, z of the last
    /// updateScaling (whose determinants it reuses).
    double stepLength(const double* s, const double* ds, const double* z, const double* dz,
                      double alphaMax) const;
    /// True if u is in the interior of K (strictly).
    bool interior(const double* u) const;

private:
    // The SOCs grouped by size, each group in the cones' order; sizes 3 and 4 go to
    // cone_kernels.hpp a group at a time. The operations are cone by cone, so the grouping
    // changes no bit (nor does it stepLength's minimum, whose candidates are never NaN).
    struct SocGroup {
        int size, begin, end;  // cones socOrder_[begin … end − 1]
    };
    /// fixed(D, list) for each group of size D = 3 or 4 (D a std::integral_constant), generic(k)
    /// for each cone k of the other groups; stops at the first false either returns and is then
    /// false (a callable returning nothing counts as true).
    template <class Fixed, class Generic>
    bool allGroups(Fixed&& fixed, Generic&& generic) const;

    int nonneg_ = 0;
    int rows_ = 0;
    std::vector<int> socStart_, socSize_;
    std::vector<int> socOrder_;
    std::vector<SocGroup> socGroups_;
    std::vector<int> socEntry_;  // cone k's first entry in socKktBlocks's order
    // Scaling: orthant w_i (first nonneg_ entries); SOC k: eta_[k] and w̄ stored at its rows in w_.
    std::vector<double> w_;
    std::vector<double> eta_;
    std::vector<double> sDet_, zDet_;  // det s, det z per SOC at the last updateScaling
    std::vector<double> lambda_;
};

/// a₀² − ‖a₁‖² computed as (a₀ − ‖a₁‖)(a₀ + ‖a₁‖) for accuracy near the boundary.
double lorentzDet(const double* a, int d);

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
