// SPDX-License-Identifier: MIT
#include "hdr/tonemap/linear.h"

#include <cmath>

#include <gtest/gtest.h>

namespace hdr::tonemap {
namespace {

// A grey image whose pixel i (row-major) has value f(i).
template <typename F>
Image grey_image(int w, int h, F f) {
    Image im(w, h, 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            float v = f(y * w + x);
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) = v;
            }
        }
    }
    return im;
}

LinearParams linear_out(LinearMode mode) {
    LinearParams p;
    p.mode = mode;
    p.display.transfer = TransferFunction::kLinear;  // read v directly
    return p;
}

TEST(Linear, WholeRangeMapsMaximumToWhite) {
    Image im = grey_image(10, 10, [](int i) { return 0.5f + 3.0f * i; });  // max 297.5
    auto r = tonemap_linear(im, linear_out(LinearMode::kWholeRange));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_NEAR(r->report.max_value, 297.5, 1e-3);
    EXPECT_NEAR(r->image.at(9, 9, 1), 1.0f, 1e-6);
    EXPECT_NEAR(r->image.at(0, 0, 0), 0.5f / 297.5f, 1e-6);
    EXPECT_NEAR(r->image.at(3, 4, 2), (0.5f + 3.0f * 43) / 297.5f, 1e-6);
    EXPECT_EQ(r->report.clipped_pixels, 0u);
}

TEST(Linear, WholeRangeNeverClipsColours) {
    Image im(2, 1, 3, 0.0f);
    im.at(0, 0, 2) = 8.0f;  // pure blue: the largest value, but low luminance
    im.at(1, 0, 0) = im.at(1, 0, 1) = im.at(1, 0, 2) = 4.0f;
    auto r = tonemap_linear(im, linear_out(LinearMode::kWholeRange));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->report.clipped_pixels, 0u);
    EXPECT_NEAR(r->image.at(0, 0, 2), 1.0f, 1e-6);
    EXPECT_NEAR(r->image.at(1, 0, 1), 0.5f, 1e-6);
}

TEST(Linear, LowerRangeClipsAboveTheFraction) {
    // Luminance 0..999: F = 0.01 maps [0, 9.99] linearly and clips the rest.
    Image im = grey_image(1000, 1, [](int i) { return static_cast<float>(i); });
    LinearParams p = linear_out(LinearMode::kLowerRange);
    p.range_fraction = 0.01;
    auto r = tonemap_linear(im, p);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->report.white, 9.99, 1e-3);
    EXPECT_NEAR(r->image.at(5, 0, 0), 5.0 / 9.99, 1e-5);
    EXPECT_NEAR(r->image.at(9, 0, 0), 9.0 / 9.99, 1e-5);
    for (int x = 10; x < 1000; ++x) {
        ASSERT_EQ(r->image.at(x, 0, 1), 1.0f) << x;
    }
    EXPECT_EQ(r->report.clipped_pixels, 990u);  // 10..999 exceed white
}

TEST(Linear, PercentileAndExposure) {
    Image im = grey_image(100, 1, [](int i) { return static_cast<float>(i + 1); });  // 1..100
    LinearParams p = linear_out(LinearMode::kPercentile);
    p.percentile = 50.0;
    auto r = tonemap_linear(im, p);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->report.white, 50.0);  // nearest rank: the 50th of 100 values
    EXPECT_NEAR(r->image.at(24, 0, 0), 25.0 / 50.0, 1e-6);
    EXPECT_EQ(r->image.at(60, 0, 0), 1.0f);

    LinearParams e = linear_out(LinearMode::kExposure);
    e.exposure_stops = -3.0;  // value 8 -> 1
    auto re = tonemap_linear(im, e);
    ASSERT_TRUE(re.ok());
    EXPECT_NEAR(re->image.at(3, 0, 0), 4.0 / 8.0, 1e-6);
    EXPECT_NEAR(re->image.at(7, 0, 0), 1.0, 1e-6);
    EXPECT_EQ(re->image.at(50, 0, 0), 1.0f);
}

TEST(Linear, MonotoneInLuminanceWithSrgbOutput) {
    Image im = grey_image(4096, 1, [](int i) { return std::exp(0.01f * i); });
    LinearParams p;
    p.mode = LinearMode::kLowerRange;
    p.range_fraction = 0.001;
    auto r = tonemap_linear(im, p);
    ASSERT_TRUE(r.ok());
    for (int x = 1; x < 4096; ++x) {
        ASSERT_GE(r->image.at(x, 0, 0), r->image.at(x - 1, 0, 0)) << x;
    }
}

TEST(Linear, ColourClippingKeepsLuminance) {
    Image im(2, 1, 3);
    im.at(0, 0, 0) = 10.0f;  // saturated red, luminance 2.126
    im.at(1, 0, 0) = im.at(1, 0, 1) = im.at(1, 0, 2) = 2.0f;
    LinearParams p = linear_out(LinearMode::kExposure);
    p.exposure_stops = -2.0;  // red -> 2.5 (out of gamut), luminance 0.53
    auto r = tonemap_linear(im, p);
    ASSERT_TRUE(r.ok());
    const float* px = r->image.pixel(0, 0);
    EXPECT_NEAR(px[0], 1.0f, 1e-6);
    EXPECT_NEAR(0.2126f * px[0] + 0.7152f * px[1] + 0.0722f * px[2], 0.2126f * 2.5f, 1e-5);
    EXPECT_NEAR(px[1], px[2], 1e-6);  // desaturated towards grey, hue kept
    EXPECT_EQ(r->report.clipped_pixels, 1u);
}

TEST(Linear, BadPixelsAreCountedAndNeverReachTheOutput) {
    Image im = grey_image(8, 8, [](int i) { return 1.0f + i; });
    im.at(1, 1, 0) = std::nanf("");
    im.at(2, 2, 1) = -5.0f;
    im.at(3, 3, 2) = INFINITY;  // clamped to the largest finite value, 64
    auto r = tonemap_linear(im, LinearParams{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->report.faults.nonfinite_pixels, 1u);
    EXPECT_EQ(r->report.faults.clamped_pixels, 1u);
    EXPECT_EQ(r->report.faults.clamped_to, 64.0);
    EXPECT_EQ(r->report.faults.negative_pixels, 1u);
    for (float v : r->image.data()) {
        ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f);
    }
    EXPECT_NEAR(r->report.max_value, 64.0, 1e-4);
}

TEST(Linear, PlusInfinityIsTheBrightestValueNotABlackHole) {
    // A half EXR written past 65504 holds +inf where the scene was brightest (issue #20): the
    // pixel must map like the image's maximum (white), not to 0 (black).
    Image im = grey_image(8, 8, [](int i) { return 1.0f + i; });
    for (int c = 0; c < 3; ++c) {
        im.at(5, 5, c) = INFINITY;
    }
    auto r = tonemap_linear(im, linear_out(LinearMode::kWholeRange));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->report.faults.clamped_pixels, 1u);
    EXPECT_EQ(r->report.faults.to_string(), "1 +inf pixel clamped to 64");
    const float* hot = r->image.pixel(5, 5);
    const float* top = r->image.pixel(7, 7);  // the finite maximum, 64
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(hot[c], top[c]);
        EXPECT_GT(hot[c], 0.99f);
    }
}

TEST(Linear, ZeroAndConstantImagesAreValid) {
    auto zero = tonemap_linear(Image(5, 5, 3, 0.0f), LinearParams{});
    ASSERT_TRUE(zero.ok());
    for (float v : zero->image.data()) {
        ASSERT_EQ(v, 0.0f);
    }
    EXPECT_EQ(zero->report.scale, 0.0);
    auto flat = tonemap_linear(Image(5, 5, 3, 0.25f), LinearParams{});
    ASSERT_TRUE(flat.ok());
    for (float v : flat->image.data()) {
        ASSERT_NEAR(v, 1.0f, 1e-6);
    }
}

TEST(Linear, GreyAndAlphaInputs) {
    Image g(3, 1, 1);
    g.at(0, 0) = 1.0f;
    g.at(1, 0) = 2.0f;
    g.at(2, 0) = 4.0f;
    auto r = tonemap_linear(g, linear_out(LinearMode::kWholeRange));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->image.channels(), 1);
    EXPECT_NEAR(r->image.at(1, 0), 0.5f, 1e-6);
    Image rgba(2, 1, 4, 1.0f);
    rgba.at(0, 0, 3) = 0.0f;
    auto ra = tonemap_linear(rgba, LinearParams{});
    ASSERT_TRUE(ra.ok());
    EXPECT_EQ(ra->image.channels(), 3);
}

TEST(Linear, InvalidParametersAndShapesAreErrors) {
    Image im(2, 2, 3, 1.0f);
    LinearParams p;
    p.mode = LinearMode::kLowerRange;
    p.range_fraction = 0.0;
    EXPECT_EQ(tonemap_linear(im, p).error().code, ErrorCode::kInvalidArgument);
    p.range_fraction = 1.5;
    EXPECT_EQ(tonemap_linear(im, p).error().code, ErrorCode::kInvalidArgument);
    LinearParams q;
    q.mode = LinearMode::kPercentile;
    q.percentile = 0.0;
    EXPECT_EQ(tonemap_linear(im, q).error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(tonemap_linear(Image(2, 2, 2), LinearParams{}).error().code, ErrorCode::kUnsupported);
    EXPECT_EQ(tonemap_linear(Image(), LinearParams{}).error().code, ErrorCode::kUnsupported);
}

TEST(Linear, ReportCurveFollowsTheScale) {
    Image im = grey_image(64, 64, [](int i) { return 0.01f * (1 + i); });
    auto r = tonemap_linear(im, LinearParams{});
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->report.histogram.counts.size(), 100u);
    EXPECT_NEAR(r->report.histogram.total(), 64.0 * 64.0, 0.5);
    for (const CurvePoint& p : r->report.curve) {
        EXPECT_NEAR(p.display_value, std::min(1.0, p.world * r->report.scale), 1e-9);
    }
}

}  // namespace
}  // namespace hdr::tonemap

namespace hdr::tonemap {
namespace {

TEST(Linear, ConsumingOverloadGivesIdenticalResults) {
    Image im = grey_image(50, 40, [](int i) { return 0.01f * i; });
    im.at(3, 3, 2) = std::nanf("");
    LinearParams p;
    p.mode = LinearMode::kPercentile;
    p.percentile = 90.0;
    auto ref = tonemap_linear(im, p);
    Image copy = im;
    auto moved = tonemap_linear(std::move(copy), p);
    ASSERT_TRUE(ref.ok() && moved.ok());
    EXPECT_EQ(moved->report.faults.nonfinite_pixels, 1u);
    EXPECT_EQ(moved->report.white, ref->report.white);
    EXPECT_EQ(moved->report.histogram.counts, ref->report.histogram.counts);
    for (size_t i = 0; i < ref->image.data().size(); ++i) {
        ASSERT_EQ(ref->image.data()[i], moved->image.data()[i]) << i;
    }
}

}  // namespace
}  // namespace hdr::tonemap
