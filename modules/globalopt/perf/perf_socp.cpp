// Micro-benchmark of the conic solver on CBF files: per file, the median over repeats of the
// setup (shape analysis) and solve times, and of the solve's phases. Usage:
//     perf_socp [--repeat N] [--answers] [--phases] file.cbf ...
// --answers adds a line per file with what the solver computed (factor size, work, objectives and
// certified bound to full precision), to check that a faster solver still gives the same answers.
// --phases measures the kkt and scaling columns (Settings::timePhases, whose clock reads the solve
// times then include); without it they are 0.
// bench/socp.py is the benchmark against other solvers; this is for profiling the solver alone
// (e.g. under `perf record`), without Python in the samples.
#include "conic/cbf.hpp"
#include "conic/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace cv::globalopt::conic;

namespace {
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
    int repeat = 50;
    bool answers = false, setupOnly = false;
    Settings settings;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeat = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--answers"))
            answers = true;
        else if (!std::strcmp(argv[i], "--phases"))
            settings.timePhases = true;
        else if (!std::strcmp(argv[i], "--setup-only"))
            setupOnly = true;  // construct the Solver only (for profiling the shape analysis)
        else if (!std::strcmp(argv[i], "--verbose") && i + 1 < argc)
            settings.verbose = std::atoi(argv[++i]);
        else
            files.push_back(argv[i]);
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: perf_socp [--repeat N] [--answers] [--phases] [--verbose LEVEL] "
                             "[--setup-only] file.cbf ...\n");
        return 2;
    }
    std::printf("%-40s %5s %5s %9s %9s %9s %9s %9s\n", "file", "dim", "iter", "setup_us", "solve_us",
                "kkt_us", "scale_us", "total_us");
    for (const std::string& f : files) {
        const Problem p = readCbf(f);
        std::vector<double> setup, solve, kkt, scale;
        Info info;
        for (int r = 0; r < repeat; ++r) {
            Solver s(p, settings);
            if (!setupOnly)
                s.solve();
            info = s.info();
            setup.push_back(1e6 * info.timeSetup);
            solve.push_back(1e6 * info.timeTotal);
            kkt.push_back(1e6 * info.timeKkt);
            scale.push_back(1e6 * info.timeScaling);
        }
        const std::string name = f.substr(f.find_last_of('/') + 1);
        std::printf("%-40s %5d %5d %9.1f %9.1f %9.1f %9.1f %9.1f  %s\n", name.c_str(), info.kktDimension,
                    info.iterations, median(setup), median(solve), median(kkt), median(scale),
                    median(setup) + median(solve), statusName(info.status));
        if (answers)
            std::printf("    nnzL %d  factorizations %d  solves %d  pobj %.17g  dobj %.17g  lb %.17g\n",
                        info.factorNonzeros, info.factorizations, info.triangularSolves,
                        info.primalObjective, info.dualObjective, info.lowerBound);
    }
    return 0;
}
