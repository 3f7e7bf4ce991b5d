// Params::isValid and Report::brief (include/opencv2/globalopt/params.hpp).
#include "opencv2/globalopt/params.hpp"

#include <cmath>

namespace cv {
namespace globalopt {

namespace {

const char* statusName(Status s) {
    switch (s) {
    case STATUS_OPTIMAL:
        return "OPTIMAL";
    case STATUS_ITERATION_LIMIT:
        return "ITERATION_LIMIT";
    case STATUS_TIME_LIMIT:
        return "TIME_LIMIT";
    case STATUS_INFEASIBLE:
        return "INFEASIBLE";
    case STATUS_NUMERICAL_ERROR:
        return "NUMERICAL_ERROR";
    case STATUS_INVALID_INPUT:
        return "INVALID_INPUT";
    }
    return "UNKNOWN";
}

// Records the first failure only, so *why names the first offending option.
struct Checker {
    std::string* why;
    bool ok = true;

    void require(bool condition, const char* name, double value, const char* range) {
        if (condition || !ok)
            return;
        ok = false;
        if (why)
            *why = cv::format("Params::%s must be %s, got %g", name, range, value);
    }
};

}  // namespace

bool Params::isValid(std::string* why) const {
    Checker check{why};
    const int n = static_cast<int>(norm);
    check.require(n == NORM_L2_L2 || n == NORM_L2_L1 || n == NORM_L1_L1, "norm", n,
                  "NORM_L2_L2 (0), NORM_L2_L1 (1) or NORM_L1_L1 (2)");
    check.require(std::isfinite(relTol) && relTol >= 0 && relTol < 1, "relTol", relTol, "in [0, 1)");
    check.require(std::isfinite(absTol) && absTol >= 0, "absTol", absTol, "finite and >= 0");
    check.require(relTol > 0 || absTol > 0, "absTol", absTol, "> 0 when relTol is 0");
    check.require(maxIterations >= 1, "maxIterations", maxIterations, ">= 1");
    check.require(std::isfinite(timeLimit) && timeLimit >= 0, "timeLimit", timeLimit,
                  "finite and >= 0 (0 = no limit)");
    check.require(std::isfinite(maxReprojError) && maxReprojError >= 0, "maxReprojError", maxReprojError,
                  "finite and >= 0 (0 = from the incumbent)");
    check.require(localSolver == LOCAL_AUTO || localSolver == LOCAL_IPOPT || localSolver == LOCAL_NATIVE,
                  "localSolver", localSolver, "LOCAL_AUTO (0), LOCAL_IPOPT (1) or LOCAL_NATIVE (2)");
    check.require(numThreads >= 0, "numThreads", numThreads, ">= 0 (0 = cv::getNumThreads())");
    if (check.ok && why)
        why->clear();
    return check.ok;
}

std::string Report::brief() const {
    // Relative gap as in the stopping test: (UB − LB) / UB.
    const double rel =
        (std::isfinite(gap) && cost > 0) ? gap / cost : std::numeric_limits<double>::infinity();
    std::string line =
        cv::format("%s cost=%.6g lb=%.6g gap=%.3g (%.3g%%) iters=%d nodes=%d socp=%d/%d "
                   "time=%.3fms (socp %.3f, polish %.3f, init %.3f)",
                   statusName(status), cost, lowerBound, gap, 100 * rel, iterations, nodes, socpSolves,
                   socpIterations, 1e3 * timeTotal, 1e3 * timeSocp, 1e3 * timePolish, 1e3 * timeInit);
    if (!message.empty())
        line += ": " + message;
    return line;
}

}  // namespace globalopt
}  // namespace cv
