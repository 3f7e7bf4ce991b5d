// Shape analysis (once per problem), data updates (same shape), the public accessors.
#include "solver_impl.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cv {
namespace globalopt {
namespace conic {

using namespace detail;

void Solver::Impl::setupInternal() {
    n = prob.numVariables();
    p = prob.numEqualities();
    m = prob.numConeRows();
    prob.G.makeCompressed();
    if (prob.A.rows() == 0 || prob.A.cols() != n)
        prob.A.resize(p, n);
    prob.A.makeCompressed();
    rotStarts = rotatedBlockStarts(prob.cones);
    A = prob.A;
    mapRotatedMatrix(prob.G, rotStarts, G, rowRole);
    G.makeCompressed();
    std::vector<int> socSizes = prob.cones.soc;
    socSizes.insert(socSizes.end(), prob.cones.rsoc.begin(), prob.cones.rsoc.end());
    if (!cones.hasShape(prob.cones.nonneg, socSizes))  // else the reused one (its values are set per solve)
        cones = ConeSet(prob.cones.nonneg, socSizes);
    eq.compute(A, G, prob.c, cones, set.equilibrate && n > 0 ? 10 : 0);
    eq.scaleMatrix(A, eq.EA);
    eq.scaleMatrix(G, eq.EG);
    refreshC();
    refreshB();
    refreshH();
    collectBounds(prob, bounds);
    kkt.setup(A, G, cones, set.staticReg);

    const int N = n + p + m;
    x.setZero(n);
    y.setZero(p);
    z.setZero(m);
    s.setZero(m);
    rx.setZero(n);
    ry.setZero(p);
    rz.setZero(m);
    rhs.setZero(N);
    rhsB.setZero(N);
    sol1.setZero(N);
    sol2.setZero(N);
    dx.setZero(n);
    dy.setZero(p);
    dz.setZero(m);
    ds.setZero(m);
    dsCorr.setZero(m);
    t1.setZero(m);
    t2.setZero(m);
    t3.setZero(m);
    yScaled.setZero(p);
    zScaled.setZero(m);
    info.kktDimension = kkt.dimension();
    info.factorNonzeros = kkt.factorNonzeros();
}

void Solver::Impl::refreshH() {
    h = prob.h;
    mapRotatedRows(rotStarts, h.data());
    h = h.cwiseProduct(eq.EG);
    refreshNorms();
}

void Solver::Impl::refreshNorms() {
    normC = infNorm(cI);
    normB = infNorm(bI);
    normH = infNorm(h);
}

void Solver::Impl::toOriginal(const Vector& xi, const Vector& si, const Vector& yi, const Vector& zi,
                              Solution& out) const {
    out.x = eq.D.cwiseProduct(xi);
    out.s = si.cwiseQuotient(eq.EG);
    out.y = eq.EA.cwiseProduct(yi) / eq.sigma;
    out.z = eq.EG.cwiseProduct(zi) / eq.sigma;
    mapRotatedRows(rotStarts, out.s.data());
    mapRotatedRows(rotStarts, out.z.data());
}

void Solver::Impl::toInternal(const Solution& in) {
    x = in.x.cwiseQuotient(eq.D);
    s = in.s;
    z = in.z;
    mapRotatedRows(rotStarts, s.data());
    mapRotatedRows(rotStarts, z.data());
    s = s.cwiseProduct(eq.EG);
    z = eq.sigma * z.cwiseQuotient(eq.EG);
    y = eq.sigma * in.y.cwiseQuotient(eq.EA);
}

Solver::Solver(const Problem& problem, const Settings& settings) {
    // timeSetup is all the constructor does, the checks of the data included
    const auto t0 = Clock::now();
    problem.validate();
    std::string why;
    if (!settings.isValid(&why))
        CV_Error(cv::Error::StsBadArg, "conic::Settings: " + why);
    std::unique_ptr<Impl>* spare = spareImpl();
    if (spare && *spare) {
        // The last destroyed Solver's state: setupInternal sets every buffer and value a solve reads
        // (it is what setSettings re-runs on a used Impl); what lives outside it is reset here.
        impl_ = std::move(*spare);
        impl_->havePrevious = false;
        impl_->solution = Solution();
        impl_->info = Info();
    } else {
        impl_.reset(new Impl);
    }
    impl_->prob = problem;
    impl_->set = settings;
    impl_->setupInternal();
    impl_->info.timeSetup = seconds(t0, Clock::now());
}

std::unique_ptr<Solver::Impl>* Solver::spareImpl() {
    // The flag is trivially destructible, so it can still be read after the slot's destructor ran
    // (thread_local objects are destroyed before static ones).
    thread_local bool gone = false;
    struct Slot {
        std::unique_ptr<Impl> impl;
        bool* gone;
        ~Slot() { *gone = true; }
    };
    if (gone)
        return nullptr;
    thread_local Slot slot{nullptr, &gone};
    return &slot.impl;
}

// Keeps the Impl for the next Solver on this thread (the latest one: the likeliest to have the next
// one's shape). In a long-lived process (Python) the ~110 allocations of a two-view triangulation's
// setup went through glibc's slow path and handed the solve fresh memory; with the reuse its setup
// went 12.3 → 8.3 µs and setup + solve 45 → 34–36 µs (bench seeds, best of 3, median of 20).
Solver::~Solver() {
    if (!impl_)
        return;
    if (std::unique_ptr<Impl>* spare = spareImpl())
        *spare = std::move(impl_);
}

namespace {

/// The update functions' argument check: the size of the shape, finite numbers.
void requireUpdate(const char* what, const Vector& v, Eigen::Index expected) {
    if (v.size() != expected)
        CV_Error(cv::Error::StsBadArg,
                 cv::format("%s: %d entries, expected %d", what, int(v.size()), int(expected)));
    if (!v.allFinite())
        CV_Error(cv::Error::StsBadArg, cv::format("%s: a non-finite value", what));
}

}  // namespace

void Solver::updateC(const Vector& c) {
    requireUpdate("updateC: c has", c, impl_->n);
    impl_->prob.c = c;
    impl_->refreshC();
    impl_->refreshNorms();
}

void Solver::updateB(const Vector& b) {
    requireUpdate("updateB: b has", b, impl_->p);
    impl_->prob.b = b;
    collectBounds(impl_->prob, impl_->bounds);
    impl_->refreshB();
    impl_->refreshNorms();
}

void Solver::updateH(const Vector& h) {
    requireUpdate("updateH: h has", h, impl_->m);
    impl_->prob.h = h;
    collectBounds(impl_->prob, impl_->bounds);
    impl_->refreshH();
}

void Solver::updateGValues(const Vector& values) {
    Impl& d = *impl_;
    requireUpdate("updateGValues: values has", values, d.prob.G.nonZeros());
    std::copy(values.data(), values.data() + values.size(), d.prob.G.valuePtr());
    // into G's own storage, as setup maps it (same pattern: no allocation, per B&B node)
    const Eigen::Index nnz = d.G.nonZeros();
    mapRotatedMatrix(d.prob.G, d.rotStarts, d.G, d.rowRole);
    CV_Assert(d.G.nonZeros() == nnz);
    d.eq.scaleMatrix(d.G, d.eq.EG);  // the scaling stays that of setup
    d.kkt.refreshData();
    collectBounds(d.prob, d.bounds);
}

void Solver::updateBounds(const Vector& xlo, const Vector& xhi) {
    Problem& pr = impl_->prob;
    const Vector oldLo = pr.xlo, oldHi = pr.xhi;
    pr.xlo = xlo;
    pr.xhi = xhi;
    try {
        pr.validate();
    } catch (...) {
        pr.xlo = oldLo;
        pr.xhi = oldHi;
        throw;
    }
    collectBounds(pr, impl_->bounds);
}

void Solver::setSettings(const Settings& settings) {
    std::string why;
    if (!settings.isValid(&why))
        CV_Error(cv::Error::StsBadArg, "conic::Settings: " + why);
    // staticReg is written at every factorisation; the equilibration is part of the shape analysis,
    // so switching it redoes that analysis.
    const bool equilibrationChanged = settings.equilibrate != impl_->set.equilibrate;
    impl_->set = settings;
    if (equilibrationChanged)
        impl_->setupInternal();
}

const Problem& Solver::problem() const {
    return impl_->prob;
}
const Settings& Solver::settings() const {
    return impl_->set;
}
const Solution& Solver::solution() const {
    return impl_->solution;
}
const Info& Solver::info() const {
    return impl_->info;
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv
