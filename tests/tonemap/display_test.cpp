// SPDX-License-Identifier: MIT
#include "hdr/tonemap/display.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tonemap/tonemap_impl.h"

namespace hdr::tonemap {
namespace {

TEST(Display, SrgbKnownValues) {
    DisplayParams srgb;
    // IEC 61966-2-1: the linear segment and the power segment.
    EXPECT_NEAR(encode_display(0.0, srgb), 0.0, 1e-12);
    EXPECT_NEAR(encode_display(0.002, srgb), 12.92 * 0.002, 1e-12);
    EXPECT_NEAR(encode_display(0.5, srgb), 0.735356983, 1e-8);
    EXPECT_NEAR(encode_display(0.18, srgb), 0.461356129, 1e-8);
    EXPECT_NEAR(encode_display(1.0, srgb), 1.0, 1e-12);
    EXPECT_NEAR(encode_display(7.0, srgb), 1.0, 1e-12);   // clamped
    EXPECT_NEAR(encode_display(-1.0, srgb), 0.0, 1e-12);  // clamped
}

TEST(Display, GammaAndLinear) {
    DisplayParams g{TransferFunction::kGamma, 2.0};
    EXPECT_NEAR(encode_display(0.25, g), 0.5, 1e-12);
    DisplayParams lin{TransferFunction::kLinear};
    EXPECT_NEAR(encode_display(0.25, lin), 0.25, 1e-12);
    EXPECT_FALSE(DisplayParams({TransferFunction::kGamma, 0.0}).validate().ok());
    EXPECT_EQ(DisplayParams({TransferFunction::kGamma, 50.0}).validate().error().code,
              ErrorCode::kInvalidArgument);
}

TEST(Display, DecodeInvertsEncode) {
    for (auto tf : {TransferFunction::kSrgb, TransferFunction::kGamma, TransferFunction::kLinear}) {
        DisplayParams d{tf, 2.4};
        for (double v = 0.0; v <= 1.0; v += 0.01) {
            EXPECT_NEAR(decode_display(encode_display(v, d), d), v, 1e-9);
        }
    }
}

TEST(Display, TableEncoderMatchesExactWithin2e6) {
    for (auto tf : {TransferFunction::kSrgb, TransferFunction::kGamma}) {
        DisplayParams d{tf, 2.2};
        detail::Encoder enc(d);
        double worst = 0.0;
        // Log-spaced over the whole domain, including the tail below the table.
        for (double v = 1e-9; v <= 1.0; v *= 1.001) {
            worst = std::max(
                worst,
                std::abs(enc(static_cast<float>(v)) - encode_display(static_cast<float>(v), d)));
        }
        EXPECT_LT(worst, 2e-6) << static_cast<int>(tf);
        EXPECT_EQ(enc(2.0f), 1.0f);
        EXPECT_EQ(enc(0.0f), 0.0f);
        EXPECT_EQ(enc(-1.0f), 0.0f);
    }
}

TEST(Display, FitGamutKeepsLuminanceAndHue) {
    float rgb[3] = {3.0f, 0.2f, 0.1f};
    const float y = 0.5f;
    ASSERT_TRUE(detail::fit_gamut(rgb, y));
    EXPECT_NEAR(std::max({rgb[0], rgb[1], rgb[2]}), 1.0f, 1e-6);
    EXPECT_GT(rgb[0], rgb[1]);  // still red
    float inside[3] = {0.5f, 0.4f, 0.3f};
    EXPECT_FALSE(detail::fit_gamut(inside, detail::luma(inside)));
    EXPECT_EQ(inside[0], 0.5f);
    float bright[3] = {5.0f, 5.0f, 0.0f};
    EXPECT_TRUE(detail::fit_gamut(bright, 2.0f));
    EXPECT_EQ(bright[2], 1.0f);  // luminance >= 1: white
}

TEST(Display, FaultScanCountsEachPixelOnce) {
    Image im(4, 1, 3, 1.0f);
    im.at(0, 0, 0) = std::nanf("");
    im.at(0, 0, 1) = -1.0f;  // same pixel: counts as non-finite only
    im.at(1, 0, 2) = -0.5f;
    im.at(2, 0, 1) = INFINITY;  // clamped, not replaced
    InputFaults f = detail::scan_faults(im);
    EXPECT_EQ(f.nonfinite_pixels, 1u);
    EXPECT_EQ(f.clamped_pixels, 1u);
    EXPECT_EQ(f.negative_pixels, 1u);
    Image clean = detail::sanitized_copy(im, 7.0f);
    for (float v : clean.data()) {
        EXPECT_TRUE(std::isfinite(v) && v >= 0.0f);
    }
    EXPECT_EQ(clean.at(2, 0, 1), 7.0f);
    EXPECT_EQ(clean.at(0, 0, 0), 0.0f);
    EXPECT_EQ(clean.at(3, 0, 0), 1.0f);
    EXPECT_EQ(detail::max_finite_colour(im), 1.0f);
    // -inf is replaced (there is no "most negative radiance"); NaN beside +inf wins.
    Image mixed(2, 1, 3, 1.0f);
    mixed.at(0, 0, 0) = -INFINITY;
    mixed.at(1, 0, 0) = INFINITY;
    mixed.at(1, 0, 1) = std::nanf("");
    InputFaults g = detail::scan_faults(mixed);
    EXPECT_EQ(g.nonfinite_pixels, 2u);
    EXPECT_EQ(g.clamped_pixels, 0u);
}

TEST(Display, OctaveTableInterpolatesSmoothFunctions) {
    detail::OctaveTable t;
    t.build(-10, 10, [](double x) { return std::sqrt(x); });
    for (double x = 0.001; x < 1000.0; x *= 1.37) {
        EXPECT_NEAR(t(static_cast<float>(x)), std::sqrt(x), 1e-6 * std::sqrt(x) + 1e-7) << x;
    }
    EXPECT_FLOAT_EQ(t(1e-6f), std::sqrt(std::ldexp(1.0, -10)));  // clamped below
    EXPECT_FLOAT_EQ(t(1e6f), 32.0f);                             // clamped above
}

}  // namespace
}  // namespace hdr::tonemap
