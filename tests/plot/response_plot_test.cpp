// SPDX-License-Identifier: MIT
#include "hdr/plot/response_plot.h"

#include <cmath>

#include <gtest/gtest.h>

#include "support/synthetic_stack.h"

namespace hdr::plot {
namespace {

using response::ResponseCurve;

TEST(ResponsePlot, DrawsThreeColouredCurves) {
    const ResponseCurve curve = test::true_response(test::SyntheticStackParams{});
    auto plot = draw_response_plot(curve);
    ASSERT_TRUE(plot.ok()) << plot.error();
    const Image& img = *plot;
    EXPECT_EQ(img.width(), 800);
    EXPECT_EQ(img.height(), 600);
    ASSERT_EQ(img.channels(), 3);
    // Pixels of each curve colour (RGB): strong red, green and blue exist.
    int red = 0;
    int green = 0;
    int blue = 0;
    for (int y = 0; y < img.height(); ++y) {
        for (int x = 0; x < img.width(); ++x) {
            const float* p = img.pixel(x, y);
            const int r = static_cast<int>(std::lround(p[0] * 255.0f));
            const int g = static_cast<int>(std::lround(p[1] * 255.0f));
            const int b = static_cast<int>(std::lround(p[2] * 255.0f));
            red += r > 180 && g < 60 && b < 60;
            green += g > 120 && r < 60 && b < 60;
            blue += b > 180 && g < 60 && r < 60;
        }
    }
    EXPECT_GT(red, 300);
    EXPECT_GT(green, 300);
    EXPECT_GT(blue, 300);
    // 8-bit colours / 255, so that an 8-bit PNG holds exactly the drawn codes.
    for (float v : img.data()) {
        ASSERT_EQ(std::lround(v * 255.0f) / 255.0f, v);
    }
}

TEST(ResponsePlot, SixteenBitCurveAndCustomSize) {
    ResponsePlotOptions opts;
    opts.width = 400;
    opts.height = 300;
    auto plot = draw_response_plot(ResponseCurve::linear(65536), opts);
    ASSERT_TRUE(plot.ok()) << plot.error();
    EXPECT_EQ(plot->width(), 400);
    EXPECT_EQ(plot->height(), 300);
}

TEST(ResponsePlot, BadCurveOrSizeIsAnError) {
    ResponseCurve bad = ResponseCurve::linear(256);
    bad.g[1][7] = std::nan("");
    auto r = draw_response_plot(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    ResponsePlotOptions tiny;
    tiny.width = 10;
    auto t = draw_response_plot(ResponseCurve::linear(256), tiny);
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(t.error().message.find("10x600"), std::string::npos) << t.error();
}

}  // namespace
}  // namespace hdr::plot
