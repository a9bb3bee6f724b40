// SPDX-License-Identifier: MIT
#include "hdr/plot/histogram_plot.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "plot/axes_impl.h"

namespace hdr::plot {
namespace {

using detail::Side;
using detail::Tick;

// Colours (BGR, as OpenCV draws).
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kBarColour(200, 170, 120);      // light blue
const cv::Scalar kAdjustedColour(90, 120, 230);  // orange-red
const cv::Scalar kCurveColour(30, 30, 30);

double finite_count(double c) {
    return std::isfinite(c) && c > 0.0 ? c : 0.0;
}

/// The bars (and the adjusted bars over them) and the mapping curve, on the plot area; the
/// decade ticks of the bottom axis are added to `xticks`.
void draw_data(cv::Mat& canvas,
               const HistogramPlotData& data,
               const cv::Rect& area,
               std::vector<Tick>* xticks) {
    const int left = area.x;
    const int right = area.x + area.width;
    const int top = area.y;
    const int bottom = area.y + area.height;
    const tonemap::LogHistogram& hist = data.histogram;
    const size_t n = hist.counts.size();
    const double lo = hist.log_min / std::log(10.0);  // decades
    const double hi = hist.log_max / std::log(10.0);
    if (!(n > 0 && std::isfinite(lo) && std::isfinite(hi) && hi > lo)) {
        return;
    }
    auto x_of = [&](double log10_l) {
        return left + static_cast<int>(std::lround((log10_l - lo) / (hi - lo) * (right - left)));
    };
    double peak = 0.0;
    for (size_t i = 0; i < n; ++i) {
        peak = std::max(peak, finite_count(hist.counts[i]));
        if (i < data.adjusted.size()) {
            peak = std::max(peak, finite_count(data.adjusted[i]));
        }
    }
    peak = peak > 0.0 ? peak : 1.0;
    auto y_of_count = [&](double c) {
        return bottom -
               static_cast<int>(std::lround(finite_count(c) / peak * (bottom - top) * 0.95));
    };
    const double step = (hi - lo) / static_cast<double>(n);
    for (size_t i = 0; i < n; ++i) {
        const int x0 = x_of(lo + step * static_cast<double>(i));
        const int x1 = std::max(x0 + 1, x_of(lo + step * static_cast<double>(i + 1)) - 1);
        cv::rectangle(
            canvas, {x0, y_of_count(hist.counts[i])}, {x1, bottom}, kBarColour, cv::FILLED);
    }
    if (data.adjusted.size() == n) {
        for (size_t i = 0; i < n; ++i) {
            const int x0 = x_of(lo + step * static_cast<double>(i));
            const int x1 = x_of(lo + step * static_cast<double>(i + 1));
            const int y = y_of_count(data.adjusted[i]);
            cv::line(canvas, {x0, y}, {x1, y}, kAdjustedColour, 2);
        }
    }
    for (int d = static_cast<int>(std::ceil(lo)); d <= static_cast<int>(std::floor(hi)); ++d) {
        xticks->push_back({x_of(d), "1e" + std::to_string(d)});
    }
    // The mapping curve against the right-hand axis (display value 0..1).
    std::vector<cv::Point> pts;
    for (const tonemap::CurvePoint& p : data.curve) {
        if (p.world > 0.0 && std::isfinite(p.world) && std::isfinite(p.display_value)) {
            const double lx = std::log10(p.world);
            const int y = bottom - static_cast<int>(std::lround(
                                       std::clamp(p.display_value, 0.0, 1.0) * (bottom - top)));
            pts.emplace_back(x_of(lx), y);
        }
    }
    if (pts.size() >= 2) {
        cv::polylines(canvas, pts, false, kCurveColour, 2, cv::LINE_AA);
    }
}

Image draw(const HistogramPlotData& data, int width, int height) {
    // Drawn with OpenCV in BGR 8-bit, converted to our RGB float image at the end.
    cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Rect area(60, 30, width - 50 - 60, height - 45 - 30);
    const int left = area.x;
    const int top = area.y;
    detail::AxisStyle style;
    style.ink = kInk;

    // The frame first: the bars cover its bottom edge.
    cv::rectangle(canvas, area.tl(), area.br(), style.ink, 1);
    std::vector<Tick> xticks;
    draw_data(canvas, data, area, &xticks);
    detail::AxisStyle bottom_style = style;
    bottom_style.label_gap = 11;  // the decade labels sit lower than the response plot's
    detail::draw_axis(canvas, area, Side::kBottom, xticks, bottom_style);
    std::vector<Tick> yticks;
    for (int k = 0; k <= 4; ++k) {
        yticks.push_back({top + area.height - area.height * k / 4, std::to_string(k * 25) + "%"});
    }
    detail::draw_axis(canvas, area, Side::kRight, yticks, style);

    detail::draw_text(canvas,
                      std::string("world luminance (") + data.world_unit + ", log scale)",
                      {left, height - 8},
                      0.45,
                      style.ink);
    detail::draw_text(canvas, "histogram", {left + 5, top - 10}, 0.45, kBarColour);
    if (!data.adjusted.empty()) {
        detail::draw_text(canvas, "after ceiling", {left + 100, top - 10}, 0.45, kAdjustedColour);
    }
    detail::draw_text(
        canvas, "mapping (display value)", {left + 230, top - 10}, 0.45, kCurveColour);
    return detail::to_image(canvas);
}

}  // namespace

Result<Image> draw_histogram_plot(const HistogramPlotData& data, int width, int height) {
    HDR_CHECK(width >= 200 && height >= 150) << "plot size " << width << "x" << height;
    // OpenCV allocates the canvas and draws; neither its exceptions nor an allocation failure
    // may leave the library (STYLE.md §4).
    return detail::guarded("histogram plot " + std::to_string(width) + "x" + std::to_string(height),
                           [&] { return draw(data, width, height); });
}

}  // namespace hdr::plot
