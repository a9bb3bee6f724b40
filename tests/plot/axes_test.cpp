// SPDX-License-Identifier: MIT
// The axis routine both plots share (libhdr/src/plot/axes_impl.h).

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "plot/axes_impl.h"

namespace hdr::plot::detail {
namespace {

TEST(PlotAxes, NiceTicksStepByOneTwoOrFiveTimesAPowerOfTen) {
    EXPECT_EQ(nice_ticks(0.0, 255.0, 8), (std::vector<double>{0, 50, 100, 150, 200, 250}));
    EXPECT_EQ(nice_ticks(-5.3, 0.2, 6), (std::vector<double>{-5, -4, -3, -2, -1, 0}));
    EXPECT_EQ(format_tick(-1e-17), "0");
    EXPECT_EQ(format_tick(2.5), "2.5");
}

TEST(PlotAxes, TicksAndLabelsGoOutsideTheAreaOnTheirSide) {
    const cv::Rect area(60, 30, 200, 100);
    auto ink_in = [](const cv::Mat& m, const cv::Rect& r) {
        int n = 0;
        for (int y = r.y; y < r.y + r.height; ++y) {
            for (int x = r.x; x < r.x + r.width; ++x) {
                n += m.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255);
            }
        }
        return n;
    };
    const std::vector<Tick> ticks = {{80, "10"}, {120, "20"}};
    AxisStyle style;
    for (Side side : {Side::kLeft, Side::kRight, Side::kBottom}) {
        cv::Mat m(200, 320, CV_8UC3, cv::Scalar(255, 255, 255));
        draw_axis(m, area, side, ticks, style);
        const cv::Rect outside = side == Side::kLeft    ? cv::Rect(0, 30, 60, 100)
                                 : side == Side::kRight ? cv::Rect(261, 30, 59, 100)
                                                        : cv::Rect(60, 131, 200, 69);
        EXPECT_GT(ink_in(m, outside), 20) << static_cast<int>(side);
        // Inside the frame (which the caller draws on the area's edge): nothing without a grid.
        const cv::Rect inside(61, 31, 198, 98);
        EXPECT_EQ(ink_in(m, inside), 0) << static_cast<int>(side);
    }
    style.grid = cv::Scalar(200, 200, 200);
    cv::Mat m(200, 320, CV_8UC3, cv::Scalar(255, 255, 255));
    draw_axis(m, area, Side::kBottom, ticks, style);
    EXPECT_EQ(m.at<cv::Vec3b>(70, 80), cv::Vec3b(200, 200, 200));  // a grid line at x = 80
}

}  // namespace
}  // namespace hdr::plot::detail
