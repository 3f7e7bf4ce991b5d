// Known-answer tests of the conic solver (src/conic/solver.hpp): LPs and SOCPs with closed-form
// optima; primal- and dual-infeasible problems whose certificates are checked, not just the
// status; degenerate problems (no interior, apex optimum, redundant rows, lo == hi); bad input.
// The certified bound, the update API and the limits are in test_socp_certified.cpp; random
// problems with planted answers in test_socp_random.cpp.
#include "socp_known_problems.hpp"

#include <opencv2/core.hpp>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>

namespace {

using namespace globalopt_test;
using cv::globalopt::conic::certifiedLowerBound;
using cv::globalopt::conic::Info;

void solveAndCheck(const KnownProblem& kp, const Settings& settings = Settings()) {
    SCOPED_TRACE(kp.name);
    Solver solver(kp.problem, settings);
    const Status st = solver.solve();
    EXPECT_EQ(st, solver.info().status);
    expectSolved(kp, solver);
}

// ------------------------------------------------------------------------------------------
// Known optima
// ------------------------------------------------------------------------------------------

TEST(Globalopt_Socp, SolvesSmallLp) {
    solveAndCheck(smallLp(false));
    solveAndCheck(smallLp(true));
}

TEST(Globalopt_Socp, SolvesBoxLp) {
    TestRng rng;
    for (int trial = 0; trial < 5; ++trial)
        solveAndCheck(boxLp(rng, 6));
}

TEST(Globalopt_Socp, SolvesLpWithEqualityRows) {
    TestRng rng;
    for (int trial = 0; trial < 5; ++trial)
        solveAndCheck(equalityLp(rng));
}

TEST(Globalopt_Socp, SolvesDistanceToHyperplane) {
    TestRng rng;
    for (int trial = 0; trial < 3; ++trial) {
        solveAndCheck(hyperplaneDistance(rng, 4, true));
        solveAndCheck(hyperplaneDistance(rng, 2, false));
    }
}

TEST(Globalopt_Socp, SolvesDistanceToBall) {
    TestRng rng;
    for (int trial = 0; trial < 3; ++trial) {
        solveAndCheck(ballDistance(rng, true));
        solveAndCheck(ballDistance(rng, false));
    }
}

TEST(Globalopt_Socp, LeastSquaresMatchesEigen) {
    TestRng rng;
    for (int trial = 0; trial < 3; ++trial) {
        const MatrixXd M = randomMatrix(rng, 10, 4);
        const Vector d = randomVector(rng, 10);
        solveAndCheck(leastSquares(M, d, true));
        solveAndCheck(leastSquares(M, d, false));
    }
}

TEST(Globalopt_Socp, SolvesRotatedConeProblems) {
    TestRng rng;
    for (int trial = 0; trial < 3; ++trial) {
        solveAndCheck(rotatedDistance(rng, 3, true));
        solveAndCheck(rotatedDistance(rng, 2, false));
    }
    solveAndCheck(hyperbola(true));
    solveAndCheck(hyperbola(false));
}

TEST(Globalopt_Socp, SolvesMinimumNormSolution) {
    // (x ∈ R⁶, t): min t s.t. ‖x‖ ≤ t, A x = b (3 rows): x = Aᵀ(AAᵀ)⁻¹b.
    TestRng rng;
    for (int trial = 0; trial < 3; ++trial) {
        const MatrixXd A = randomMatrix(rng, 3, 6);
        const Vector b = randomVector(rng, 3);
        const Vector x = A.transpose() * (A * A.transpose()).ldlt().solve(b);
        KnownProblem kp{"minimum norm", Problem(), x.norm(), Vector(7), trial % 2 == 0};
        kp.minimiser << x, x.norm();
        MatrixXd M = MatrixXd::Zero(7, 7);
        M(0, 6) = 1;
        M.bottomLeftCorner(6, 6).setIdentity();
        ProblemBuilder pb(7);
        pb.objective(unit(7, 6)).soc(M, Vector::Zero(7));
        for (int i = 0; i < 3; ++i) {
            Vector a(7);
            a << A.row(i).transpose(), 0;
            pb.eq(a, b[i]);
        }
        if (kp.bounded)
            pb.bounds(Vector::Constant(7, -100), Vector::Constant(7, 100));
        kp.problem = pb.build();
        solveAndCheck(kp);
    }
}

TEST(Globalopt_Socp, SolvesAllConeKindsTogether) {
    TestRng rng;
    for (int trial = 0; trial < 3; ++trial)
        solveAndCheck(separableMixed(rng));
}

TEST(Globalopt_Socp, ConvenienceSolveMatchesSolver) {
    TestRng rng;
    const KnownProblem kp = separableMixed(rng);
    Solution sol;
    Info info;
    ASSERT_EQ(cv::globalopt::conic::solve(kp.problem, sol, info), Status::OPTIMAL) << info.brief();
    EXPECT_LE(relErr(info.primalObjective, kp.optimum), kTol);
    EXPECT_LE(relErr(sol.x, kp.minimiser), kTol);
    expectCertifiedBound(info.lowerBound, kp.optimum, true, kp.name);
    EXPECT_FALSE(info.brief().empty());
}

// The phase times are measured only with Settings::timePhases, and then they are parts of the solve
// (KKT and scaling are disjoint phases of the iterations); the switch changes no answer.
TEST(Globalopt_Socp, PhaseTimesOnlyWhenAskedAndWithinTheSolve) {
    TestRng rng;
    const KnownProblem kp = separableMixed(rng);
    Settings timed;
    timed.timePhases = true;
    Solver plain(kp.problem), phased(kp.problem, timed);
    ASSERT_EQ(plain.solve(), Status::OPTIMAL) << plain.info().brief();
    ASSERT_EQ(phased.solve(), Status::OPTIMAL) << phased.info().brief();
    const Info& a = plain.info();
    const Info& b = phased.info();
    EXPECT_EQ(a.timeKkt, 0);
    EXPECT_EQ(a.timeScaling, 0);
    EXPECT_GT(a.timeSetup, 0);
    EXPECT_GT(a.timeTotal, 0);
    EXPECT_GT(b.timeKkt, 0);
    EXPECT_GT(b.timeScaling, 0);
    EXPECT_LE(b.timeKkt + b.timeScaling, b.timeTotal);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.primalObjective, b.primalObjective);
    EXPECT_EQ(a.lowerBound, b.lowerBound);
}

// A Solver takes over the buffers of the last one destroyed on its thread: its answers must be those
// of a Solver with fresh buffers, bit for bit, whatever shape the last one had.
TEST(Globalopt_Socp, ReusedBuffersGiveTheBitsOfFreshOnes) {
    TestRng rng;
    const KnownProblem p = separableMixed(rng);
    const KnownProblem q = leastSquares(randomMatrix(rng, 30, 5), randomVector(rng, 30), true);
    auto run = [](const Problem& problem) {
        Solver solver(problem);
        EXPECT_EQ(solver.solution().x.size(), 0) << "a new Solver reports a solution before solving";
        EXPECT_EQ(solver.info().iterations, 0);
        solver.solve();
        return std::make_pair(solver.info(), solver.solution());
    };
    const auto first = run(p.problem);  // the buffers of whatever ran before
    run(q.problem);                     // of another shape
    const auto again = run(p.problem);  // of q's Solver
    const auto third = run(p.problem);  // of p's own shape
    for (const auto* r : {&again, &third}) {
        EXPECT_EQ(r->first.status, first.first.status);
        EXPECT_EQ(r->first.iterations, first.first.iterations);
        EXPECT_EQ(r->first.primalObjective, first.first.primalObjective);
        EXPECT_EQ(r->first.dualObjective, first.first.dualObjective);
        EXPECT_EQ(r->first.lowerBound, first.first.lowerBound);
        EXPECT_TRUE(r->second.x == first.second.x && r->second.z == first.second.z);
        EXPECT_TRUE(r->second.y == first.second.y && r->second.s == first.second.s);
    }
}

// The kept Impl lives in a thread_local slot, which is destroyed before static objects at exit: a
// static Solver destroyed after it must free its own buffers (it crashed with a double free).
TEST(Globalopt_SocpDeathTest, StaticSolverIsDestroyedCleanlyAtExit) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_EXIT(
        {
            static Solver kept(smallLp(true).problem);
            kept.solve();
            {
                Solver other(smallLp(true).problem);  // fills this thread's slot
                other.solve();
            }
            std::exit(kept.info().status == Status::OPTIMAL ? 0 : 3);
        },
        ::testing::ExitedWithCode(0), "");
}

TEST(Globalopt_Socp, StatusNamesAreDistinct) {
    const std::vector<Status> all = {
        Status::UNSOLVED,       Status::OPTIMAL,    Status::PRIMAL_INFEASIBLE, Status::DUAL_INFEASIBLE,
        Status::MAX_ITERATIONS, Status::TIME_LIMIT, Status::NUMERICAL_ERROR,   Status::EARLY_EXIT};
    std::vector<std::string> names;
    for (Status s : all) {
        ASSERT_NE(statusName(s), nullptr);
        names.emplace_back(statusName(s));
        EXPECT_FALSE(names.back().empty());
    }
    std::sort(names.begin(), names.end());
    EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
}

// ------------------------------------------------------------------------------------------
// Infeasibility certificates
// ------------------------------------------------------------------------------------------

TEST(Globalopt_Socp, DetectsPrimalInfeasibleLp) {
    // x ≥ 1 and x ≤ 0.
    expectPrimalInfeasible(ProblemBuilder(1).objective(Vector::Ones(1)).lower(0, 1).upper(0, 0).build(),
                           "x>=1, x<=0");
    // Same, the rows as general rows with a second, free variable: 2x₁ + x₂ ≥ 4, 2x₁ + x₂ ≤ 1.
    expectPrimalInfeasible(ProblemBuilder(2)
                               .objective(Vector::Zero(2))
                               .geq((Vector(2) << 2, 1).finished(), 4)
                               .leq((Vector(2) << 2, 1).finished(), 1)
                               .bounds(Vector::Constant(2, -10), Vector::Constant(2, 10))
                               .build(),
                           "2x1+x2 in [4, 1]");
}

TEST(Globalopt_Socp, DetectsPrimalInfeasibleSoc) {
    // ‖x‖ ≤ 1 and x₁ ≥ 2.
    MatrixXd M = MatrixXd::Zero(3, 2);
    M.bottomRows(2).setIdentity();
    const Problem p = ProblemBuilder(2)
                          .objective((Vector(2) << 1, -1).finished())
                          .lower(0, 2)
                          .soc(M, (Vector(3) << 1, 0, 0).finished())
                          .bounds(Vector::Constant(2, -10), Vector::Constant(2, 10))
                          .build();
    expectPrimalInfeasible(p, "|x|<=1, x1>=2");
    // Without bounds: still PRIMAL_INFEASIBLE with an approximate certificate (its check in
    // floating point may need the bounds).
    Problem open = p;
    open.xlo.resize(0);
    open.xhi.resize(0);
    expectPrimalInfeasible(open, "|x|<=1, x1>=2, no bounds", false);
}

TEST(Globalopt_Socp, DetectsPrimalInfeasibleWithEqualities) {
    // x₁ + x₂ = −1, x ≥ 0: the certificate needs y.
    const Problem p = ProblemBuilder(2)
                          .objective(Vector::Ones(2))
                          .eq(Vector::Ones(2), -1)
                          .lower(0, 0)
                          .lower(1, 0)
                          .bounds(Vector::Constant(2, -10), Vector::Constant(2, 10))
                          .build();
    expectPrimalInfeasible(p, "x1+x2=-1, x>=0");
}

TEST(Globalopt_Socp, DetectsPrimalInfeasibleRotated) {
    // 2uv ≥ w², u + v ≤ 1, w ≥ 2: 2uv ≤ 1/2 < 4.
    const Problem p = ProblemBuilder(3)
                          .objective(Vector::Ones(3))
                          .leq((Vector(3) << 1, 1, 0).finished(), 1)
                          .lower(2, 2)
                          .rsoc(MatrixXd::Identity(3, 3), Vector::Zero(3))
                          .bounds(Vector::Constant(3, -10), Vector::Constant(3, 10))
                          .build();
    expectPrimalInfeasible(p, "2uv>=w^2, u+v<=1, w>=2");
}

TEST(Globalopt_Socp, DetectsDualInfeasible) {
    // min −x s.t. x ≥ 0.
    expectDualInfeasible(ProblemBuilder(1).objective(-Vector::Ones(1)).lower(0, 0).build(), "min -x, x>=0");
    // min −x₁ − x₂ s.t. x₁ = x₂, ‖x₃‖ ≤ x₁, x₂ ≥ 1: the ray (1, 1, 0) needs Ax = 0 and a cone.
    MatrixXd M = MatrixXd::Zero(2, 3);
    M(0, 0) = 1;
    M(1, 2) = 1;
    const Problem p = ProblemBuilder(3)
                          .objective((Vector(3) << -1, -1, 0).finished())
                          .eq((Vector(3) << 1, -1, 0).finished(), 0)
                          .lower(1, 1)
                          .soc(M, Vector::Zero(2))
                          .build();
    expectDualInfeasible(p, "min -x1-x2, x1=x2, |x3|<=x1");
}

// ------------------------------------------------------------------------------------------
// Degenerate problems: solved, or an honest status — never a wrong OPTIMAL, never a hang.
// ------------------------------------------------------------------------------------------

void expectHonest(const KnownProblem& kp) {
    SCOPED_TRACE(kp.name);
    Solver solver(kp.problem);
    const Status st = solver.solve();
    const Info& info = solver.info();
    EXPECT_TRUE(st == Status::OPTIMAL || st == Status::MAX_ITERATIONS || st == Status::TIME_LIMIT ||
                st == Status::NUMERICAL_ERROR)
        << "a feasible bounded problem got " << statusName(st);
    EXPECT_LE(info.iterations, solver.settings().maxIterations);
    expectCertifiedBound(info.lowerBound, kp.optimum, false, kp.name);
    if (st == Status::OPTIMAL) {
        const Vector& x = solver.solution().x;
        EXPECT_LE(relErr(kp.problem.c.dot(x), kp.optimum), kTol) << "cᵀx = " << kp.problem.c.dot(x);
        EXPECT_LE(relErr(info.primalObjective, kp.optimum), kTol) << info.brief();
        const Problem& p = kp.problem;
        EXPECT_LE(coneViolation(p.cones, p.h - p.G * x), kTol * (1 + p.h.lpNorm<Eigen::Infinity>()));
        if (p.b.size() > 0) {
            EXPECT_LE((p.A * x - p.b).lpNorm<Eigen::Infinity>(), kTol * (1 + p.b.lpNorm<Eigen::Infinity>()));
        }
    } else {
        std::printf("[   NOTE   ] %s: %s after %d iterations (%s)\n", kp.name.c_str(), statusName(st),
                    info.iterations, info.brief().c_str());
    }
}

TEST(Globalopt_Socp, DegenerateNoStrictInterior) {
    // 0 ≤ x₁ ≤ 0 as two orthant rows, 1 ≤ x₂ ≤ 3: min ±x₁ + x₂ = 1.
    for (double s : {1.0, -1.0}) {
        KnownProblem kp{"x1 in [0,0], sign " + std::to_string(s), Problem(), 1.0, Vector(), false};
        kp.problem =
            ProblemBuilder(2).objective((Vector(2) << s, 1).finished()).box(0, 0, 0).box(1, 1, 3).build();
        expectHonest(kp);
    }
    // The same through general rows: x₁ + x₂ ≥ 1 and x₁ + x₂ ≤ 1, x ≥ 0: min x₁ + 2x₂ = 1.
    KnownProblem kp{"x1+x2 in [1,1]", Problem(), 1.0, Vector(), false};
    kp.problem = ProblemBuilder(2)
                     .objective((Vector(2) << 1, 2).finished())
                     .geq(Vector::Ones(2), 1)
                     .leq(Vector::Ones(2), 1)
                     .lower(0, 0)
                     .lower(1, 0)
                     .build();
    expectHonest(kp);
}

TEST(Globalopt_Socp, DegenerateOptimumAtConeApex) {
    TestRng rng;
    // min t s.t. ‖x‖ ≤ t: 0 at the apex.
    MatrixXd M = MatrixXd::Zero(4, 4);
    M(0, 3) = 1;
    M.bottomLeftCorner(3, 3).setIdentity();
    KnownProblem kp{"apex", Problem(), 0.0, Vector(), false};
    kp.problem = ProblemBuilder(4).objective(unit(4, 3)).soc(M, Vector::Zero(4)).build();
    expectHonest(kp);
    // min t s.t. ‖x − a‖ ≤ t: 0 at x = a.
    const Vector a = randomVector(rng, 3);
    Vector off(4);
    off << 0, -a;
    kp.name = "apex at a";
    kp.problem = ProblemBuilder(4).objective(unit(4, 3)).soc(M, off).build();
    expectHonest(kp);
    // min t s.t. 2·t·1 ≥ ‖x − a‖²: the rotated cone's w = 0 face.
    MatrixXd R = MatrixXd::Zero(5, 4);
    R(0, 3) = 1;
    R.bottomLeftCorner(3, 3).setIdentity();
    Vector roff(5);
    roff << 0, 1, -a;
    kp.name = "rotated cone, u = 0 face";
    kp.problem = ProblemBuilder(4).objective(unit(4, 3)).rsoc(R, roff).build();
    expectHonest(kp);
}

TEST(Globalopt_Socp, DegenerateRedundantEqualityRows) {
    TestRng rng;
    // min cᵀx s.t. Σx = 1 (three times: duplicated and doubled), x ≥ 0: min_j c_j.
    Vector c(3);
    c << 0.3, -0.7, 1.1;
    KnownProblem kp{"duplicated equality rows", Problem(), -0.7, Vector(), false};
    ProblemBuilder b(3);
    b.objective(c).eq(Vector::Ones(3), 1).eq(Vector::Ones(3), 1).eq(2 * Vector::Ones(3), 2);
    for (int j = 0; j < 3; ++j)
        b.lower(j, 0);
    kp.problem = b.build();
    expectHonest(kp);
    // The distance to a hyperplane whose row appears twice.
    KnownProblem hp = hyperplaneDistance(rng, 3, false);
    Problem& p = hp.problem;
    MatrixXd A(2, p.A.cols());
    A.row(0) = MatrixXd(p.A).row(0);
    A.row(1) = A.row(0);
    p.A = A.sparseView();
    p.b = Vector::Constant(2, p.b[0]);
    hp.name = "hyperplane row twice";
    expectHonest(hp);
}

TEST(Globalopt_Socp, DegenerateFixedVariableAsTwoRows) {
    TestRng rng;
    // lo == hi written as two orthant rows: 1.5 ≤ x₁ ≤ 1.5, 0 ≤ x₂ ≤ 2, min x₁ + x₂ = 1.5.
    KnownProblem kp{"x1 in [1.5, 1.5]", Problem(), 1.5, Vector(), false};
    kp.problem = ProblemBuilder(2).objective(Vector::Ones(2)).box(0, 1.5, 1.5).box(1, 0, 2).build();
    expectHonest(kp);
    // min t s.t. ‖x − a‖ ≤ t with x₁ fixed to a₁ + 1 by two rows: 1.
    const Vector a = randomVector(rng, 3);
    MatrixXd M = MatrixXd::Zero(4, 4);
    M(0, 3) = 1;
    M.bottomLeftCorner(3, 3).setIdentity();
    Vector off(4);
    off << 0, -a;
    kp.name = "fixed coordinate, distance";
    kp.optimum = 1.0;
    kp.problem = ProblemBuilder(4).objective(unit(4, 3)).soc(M, off).box(0, a[0] + 1, a[0] + 1).build();
    expectHonest(kp);
}

TEST(Globalopt_Socp, HonestOnBadlyScaledData) {
    // The same box LP with its rows or its cost scaled: the optimum moves only with the cost.
    TestRng rng;
    const KnownProblem base = boxLp(rng, 6);
    for (double scale : {1e-4, 1e4, 1e8}) {
        KnownProblem kp = base;
        kp.name = "lower-bound rows scaled by " + std::to_string(scale);
        Problem& p = kp.problem;
        for (int j = 0; j < p.G.outerSize(); ++j)
            for (SparseMatrix::InnerIterator it(p.G, j); it; ++it)
                if (it.row() % 2 == 0)
                    it.valueRef() *= scale;
        for (int i = 0; i < p.h.size(); i += 2)
            p.h[i] *= scale;
        expectHonest(kp);
    }
    for (double scale : {1e-6, 1e6}) {
        KnownProblem kp = base;
        kp.name = "cost scaled by " + std::to_string(scale);
        kp.problem.c *= scale;
        kp.optimum *= scale;
        expectHonest(kp);
    }
}

// ------------------------------------------------------------------------------------------
// Bad input: a cv::Exception naming the argument (and the value, for non-finite data)
// ------------------------------------------------------------------------------------------

bool isIdent(char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
}

// `word` appears in msg delimited by non-identifier characters ("h", "cones.soc", "c[2]").
bool mentions(const std::string& msg, const std::string& word) {
    for (size_t pos = msg.find(word); pos != std::string::npos; pos = msg.find(word, pos + 1)) {
        const bool left = pos == 0 || !isIdent(msg[pos - 1]);
        const bool right = pos + word.size() == msg.size() || !isIdent(msg[pos + word.size()]);
        if (left && right)
            return true;
    }
    return false;
}

std::string lower(std::string s) {
    for (char& ch : s)
        ch = (char)std::tolower(static_cast<unsigned char>(ch));
    return s;
}

// A valid problem with every part present: n = 3, one equality, cones R₊³ × Q³ × Qr³ (optimum x = e₁).
Problem baseProblem() {
    MatrixXd S = MatrixXd::Zero(3, 3), R = MatrixXd::Zero(3, 3);
    S(1, 0) = S(2, 1) = 1;  // (2, x₁, x₂) ∈ Q
    R(2, 2) = 1;            // (1, 1, x₃) ∈ Qr
    return ProblemBuilder(3)
        .objective((Vector(3) << 1, 2, 3).finished())
        .eq(Vector::Ones(3), 1)
        .lower(0, 0)
        .lower(1, 0)
        .lower(2, 0)
        .soc(S, (Vector(3) << 2, 0, 0).finished())
        .rsoc(R, (Vector(3) << 1, 1, 0).finished())
        .build();
}

void expectRejected(const Problem& p, std::initializer_list<const char*> names, const char* value,
                    const char* what) {
    SCOPED_TRACE(what);
    EXPECT_THROW(p.validate(), cv::Exception);
    try {
        Solver solver(p);
        ADD_FAILURE() << "the Solver accepted " << what;
    } catch (const cv::Exception& e) {
        bool named = false;
        for (const char* n : names)
            named = named || mentions(e.err, n);
        std::string list;
        for (const char* n : names)
            list += std::string(" '") + n + "'";
        EXPECT_TRUE(named) << "message '" << e.err << "' names none of" << list;
        if (value) {
            EXPECT_NE(lower(e.err).find(value), std::string::npos)
                << "message '" << e.err << "' lacks " << value;
        }
    }
}

TEST(Globalopt_Socp, BaseProblemOfTheBadInputTestsIsValid) {
    const Problem p = baseProblem();
    EXPECT_NO_THROW(p.validate());
    Solver solver(p);
    EXPECT_EQ(solver.solve(), Status::OPTIMAL) << solver.info().brief();
}

TEST(Globalopt_Socp, RejectsDimensionMismatch) {
    const Problem base = baseProblem();
    Problem p = base;
    p.c = Vector::Ones(4);
    expectRejected(p, {"c", "A", "G"}, nullptr, "c longer than the columns of A and G");
    p = base;
    p.b = Vector::Ones(2);
    expectRejected(p, {"b", "A"}, nullptr, "b longer than the rows of A");
    p = base;
    p.A = MatrixXd::Ones(2, 3).sparseView();
    expectRejected(p, {"A", "b"}, nullptr, "A with more rows than b");
    p = base;
    p.A = MatrixXd::Ones(1, 2).sparseView();
    expectRejected(p, {"A", "c"}, nullptr, "A with too few columns");
    p = base;
    p.h = Vector::Zero(8);
    expectRejected(p, {"h", "G"}, nullptr, "h shorter than the rows of G");
    p = base;
    p.G = MatrixXd::Ones(9, 2).sparseView();
    expectRejected(p, {"G", "c"}, nullptr, "G with too few columns");
    p = base;
    p.xlo = Vector::Zero(2);
    expectRejected(p, {"xlo"}, nullptr, "xlo of the wrong size");
    p = base;
    p.xhi = Vector::Zero(4);
    expectRejected(p, {"xhi"}, nullptr, "xhi of the wrong size");
}

TEST(Globalopt_Socp, RejectsBadCones) {
    const Problem base = baseProblem();
    const char* any[] = {"cones", "nonneg", "soc", "rsoc", "G", "h"};
    Problem p = base;
    p.cones.nonneg = 2;  // 2 + 3 + 3 ≠ 9
    expectRejected(p, {any[0], any[1], any[2], any[3], any[4], any[5]}, nullptr, "cones not covering G");
    p = base;
    p.cones.soc = {3, 0};  // sums to 9, but a cone of size 0
    expectRejected(p, {"soc", "cones"}, "0", "SOC of size 0");
    p = base;
    p.cones.nonneg = 4;
    p.cones.rsoc = {2};  // sums to 9, but a rotated cone of size 2
    expectRejected(p, {"rsoc", "cones"}, "2", "rotated cone of size 2");
    p = base;
    p.cones.nonneg = -1;
    p.cones.soc = {3, 4};  // sums to 9, but a negative orthant
    expectRejected(p, {"nonneg", "cones"}, "-1", "negative orthant size");
}

TEST(Globalopt_Socp, RejectsNonFiniteData) {
    const Problem base = baseProblem();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Problem p = base;
    p.c[1] = nan;
    expectRejected(p, {"c"}, "nan", "NaN in c");
    p = base;
    p.b[0] = kInf;
    expectRejected(p, {"b"}, "inf", "Inf in b");
    p = base;
    p.A.valuePtr()[1] = nan;
    expectRejected(p, {"A"}, "nan", "NaN in A");
    p = base;
    p.G.valuePtr()[2] = -kInf;
    expectRejected(p, {"G"}, "inf", "-Inf in G");
    p = base;
    p.h[4] = nan;
    expectRejected(p, {"h"}, "nan", "NaN in h");
    p = base;
    p.xlo = Vector::Constant(3, -kInf);  // ±inf bounds are allowed, NaN is not
    p.xhi = Vector::Constant(3, kInf);
    EXPECT_NO_THROW(p.validate());
    p.xhi[0] = nan;
    expectRejected(p, {"xhi"}, "nan", "NaN in xhi");
}

TEST(Globalopt_Socp, RejectsInvalidSettings) {
    const Problem p = baseProblem();
    std::string why = "stale";
    EXPECT_TRUE(Settings().isValid(&why));
    EXPECT_TRUE(Settings().isValid());
    struct Case {
        const char* name;
        void (*set)(Settings&);
    };
    const Case cases[] = {
        {"feasTol", [](Settings& s) { s.feasTol = -1e-8; }},
        {"gapAbsTol", [](Settings& s) { s.gapAbsTol = -1e-8; }},
        {"gapRelTol", [](Settings& s) { s.gapRelTol = -1e-8; }},
        {"infTol", [](Settings& s) { s.infTol = -1e-8; }},
        {"feasTol", [](Settings& s) { s.feasTol = std::numeric_limits<double>::quiet_NaN(); }},
        {"staticReg", [](Settings& s) { s.staticReg = -1; }},
        {"dynamicRegEps", [](Settings& s) { s.dynamicRegEps = -1; }},
        {"dynamicRegDelta", [](Settings& s) { s.dynamicRegDelta = -1; }},
        {"maxIterations", [](Settings& s) { s.maxIterations = -1; }},
        {"timeLimit", [](Settings& s) { s.timeLimit = -1; }},
        {"refineSteps", [](Settings& s) { s.refineSteps = -1; }},
        {"stepFraction", [](Settings& s) { s.stepFraction = 0; }},
        {"stepFraction", [](Settings& s) { s.stepFraction = 1.5; }},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        Settings s;
        c.set(s);
        why.clear();
        EXPECT_FALSE(s.isValid(&why));
        EXPECT_FALSE(s.isValid());
        EXPECT_TRUE(mentions(why, c.name)) << "reason '" << why << "'";
        EXPECT_THROW(Solver(p, s), cv::Exception);
    }
}

TEST(Globalopt_Socp, UpdatesRejectBadInput) {
    const Problem p = baseProblem();
    Solver solver(p);
    EXPECT_THROW(solver.updateC(Vector::Ones(4)), cv::Exception);
    EXPECT_THROW(solver.updateB(Vector::Ones(2)), cv::Exception);
    EXPECT_THROW(solver.updateH(Vector::Ones(8)), cv::Exception);
    EXPECT_THROW(solver.updateGValues(Vector::Ones(p.G.nonZeros() + 1)), cv::Exception);
    EXPECT_THROW(solver.updateBounds(Vector::Zero(2), Vector::Ones(2)), cv::Exception);
    Vector c = p.c;
    c[0] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(solver.updateC(c), cv::Exception);
    Vector h = p.h;
    h[0] = kInf;
    EXPECT_THROW(solver.updateH(h), cv::Exception);
    Settings bad;
    bad.feasTol = -1;
    EXPECT_THROW(solver.setSettings(bad), cv::Exception);
    // After all the rejected calls the solver still solves the original problem.
    EXPECT_EQ(solver.solve(), Status::OPTIMAL) << solver.info().brief();
}

// Matrices filled with insert() stay uncompressed (gaps after each column's entries) — valid
// Eigen input. What the gaps hold is unspecified; NaN at row 0 here, so reading them shows.
void makeUncompressed(const SparseMatrix& S, SparseMatrix& U) {
    U.resize(S.rows(), S.cols());
    U.reserve(Eigen::VectorXi::Constant(S.cols(), 3));
    for (int j = 0; j < S.outerSize(); ++j)
        for (SparseMatrix::InnerIterator it(S, j); it; ++it)
            U.insert(it.row(), it.col()) = it.value();
    for (int j = 0; j < U.outerSize(); ++j)
        for (int k = U.outerIndexPtr()[j] + U.innerNonZeroPtr()[j]; k < U.outerIndexPtr()[j + 1]; ++k) {
            U.valuePtr()[k] = std::numeric_limits<double>::quiet_NaN();
            U.innerIndexPtr()[k] = 0;
        }
}

TEST(Globalopt_Socp, AcceptsUncompressedMatrices) {
    TestRng rng;
    const KnownProblem kp = separableMixed(rng);
    KnownProblem u = kp;
    makeUncompressed(kp.problem.G, u.problem.G);
    makeUncompressed(kp.problem.A, u.problem.A);
    ASSERT_FALSE(u.problem.G.isCompressed());
    ASSERT_EQ(MatrixXd(u.problem.G), MatrixXd(kp.problem.G));
    Solver ref(kp.problem);
    ASSERT_EQ(ref.solve(), Status::OPTIMAL);
    const Vector &y = ref.solution().y, &z = ref.solution().z;
    try {
        u.problem.validate();
        Solver solver(u.problem);
        solver.solve();
        expectSolved(u, solver);
        EXPECT_EQ(certifiedLowerBound(u.problem, y, z), certifiedLowerBound(kp.problem, y, z));
    } catch (const cv::Exception& e) {
        // Requiring compressed storage would be a valid design too, if the message says so.
        EXPECT_NE(lower(e.err).find("compress"), std::string::npos) << "rejected a valid problem: " << e.err;
    }
}

}  // namespace
