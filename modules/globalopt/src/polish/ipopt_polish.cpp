#include "polish/ipopt_polish.hpp"

#include "polish/fractional_nlp.hpp"

#include <opencv2/core.hpp>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include <chrono>
#include <cmath>
#include <mutex>

namespace cv {
namespace globalopt {
namespace polish {

static_assert(status::SOLVE_SUCCEEDED == Ipopt::Solve_Succeeded &&
                  status::SOLVED_TO_ACCEPTABLE_LEVEL == Ipopt::Solved_To_Acceptable_Level &&
                  status::SEARCH_DIRECTION_BECOMES_TOO_SMALL == Ipopt::Search_Direction_Becomes_Too_Small &&
                  status::MAXIMUM_ITERATIONS_EXCEEDED == Ipopt::Maximum_Iterations_Exceeded &&
                  status::INVALID_PROBLEM_DEFINITION == Ipopt::Invalid_Problem_Definition,
              "polish::status must mirror Ipopt's ApplicationReturnStatus");

void validatePolishInput(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0, const PolishOptions& o) {
    p.validate();
    if (x0.size() != p.d)
        CV_Error(Error::StsBadArg, cv::format("x0 must have size program.d = %d, got %d", p.d, int(x0.size())));
    if (!x0.allFinite())
        CV_Error(Error::StsBadArg, "x0 has a non-finite entry");
    if (o.maxIterations < 1)
        CV_Error(Error::StsBadArg, cv::format("options.maxIterations must be >= 1, got %d", o.maxIterations));
    if (!(o.tolerance > 0) || !std::isfinite(o.tolerance))
        CV_Error(Error::StsBadArg, cv::format("options.tolerance must be > 0, got %g", o.tolerance));
    if (!(o.minDenominator >= 0) || !std::isfinite(o.minDenominator))
        CV_Error(Error::StsBadArg, cv::format("options.minDenominator must be >= 0, got %g", o.minDenominator));
}

namespace {

// MUMPS (sequential, Debian) keeps global state: every Ipopt call in the process goes through this.
std::mutex& ipoptMutex() {
    static std::mutex m;
    return m;
}

// One application and one problem object per thread, created on first use. Their teardown at thread
// exit frees MUMPS instances, so it takes the lock too.
struct ThreadIpopt {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
    Ipopt::SmartPtr<FractionalNlp> nlp;
    bool ok = false;

    ThreadIpopt() {
        std::lock_guard<std::mutex> lock(ipoptMutex());
        app = new Ipopt::IpoptApplication(/*create_console_out=*/false);
        nlp = new FractionalNlp();
        Ipopt::OptionsList& opt = *app->Options();
        opt.SetIntegerValue("print_level", 0);
        opt.SetStringValue("sb", "yes");  // no banner
        opt.SetStringValue("output_file", "");
        opt.SetStringValue("hessian_approximation", "exact");
        opt.SetStringValue("jac_c_constant", "yes");  // cheirality rows are linear
        opt.SetStringValue("jac_d_constant", "yes");
        opt.SetStringValue("mu_strategy", "adaptive");
        // Initialize("") reads no ipopt.opt from the working directory.
        ok = app->Initialize(std::string()) == Ipopt::Solve_Succeeded;
    }
    ~ThreadIpopt() {
        std::lock_guard<std::mutex> lock(ipoptMutex());
        nlp = nullptr;
        app = nullptr;
    }
};

ThreadIpopt& threadIpopt() {
    thread_local ThreadIpopt t;
    return t;
}

bool cheiral(const bnb::FractionalProgram& p, const Eigen::VectorXd& x) {
    for (const bnb::Term& t : p.terms)
        if (!t.convex && !(bnb::denominator(t, x) > 0))
            return false;
    return true;
}

}  // namespace

PolishCall::PolishCall(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0, const PolishOptions& options)
    : start_(std::chrono::steady_clock::now()) {
    validatePolishInput(p, x0, options);
    result.x = x0;
    result.cost = bnb::cost(p, x0);
    started = std::isfinite(result.cost);
    if (!started) result.status = status::INVALID_PROBLEM_DEFINITION;
}

PolishResult PolishCall::done() {
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return result;
}

void acceptIfBetter(const bnb::FractionalProgram& p, const Eigen::VectorXd& x, PolishResult& result) {
    if (x.size() != p.d || !x.allFinite() || !cheiral(p, x)) return;
    const double c = bnb::cost(p, x);
    if (c < result.cost) {
        result.x = x;
        result.cost = c;
        result.improved = true;
    }
}

PolishResult polishIpopt(const bnb::FractionalProgram& p, const Eigen::VectorXd& x0, const PolishOptions& options) {
    PolishCall call(p, x0, options);
    PolishResult& result = call.result;
    if (!call.started) return call.done();
    if (result.cost == 0) {  // nothing can be better
        result.status = status::SOLVE_SUCCEEDED;
        return call.done();
    }

    std::vector<double> bounds;
    double sq = 0;
    int count = 0;
    for (const bnb::Term& t : p.terms) {
        if (!t.convex)
            bounds.push_back(options.minDenominator * (1 + std::abs(bnb::denominator(t, x0))));
        const Eigen::VectorXd e = bnb::numerator(t, x0);
        sq += e.squaredNorm();
        count += static_cast<int>(e.size());
    }
    const double epsilon = p.norm == bnb::Norm::L2_L1 ? 1e-6 * std::sqrt(sq / count) : 0.0;

    ThreadIpopt& ip = threadIpopt();
    Eigen::VectorXd x;
    {
        std::lock_guard<std::mutex> lock(ipoptMutex());
        if (!ip.ok) {
            result.status = Ipopt::Invalid_Option;
            return call.done();
        }
        Ipopt::OptionsList& opt = *ip.app->Options();
        opt.SetIntegerValue("max_iter", options.maxIterations);
        opt.SetNumericValue("tol", options.tolerance);
        ip.nlp->reset(p, x0, bounds, epsilon);
        const Ipopt::ApplicationReturnStatus s = ip.app->OptimizeTNLP(ip.nlp);
        result.status = static_cast<int>(s);
        Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = ip.app->Statistics();
        result.iterations = IsValid(stats) ? stats->IterationCount() : 0;
        x = ip.nlp->solution();
    }

    // Judge Ipopt's last iterate by the true cost, whatever the status: a point that is finite, in front
    // of every camera and strictly better than x0 is an improvement; anything else falls back to x0.
    // (Failures such as restoration failure or evaluation errors leave Ipopt's last iterate, which this
    // check accepts only if it really is better.)
    acceptIfBetter(p, x, result);
    return call.done();
}

}  // namespace polish
}  // namespace globalopt
}  // namespace cv
