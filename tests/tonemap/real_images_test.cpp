// SPDX-License-Identifier: MIT
// The operators on the project's real HDR images (../shared/data/hdr, see its README).

#include <cmath>

#include <gtest/gtest.h>

#include "hdr/io/exr.h"
#include "hdr/io/rgbe.h"
#include "hdr/plot/histogram_plot.h"
#include "hdr/tonemap/linear.h"
#include "hdr/tonemap/ward_histogram.h"

#include "support/test_support.h"

namespace hdr::tonemap {
namespace {

Result<Image> load(const std::string& rel) {
    const std::string path = test::shared_data(rel);
    if (rel.ends_with(".exr")) {
        return io::read_exr(path);
    }
    return io::read_rgbe(path);
}

void expect_valid_display_image(const Image& im, const std::string& what) {
    ASSERT_FALSE(im.empty()) << what;
    for (float v : im.data()) {
        ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f) << what;
    }
}

void expect_curve_properties(const WardReport& rep, bool bounded_slope, const std::string& what) {
    const WardCurve& c = rep.curve;
    // The paper's ceiling loop stops once a pass trims at most 2.5% of the original total T0,
    // so the final slope is at most 1 + 0.025 T0 / T (T the trimmed total).
    double trimmed = 0.0;
    for (double b : rep.adjusted) {
        trimmed += b;
    }
    const double bound = trimmed > 0.0 ? 1.0 + 0.025 * rep.histogram.total() / trimmed : 1.0;
    double prev = 0.0;
    for (double b = c.bw_min; b < c.bw_max; b += 0.02) {
        const double ld = c.display_luminance(std::exp(b));
        // pcond's linear mode shows Ld = s Lw from black (linear_from_zero).
        EXPECT_GE(ld, (c.linear && c.linear_from_zero ? 0.0 : c.ld_min) - 1e-9) << what;
        EXPECT_LE(ld, c.ld_max + 1e-9) << what;
        EXPECT_GE(ld, prev * (1.0 - 1e-12)) << what << " at ln L = " << b;  // monotone
        if (bounded_slope && prev > 0.0) {
            EXPECT_LE((std::log(ld) - std::log(prev)) / 0.02, bound + 1e-6) << what;
        }
        prev = ld;
    }
}

class RealImages : public ::testing::TestWithParam<const char*> {};

TEST_P(RealImages, WardPlainAndHumanGiveValidImages) {
    const std::string rel = GetParam();
    auto im = load(rel);
    ASSERT_TRUE(im.ok()) << im.error();
    WardParams p;
    // The .hdr files are 360° x 180° lat-long panoramas (README); the EXRs are photographs.
    if (rel.ends_with(".hdr")) {
        p.fov_degrees = 360.0;
    }
    auto plain = tonemap_ward(*im, p);
    ASSERT_TRUE(plain.ok()) << plain.error();
    expect_valid_display_image(plain->image, rel);
    expect_curve_properties(plain->report, true, rel);
    p.human = HumanVisibility::all();
    auto human = tonemap_ward(*im, p);
    ASSERT_TRUE(human.ok()) << human.error();
    expect_valid_display_image(human->image, rel + " human");
    expect_curve_properties(human->report, false, rel + " human");
    EXPECT_EQ(human->image.width(), im->width());
    EXPECT_EQ(human->image.channels(), 3);
    auto plot = hdr::plot::draw_histogram_plot(
        {human->report.histogram, human->report.adjusted, human->report.curve_points});
    ASSERT_TRUE(plot.ok()) << plot.error();
    expect_valid_display_image(*plot, rel + " plot");
}

TEST_P(RealImages, LinearLowerRangeClipsMoreThanWholeRange) {
    auto im = load(GetParam());
    ASSERT_TRUE(im.ok()) << im.error();
    auto whole = tonemap_linear(*im, LinearParams{});
    LinearParams lower;
    lower.mode = LinearMode::kLowerRange;
    lower.range_fraction = 0.001;
    auto part = tonemap_linear(*im, lower);
    ASSERT_TRUE(whole.ok() && part.ok());
    expect_valid_display_image(part->image, GetParam());
    EXPECT_EQ(whole->report.clipped_pixels, 0u);
    EXPECT_GT(part->report.clipped_pixels, 0u);
}

INSTANTIATE_TEST_SUITE_P(SharedData,
                         RealImages,
                         ::testing::Values("hdr/grace.hdr",
                                           "hdr/uffizi.hdr",
                                           "hdr/Desk.exr",
                                           "hdr/Cannon.exr",
                                           "hdr/BrightRings.exr"));

TEST(RealImagesFaults, DeskNegativeValuesAreCountedAndHandled) {
    // README: Desk.exr contains small negative values (min -0.0119).
    auto im = load("hdr/Desk.exr");
    ASSERT_TRUE(im.ok()) << im.error();
    auto r = tonemap_ward(*im, WardParams{});
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r->report.faults.negative_pixels, 0u);
    EXPECT_EQ(r->report.faults.nonfinite_pixels, 0u);
}

TEST(RealImagesGlare, PanoramaGlareUsesTheWholeSphereOfSamples) {
    // Grace Cathedral at 360°: one sample per pixel (the grid is capped at 256 x 128).
    auto im = load("hdr/grace.hdr");
    ASSERT_TRUE(im.ok()) << im.error();
    WardParams p;
    p.fov_degrees = 360.0;
    p.human.glare = true;
    auto r = tonemap_ward(*im, p);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->report.foveal_width, 256);  // capped at the image width
    EXPECT_EQ(r->report.foveal_height, 128);
    EXPECT_TRUE(r->report.applied.glare);
}

}  // namespace
}  // namespace hdr::tonemap
