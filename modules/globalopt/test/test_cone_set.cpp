// ConeSet's SOC operations on many cones of sizes 3 and 4 against the same cones one ConeSet at a
// time: the kernels take a size's cones several at a time where SIMD lanes are available
// (cone_kernels.cpp) and a lone cone by the scalar code (its step length by a lane each for its s
// and z), and the bits must not differ.
#include "conic/cones.hpp"
#include "test_rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace {

using cv::globalopt::conic::ConeSet;

bool sameBits(const double* a, const double* b, int n) {
    return std::memcmp(a, b, sizeof(double) * static_cast<size_t>(n)) == 0;
}

/// A point strictly inside the SOC of size d: ‖u₁‖ random, u₀ above it by a random margin, some
/// close to the boundary.
void interiorPoint(globalopt_test::TestRng& rng, double* u, int d) {
    double n2 = 0;
    for (int i = 1; i < d; ++i) {
        u[i] = rng.sign() * std::pow(10.0, rng.uniform(-3, 2));
        n2 += u[i] * u[i];
    }
    const double margin = rng.coin(0.2) ? 1e-9 : rng.uniform(0.01, 2);
    u[0] = std::sqrt(n2) * (1 + margin) + rng.uniform(0, 0.1);
}

TEST(SocpConeSet, ManyConesGiveTheBitsOfOneConeAtATime) {
    globalopt_test::TestRng rng;
    // 15 cones of size 4 and 14 of size 3 (full sets of 4 lanes, a padded set, a scalar
    // remainder), alternating like resection's, and one of size 5 (the generic code).
    std::vector<int> sizes;
    for (int k = 0; k < 29; ++k) sizes.push_back(k % 2 ? 3 : 4);
    sizes.push_back(5);
    const int nonneg = 3;
    const ConeSet all(nonneg, sizes);
    ConeSet allScaled = all;
    const int rows = all.rows();
    std::vector<double> s(rows), z(rows), ds(rows), dz(rows), v(rows);
    for (int i = 0; i < nonneg; ++i) {
        s[i] = rng.uniform(0.5, 2);
        z[i] = rng.uniform(0.5, 2);
    }
    for (int k = 0; k < all.numSoc(); ++k) {
        interiorPoint(rng, &s[all.socStart(k)], sizes[k]);
        interiorPoint(rng, &z[all.socStart(k)], sizes[k]);
    }
    for (int i = 0; i < rows; ++i) {
        ds[i] = rng.normal();
        dz[i] = rng.normal();
        v[i] = rng.normal();
    }
    ASSERT_TRUE(allScaled.updateScaling(s.data(), z.data()));

    std::vector<double> w(rows), winv(rows), w2(rows), prod(rows), iprod(rows);
    allScaled.applyW(v.data(), w.data());
    allScaled.applyWinv(v.data(), winv.data());
    allScaled.applyW2(v.data(), w2.data());
    allScaled.product(s.data(), v.data(), prod.data());
    allScaled.inverseProduct(s.data(), v.data(), iprod.data());
    int entries = 0;
    for (int d : sizes) entries += d * (d + 1) / 2;
    std::vector<int> pos(entries);
    for (int q = 0; q < entries; ++q) pos[q] = q;
    std::vector<double> kkt(entries);
    allScaled.socKktBlocks(1e-7, pos.data(), kkt.data());
    // The orthant rows take no step limit: α = 10 is the cones'.
    std::fill(ds.begin(), ds.begin() + nonneg, 0.0);
    std::fill(dz.begin(), dz.begin() + nonneg, 0.0);
    const double alpha = allScaled.stepLength(s.data(), ds.data(), z.data(), dz.data(), 10.0);

    double alphaOne = 10.0;
    int entry = 0;
    for (int k = 0; k < all.numSoc(); ++k) {
        const int o = all.socStart(k), d = sizes[k];
        ConeSet one(0, {d});
        ASSERT_TRUE(one.updateScaling(&s[o], &z[o]));
        EXPECT_TRUE(sameBits(one.lambda().data(), &allScaled.lambda()[o], d)) << "cone " << k;
        std::vector<double> out(d);
        one.applyW(&v[o], out.data());
        EXPECT_TRUE(sameBits(out.data(), &w[o], d)) << "W, cone " << k;
        one.applyWinv(&v[o], out.data());
        EXPECT_TRUE(sameBits(out.data(), &winv[o], d)) << "W⁻¹, cone " << k;
        one.applyW2(&v[o], out.data());
        EXPECT_TRUE(sameBits(out.data(), &w2[o], d)) << "W², cone " << k;
        one.product(&s[o], &v[o], out.data());
        EXPECT_TRUE(sameBits(out.data(), &prod[o], d)) << "u ∘ v, cone " << k;
        one.inverseProduct(&s[o], &v[o], out.data());
        EXPECT_TRUE(sameBits(out.data(), &iprod[o], d)) << "u \\ v, cone " << k;
        std::vector<int> onePos(d * (d + 1) / 2);
        for (size_t q = 0; q < onePos.size(); ++q) onePos[q] = static_cast<int>(q);
        std::vector<double> oneKkt(onePos.size());
        one.socKktBlocks(1e-7, onePos.data(), oneKkt.data());
        EXPECT_TRUE(sameBits(oneKkt.data(), &kkt[entry], static_cast<int>(oneKkt.size())))
                << "KKT block, cone " << k;
        entry += static_cast<int>(oneKkt.size());
        alphaOne = std::min(alphaOne, one.stepLength(&s[o], &ds[o], &z[o], &dz[o], 10.0));
    }
    EXPECT_EQ(alpha, alphaOne);
    EXPECT_LT(alpha, 10.0);  // the directions are random: some cone limits the step

    // A cone outside, anywhere in the list: interior and updateScaling say so.
    EXPECT_TRUE(all.interior(s.data()));
    for (int k : {0, 1, 16, 27, 28}) {
        std::vector<double> out = s;
        out[all.socStart(k) + 1] = 2 * out[all.socStart(k)];
        EXPECT_FALSE(all.interior(out.data())) << "cone " << k;
        ConeSet scaled = all;
        EXPECT_FALSE(scaled.updateScaling(out.data(), z.data())) << "cone " << k;
    }
}

}  // namespace
