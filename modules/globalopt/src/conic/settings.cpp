#include "solver.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace cv {
namespace globalopt {
namespace conic {

const char* statusName(Status s) {
    switch (s) {
    case Status::UNSOLVED: return "UNSOLVED";
    case Status::OPTIMAL: return "OPTIMAL";
    case Status::PRIMAL_INFEASIBLE: return "PRIMAL_INFEASIBLE";
    case Status::DUAL_INFEASIBLE: return "DUAL_INFEASIBLE";
    case Status::MAX_ITERATIONS: return "MAX_ITERATIONS";
    case Status::TIME_LIMIT: return "TIME_LIMIT";
    case Status::NUMERICAL_ERROR: return "NUMERICAL_ERROR";
    case Status::EARLY_EXIT: return "EARLY_EXIT";
    }
    return "UNKNOWN";
}

bool Settings::isValid(std::string* why) const {
    // The message is only made for the check that fails (a string stream costs more than all the
    // checks); the first failing check gives it.
    auto fail = [&](const auto&... parts) {
        if (why) {
            std::ostringstream os;
            (os << ... << parts);
            *why = os.str();
        }
        return false;
    };
    auto positive = [&](const char* name, double v, bool allowZero) {
        if (std::isnan(v) || v < 0 || (!allowZero && v == 0))
            return fail("Settings.", name, " must be ", allowZero ? ">= 0" : "> 0", ", got ", v);
        return true;
    };
    if (maxIterations < 1) return fail("Settings.maxIterations must be >= 1, got ", maxIterations);
    if (!(positive("timeLimit", timeLimit, true) && positive("feasTol", feasTol, false) &&
          positive("gapAbsTol", gapAbsTol, true) && positive("gapRelTol", gapRelTol, true) &&
          positive("infTol", infTol, false) && positive("staticReg", staticReg, true) &&
          positive("dynamicRegEps", dynamicRegEps, true) && positive("dynamicRegDelta", dynamicRegDelta, false)))
        return false;
    if (refineSteps < 0) return fail("Settings.refineSteps must be >= 0, got ", refineSteps);
    if (!(stepFraction > 0 && stepFraction < 1))
        return fail("Settings.stepFraction must be in (0, 1), got ", stepFraction);
    if (std::isnan(earlyExitBound)) return fail("Settings.earlyExitBound must not be NaN");
    return true;
}

std::string Info::brief() const {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%s: %d it, pobj %.9g, dobj %.9g, lb %.9g, pres %.1e, dres %.1e, gap %.1e, "
                  "%.3g ms (setup %.3g ms), kkt %d, nnz(L) %d",
                  statusName(status), iterations, primalObjective, dualObjective, lowerBound, primalResidual,
                  dualResidual, gap, timeTotal * 1e3, timeSetup * 1e3, kktDimension, factorNonzeros);
    return buf;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
