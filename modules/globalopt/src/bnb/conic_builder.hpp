// Assembles a conic::Problem from named variables and affine rows, in the solver's cone order
// (orthant rows, then second-order blocks, then rotated blocks), and remembers which numbers of
// h, G and c depend on the node box, so that a branch and bound can push a child's numbers into
// a Solver set up once (Solver::updateH / updateGValues / updateC, DESIGN.md §7: "the symbolic
// analysis depends only on the problem's shape").
#pragma once

#include "conic/problem.hpp"

#include <vector>

namespace cv {
namespace globalopt {
namespace bnb {

/// s = const + Σ coef·x_var, one row of a cone. `varies` marks numbers that depend on the box.
struct AffineExpr {
    struct Entry {
        int var;
        double coef;
        bool varies;
    };
    std::vector<Entry> entries;
    double constant = 0;
    bool constantVaries = false;

    AffineExpr& add(int var, double coef, bool varies = false) {
        entries.push_back({var, coef, varies});
        return *this;
    }
    AffineExpr& plus(double c, bool varies = false) {
        constant += c;
        constantVaries = constantVaries || varies;
        return *this;
    }
};

/// Which numbers change between nodes of the same shape (indices into h, G's value array, c).
struct ChangingEntries {
    std::vector<int> h, gValues, c;
};

class ConicBuilder {
public:
    /// A new variable with bounds that hold wherever it matters (DESIGN.md §3), and a cost.
    int addVariable(double lo, double hi, double cost = 0, bool costVaries = false);
    void setBounds(int var, double lo, double hi);
    void addNonneg(const AffineExpr& row);
    void addSoc(const std::vector<AffineExpr>& rows);
    void addRsoc(const std::vector<AffineExpr>& rows);  ///< 2·row0·row1 ≥ ‖rest‖²
    void addEquality(const AffineExpr& row);            ///< row = 0

    int numVariables() const { return static_cast<int>(cost_.size()); }
    double cost(int var) const { return cost_[var]; }

    /// The problem (explicit zeros kept, so the pattern does not depend on the numbers) and the
    /// entries that depend on the box.
    conic::Problem finish(ChangingEntries* changing = nullptr) const;

private:
    std::vector<double> lo_, hi_, cost_;
    std::vector<char> costVaries_;
    std::vector<AffineExpr> nonneg_, eq_;
    std::vector<std::vector<AffineExpr>> soc_, rsoc_;
};

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
