// How many conic solves a search made, their interior-point iterations and their time (Report fields).
#pragma once

#include "conic/solver.hpp"

namespace cv {
namespace globalopt {
namespace bnb {

struct SolveCounters {
    int solves = 0;
    int iterations = 0;
    double seconds = 0;
    /// firstOfSolver: the Solver's one-off setup (Info::timeSetup, repeated in every later Info) is counted.
    void add(const conic::Info& info, bool firstOfSolver) {
        ++solves;
        iterations += info.iterations;
        seconds += info.timeTotal + (firstOfSolver ? info.timeSetup : 0.0);
    }
};

}  // namespace bnb
}  // namespace globalopt
}  // namespace cv
