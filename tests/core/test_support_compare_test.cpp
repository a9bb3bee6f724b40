// SPDX-License-Identifier: MIT
// The image comparison helpers of tests/support, which every round-trip test trusts: a NaN or a
// lone infinity must make a tolerance check fail, never be skipped (std::max(m, NaN) returns m,
// which is how the old helpers let a NaN image "equal" its reference).

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "hdr/core/image.h"

#include "support/test_support.h"

namespace hdr {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Image ramp() {
    Image im(3, 2, 3);
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 3; ++x) {
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) = 0.25f * float(1 + x + 3 * y) + 0.01f * float(c);
            }
        }
    }
    return im;
}

TEST(TestSupportCompare, KnownDifferences) {
    Image a = ramp();
    Image b = ramp();
    EXPECT_EQ(test::max_abs_diff(a, b), 0.0);
    EXPECT_EQ(test::max_rel_diff(a, b), 0.0);
    b.at(2, 1, 1) += 0.5f;
    EXPECT_NEAR(test::max_abs_diff(a, b), 0.5, 1e-6);
    const double v = a.at(2, 1, 1);
    EXPECT_NEAR(test::max_rel_diff(a, b), 0.5 / (v + 0.5), 1e-6);
    EXPECT_TRUE(std::isinf(test::max_abs_diff(a, Image(2, 2, 3))));  // shapes differ
}

TEST(TestSupportCompare, NanMakesTheComparisonFail) {
    const Image a = ramp();
    Image b = ramp();
    b.at(1, 0, 2) = kNan;  // a NaN anywhere, here not the first sample
    const double abs_d = test::max_abs_diff(a, b);
    const double rel_d = test::max_rel_diff(a, b);
    EXPECT_TRUE(std::isnan(abs_d)) << abs_d;
    EXPECT_TRUE(std::isnan(rel_d)) << rel_d;
    EXPECT_FALSE(abs_d <= 1.0);  // so EXPECT_LE(max_abs_diff, tol) fails for any tol
    EXPECT_FALSE(rel_d <= 1.0);
    // On either side, and also when both sides hold NaN (NaN is not a value to match).
    EXPECT_TRUE(std::isnan(test::max_abs_diff(b, a)));
    EXPECT_TRUE(std::isnan(test::max_abs_diff(b, b)));
    EXPECT_TRUE(std::isnan(test::max_rel_diff(b, b)));
}

TEST(TestSupportCompare, InfinityFacingAFiniteValueIsInfiniteEqualInfinitiesAreEqual) {
    const Image a = ramp();
    Image b = ramp();
    b.at(0, 1, 0) = kInf;
    EXPECT_TRUE(std::isinf(test::max_abs_diff(a, b)));
    EXPECT_TRUE(std::isinf(test::max_rel_diff(a, b)));  // was inf / inf = NaN, skipped
    EXPECT_EQ(test::max_abs_diff(b, b), 0.0);           // inf - inf would be NaN
    EXPECT_EQ(test::max_rel_diff(b, b), 0.0);
}

}  // namespace
}  // namespace hdr
