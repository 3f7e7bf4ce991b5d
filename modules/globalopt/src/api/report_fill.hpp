// One solution struct (problems::ProjectionSolution, PoseSolution: the same field names) into a Report.
#pragma once

#include "opencv2/globalopt/params.hpp"

#include <cmath>
#include <limits>

namespace cv {
namespace globalopt {

template <class Solution> void fillReport(const Solution& s, Report& report) {
    report = Report();
    report.status = s.status;
    report.cost = s.cost;
    report.lowerBound = s.lowerBound;
    report.gap = std::isfinite(s.cost) ? s.cost - s.lowerBound : std::numeric_limits<double>::infinity();
    report.iterations = s.iterations;
    report.nodes = s.nodes;
    report.socpSolves = s.socpSolves;
    report.socpIterations = s.socpIterations;
    report.timeTotal = s.timeTotal;
    report.timeSocp = s.timeSocp;
    report.timePolish = s.timePolish;
    report.timeInit = s.timeInit;
    report.message = s.message;
}

}  // namespace globalopt
}  // namespace cv
