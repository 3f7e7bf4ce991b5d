#include "problems/search.hpp"

#include "problems/triangulate_point.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace cv {
namespace globalopt {
namespace problems {

bnb::BnbOptions searchOptions(const Params& params, double costScale, double ratioBound, int obbtRoot, int obbtChild) {
    bnb::BnbOptions opt;
    // A hair inside the user's tolerance: the answer is recosted in the caller's coordinates, which
    // differs from the program's cost by rounding (measured up to ~1e-7 relative), and a gap closed
    // exactly at relTol then came out 1.000007·relTol there (2 of 2400 near-minimal L2_L1 resections).
    opt.relTol = params.relTol * (1 - 1e-4);
    opt.absTol = params.absTol / costScale * (1 - 1e-4);
    opt.maxIterations = params.maxIterations;
    opt.timeLimit = params.timeLimit;
    opt.ratioBound = ratioBound;
    opt.obbtRootRounds = obbtRoot;
    opt.obbtChildRounds = obbtChild;
    if (const char* v = std::getenv("GLOBALOPT_OBBT"))
        std::sscanf(v, "%d,%d", &opt.obbtRootRounds, &opt.obbtChildRounds);
    if (const char* v = std::getenv("GLOBALOPT_RELAX"))
        opt.autoKind = false, opt.kind = static_cast<bnb::RelaxationKind>(std::atoi(v));
    if (params.polish)
        opt.localSolver = [params](const bnb::FractionalProgram& p, const Eigen::VectorXd& x0, Eigen::VectorXd& x,
                                   double& c) { return polishProgram(params, p, x0, x, c); };
    return opt;
}

Eigen::VectorXd runSearch(const Params& params, const bnb::FractionalProgram& program, const Eigen::VectorXd& x0,
                          const bnb::BnbOptions& options, bnb::BnbResult& r, double* polishSeconds) {
    r = bnb::branchAndBound(program, x0, options);
    *polishSeconds = 0;
    Eigen::VectorXd best = r.x;
    if (std::isfinite(r.cost) && params.polish && program.norm != bnb::Norm::L2_L2) {  // kinks: polishProgram
        const auto t0 = std::chrono::steady_clock::now();
        Eigen::VectorXd xf;
        double cf = std::numeric_limits<double>::infinity();
        if (polishProgram(params, program, r.x, xf, cf, true) && cf < r.cost)
            best = xf;
        *polishSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return best;
}

}  // namespace problems
}  // namespace globalopt
}  // namespace cv
