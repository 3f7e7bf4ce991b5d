// DESIGN.md §7: no heap allocation in the iteration loop. Counted by interposing glibc's malloc
// (Eigen and operator new both end there): two solves that both stop at their iteration limit, 2 and
// 4 iterations, must allocate the same — nothing, once the Solver has solved once (workspaces are
// sized by the first solve).
#include "socp_known_problems.hpp"

#include <cstddef>
#include <thread>

namespace {
long g_mallocs = 0;
}

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
    ++g_mallocs;
    return __libc_malloc(n);
}

namespace {

using namespace globalopt_test;

long allocationsOfSolve(const Problem& p, int maxIterations) {
    Settings st;
    st.maxIterations = maxIterations;
    Solver solver(p, st);
    solver.solve();  // the first solve sizes what it keeps
    const long before = g_mallocs;
    solver.solve();
    const long count = g_mallocs - before;  // before any assertion machinery runs
    EXPECT_EQ(solver.info().iterations, maxIterations) << solver.info().brief();
    return count;
}

TEST(Globalopt_Socp, AllocatesNothingPerIteration) {
    TestRng rng;
    const KnownProblem kp = leastSquares(randomMatrix(rng, 40, 6), randomVector(rng, 40), true);
    // it converges in 5 iterations: both runs stop at their limit
    const long two = allocationsOfSolve(kp.problem, 2), four = allocationsOfSolve(kp.problem, 4);
    EXPECT_GE(g_mallocs, 1) << "the malloc interposition is not active";
    EXPECT_EQ(four, two) << "allocations grow with the iteration count";
    EXPECT_EQ(two, 0) << "a repeated solve of the same Solver allocates";
}

// ~Solver keeps its buffers for the next Solver on the thread: the setup of a second Solver of the
// same shape allocates a fraction of the first's (what is left: the cone set and bounds, built as
// new objects, the mapped G and the orders' scratch). On a new thread, whose kept buffers start
// empty: on this one they are whatever the tests before left (run in one process, the first setup
// then found some of its buffers already large enough).
TEST(Globalopt_Socp, SecondSolverOfAShapeReusesTheBuffers) {
    TestRng rng;
    const KnownProblem a = leastSquares(randomMatrix(rng, 40, 6), randomVector(rng, 40), true);
    const KnownProblem b = leastSquares(randomMatrix(rng, 40, 6), randomVector(rng, 40), true);
    const KnownProblem other = leastSquares(randomMatrix(rng, 15, 3), randomVector(rng, 15), true);
    long first = 0, second = 0;
    std::thread([&]() {
        {
            Solver warmUp(other.problem);  // kept now: a Solver of another shape
        }
        {
            const long before = g_mallocs;
            Solver solver(a.problem);
            first = g_mallocs - before;
            solver.solve();
        }
        {
            const long before = g_mallocs;
            Solver solver(b.problem);
            second = g_mallocs - before;
            solver.solve();
        }
    }).join();  // this thread only waits meanwhile: the count is the new thread's
    EXPECT_GE(first, 60) << "the first setup should allocate its buffers";
    EXPECT_LE(second, first / 2) << "the second Solver of the same shape did not reuse the first's buffers";
}

}  // namespace
