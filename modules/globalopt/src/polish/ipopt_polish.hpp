// Local polish of a fractional program with Ipopt (DESIGN.md §8): from a candidate x0, minimise the
// true cost of §2 with cheirality as inequalities, to a local optimum the B&B uses as its incumbent.
// Never worse than the start.
#pragma once

#include "bnb/fractional_program.hpp"

#include <Eigen/Core>

#include <chrono>

namespace cv {
namespace globalopt {
namespace polish {

struct PolishOptions {
    /// Iteration limit (Ipopt's max_iter; Levenberg–Marquardt steps, accepted or not, for
    /// polishGaussNewton). ≥ 1.
    int maxIterations = 50;
    /// Ipopt's tol (the scaled NLP error: dual infeasibility, constraint violation,
    /// complementarity); for polishGaussNewton, stop when ‖δ‖ ≤ tolerance·(‖x‖ + tolerance) or
    /// ‖∇f‖∞ ≤ tolerance·(1 + f). > 0.
    double tolerance = 1e-10;
    /// Cheirality margin: every non-convex term is kept at g_i(x) ≥ minDenominator·(1 + |g_i(x0)|).
    /// ≥ 0.
    double minDenominator = 1e-6;
};

/// Values of PolishResult::status: Ipopt's ApplicationReturnStatus (IpReturnCodes_inc.h), named here
/// so that callers need no Ipopt header. polishGaussNewton reports the same values.
namespace status {
constexpr int SOLVE_SUCCEEDED = 0;                     ///< converged to tolerance
constexpr int SOLVED_TO_ACCEPTABLE_LEVEL = 1;          ///< Ipopt's "acceptable" tolerances met
constexpr int SEARCH_DIRECTION_BECOMES_TOO_SMALL = 3;  ///< no further progress possible (LM: λ blew up)
constexpr int MAXIMUM_ITERATIONS_EXCEEDED = -1;        ///< stopped at maxIterations
constexpr int INVALID_PROBLEM_DEFINITION = -11;  ///< x0 violates cheirality (cost +inf): not polished
}  // namespace status

struct PolishResult {
    Eigen::VectorXd x;  ///< the polished point, or x0 when improved is false
    double cost = 0;    ///< the true cost (bnb::cost) at x
    /// cost < cost(x0): the solver's final point was finite, satisfied cheirality (every non-convex
    /// g_i > 0) and was strictly better than the start. Otherwise x = x0.
    bool improved = false;
    int iterations = 0;  ///< solver iterations
    int status = 0;      ///< a status:: value (Ipopt's ApplicationReturnStatus), whatever `improved` is
    double seconds = 0;  ///< wall time of the call, including any wait for the Ipopt lock
};

/// The frame every polish shares. The constructor starts the clock, validates the input
/// (validatePolishInput) and sets result = (x0, cost(x0)); `started` is false (status
/// INVALID_PROBLEM_DEFINITION) when x0 is behind a camera (cost +inf) and must be returned
/// unpolished. done() stamps the call's wall time into the result and returns it.
class PolishCall {
public:
    PolishCall(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0, const PolishOptions& options);
    PolishResult done();
    bool started = false;
    PolishResult result;

private:
    std::chrono::steady_clock::time_point start_;
};

/// The rule both polishes share — never worse than the start: x replaces result.x (and its cost
/// result.cost) only if it is finite, in front of every camera (non-convex g_i > 0) and strictly
/// cheaper by the true cost.
void acceptIfBetter(const bnb::FractionalProgram& p, const Eigen::VectorXd& x, PolishResult& result);

/// Throws cv::Exception naming the bad argument: the program (program.validate()), x0's size (must
/// be program.d) or a non-finite entry, an option out of range.
void validatePolishInput(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0, const PolishOptions& o);

/// Ipopt with the exact Hessian for every norm. L2_L2 is smooth. L1_L1 is solved exactly through its
/// epigraph (fractional_nlp.hpp: extra unknowns w ≥ |e|, linear constraints). L2_L1 is smoothed
/// (cost_derivatives.hpp) with ε = 1e-6 × the RMS of the residual components at x0, which changes the
/// cost by at most ~1e-6 relative but lets Newton steps cross the kink where a view's residual vanishes.
/// The result is always judged by the true cost.
/// Thread-safe: one IpoptApplication per thread, kept alive, and every Ipopt call (including the
/// teardown of a thread's objects) serialised by one process-wide mutex, because Debian's Ipopt uses
/// the sequential MUMPS, which is not thread-safe. x0 with cost +inf is returned unpolished
/// (status INVALID_PROBLEM_DEFINITION).
PolishResult polishIpopt(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0,
                         const PolishOptions& options = {});

}  // namespace polish
}  // namespace globalopt
}  // namespace cv
