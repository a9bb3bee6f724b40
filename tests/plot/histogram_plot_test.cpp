// SPDX-License-Identifier: MIT
#include "hdr/plot/histogram_plot.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace hdr::plot {
namespace {

// Fraction of pixels in the column band [x0, x1) that differ from white.
double ink(const Image& im, int x0, int x1) {
    size_t n = 0;
    size_t inked = 0;
    for (int y = 40; y < im.height() - 50; ++y) {
        for (int x = x0; x < x1; ++x, ++n) {
            const float* p = im.pixel(x, y);
            inked += p[0] < 0.99f || p[1] < 0.99f || p[2] < 0.99f;
        }
    }
    return static_cast<double>(inked) / static_cast<double>(n);
}

TEST(HistogramPlot, BarsAppearWhereTheHistogramHasCounts) {
    HistogramPlotData d;
    d.histogram.log_min = std::log(1e-2);
    d.histogram.log_max = std::log(1e4);
    d.histogram.counts.assign(100, 0.0);
    for (int i = 0; i < 50; ++i) {
        d.histogram.counts[static_cast<size_t>(i)] = 100.0;  // the lower half only
    }
    auto plot = draw_histogram_plot(d, 800, 500);
    ASSERT_TRUE(plot.ok()) << plot.error();
    const Image& im = *plot;
    ASSERT_EQ(im.width(), 800);
    ASSERT_EQ(im.height(), 500);
    ASSERT_EQ(im.channels(), 3);
    // Plot area spans x = 60..750; the left half is filled with bars, the right is empty.
    EXPECT_GT(ink(im, 100, 350), 0.8);
    EXPECT_LT(ink(im, 450, 700), 0.05);
    for (float v : im.data()) {
        ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
    }
}

TEST(HistogramPlot, EmptyHistogramGivesAxesOnly) {
    auto plot = draw_histogram_plot(HistogramPlotData{}, 300, 200);
    ASSERT_TRUE(plot.ok()) << plot.error();
    EXPECT_EQ(plot->width(), 300);
    EXPECT_LT(ink(*plot, 80, 220), 0.05);
}

TEST(HistogramPlot, NonFiniteDataIsDrawnAsEmpty) {
    HistogramPlotData d;
    d.histogram.log_min = std::log(1e-2);
    d.histogram.log_max = std::log(1e4);
    d.histogram.counts.assign(100, std::numeric_limits<double>::quiet_NaN());
    d.histogram.counts[10] = std::numeric_limits<double>::infinity();
    d.histogram.counts[20] = -5.0;
    d.curve = {{std::numeric_limits<double>::quiet_NaN(), 0.5, 50.0},
               {1.0, std::numeric_limits<double>::infinity(), 100.0}};
    auto plot = draw_histogram_plot(d, 400, 300);
    ASSERT_TRUE(plot.ok()) << plot.error();
    EXPECT_LT(ink(*plot, 80, 330), 0.05);  // no bars, no curve
    HistogramPlotData bad_range;
    bad_range.histogram.log_min = 0.0;
    bad_range.histogram.log_max = std::numeric_limits<double>::infinity();
    bad_range.histogram.counts.assign(10, 1.0);
    auto axes = draw_histogram_plot(bad_range, 400, 300);
    ASSERT_TRUE(axes.ok()) << axes.error();
    EXPECT_LT(ink(*axes, 80, 330), 0.05);
}

// A canvas far larger than the machine's memory (200000 x 200000 x 3 bytes = 120 GB; the
// kernel refuses such an allocation outright): OpenCV's allocation failure comes back as an
// error instead of an exception.
TEST(HistogramPlot, AllocationFailureIsAnErrorNotAnException) {
    Result<Image> plot = make_error(ErrorCode::kInvalidArgument, "", "unset");
    EXPECT_NO_THROW(plot = draw_histogram_plot(HistogramPlotData{}, 200000, 200000));
    ASSERT_FALSE(plot.ok());
    EXPECT_EQ(plot.error().code, ErrorCode::kInternal);
    EXPECT_NE(plot.error().message.find("histogram plot 200000x200000"), std::string::npos)
        << plot.error().message;
}

}  // namespace
}  // namespace hdr::plot
