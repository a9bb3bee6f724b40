// SPDX-License-Identifier: MIT
#include "hdr/plot/response_plot.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "plot/axes_impl.h"

namespace hdr::plot {
namespace {

using detail::Side;
using detail::Tick;

// Margins around the plot area, in pixels: room for the tick labels and the axis titles.
constexpr int kLeft = 70;
constexpr int kRight = 20;
constexpr int kTop = 20;
constexpr int kBottom = 55;

/// "ln exposure" rotated along the left edge, centred on the plot area.
void draw_vertical_title(cv::Mat& img, const std::string& s, const cv::Rect& area, double scale) {
    int base = 0;
    const cv::Size ts = cv::getTextSize(s, detail::kFont, scale, 1, &base);
    cv::Mat label(ts.height + base + 4, ts.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    detail::draw_text(label, s, {2, ts.height + 1}, scale, cv::Scalar(0, 0, 0));
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = 4;
    const int y0 = std::max(0, area.y + area.height / 2 - rotated.rows / 2);
    if (x0 + rotated.cols <= img.cols && y0 + rotated.rows <= img.rows) {
        rotated.copyTo(img(cv::Rect(x0, y0, rotated.cols, rotated.rows)));
    }
}

Image draw(const response::ResponseCurve& curve, int W, int H) {
    double lo = curve.g[0][0];
    double hi = lo;
    for (const auto& g : curve.g) {
        for (double v : g) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    if (hi - lo < 1e-9) {
        hi = lo + 1.0;
    }
    const cv::Rect area(kLeft, kTop, W - kLeft - kRight, H - kTop - kBottom);
    const int pw = area.width;
    const int ph = area.height;
    const double zmax = curve.levels - 1;
    auto px = [&](double z) { return kLeft + static_cast<int>(std::lround(z / zmax * pw)); };
    auto py = [&](double g) {
        return kTop + static_cast<int>(std::lround((hi - g) / (hi - lo) * ph));
    };

    // OpenCV draws in BGR; colours below are BGR, and to_image swaps them to RGB.
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar axis(0, 0, 0);
    detail::AxisStyle style;
    style.ink = axis;
    style.grid = cv::Scalar(225, 225, 225);

    std::vector<Tick> yticks;
    for (double t : detail::nice_ticks(lo, hi, 6)) {
        yticks.push_back({py(t), detail::format_tick(t)});
    }
    detail::draw_axis(img, area, Side::kLeft, yticks, style);
    std::vector<Tick> xticks;
    for (double t : detail::nice_ticks(0.0, zmax, 8)) {
        xticks.push_back({px(t), detail::format_tick(t)});
    }
    detail::draw_axis(img, area, Side::kBottom, xticks, style);
    cv::rectangle(img, {kLeft, kTop}, {kLeft + pw, kTop + ph}, axis, 1);

    // Axis titles: "code value" below, "ln exposure" rotated along the left edge.
    {
        const std::string s = "code value";
        int base = 0;
        const cv::Size ts = cv::getTextSize(s, detail::kFont, 0.55, 1, &base);
        detail::draw_text(img, s, {kLeft + pw / 2 - ts.width / 2, H - 10}, 0.55, axis);
    }
    draw_vertical_title(img, "ln exposure", area, 0.55);

    // Curves, R G B (BGR scalars), and the legend.
    const cv::Scalar colours[3] = {
        cv::Scalar(0, 0, 220), cv::Scalar(0, 160, 0), cv::Scalar(220, 0, 0)};
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        const std::vector<double>& g = curve.g[static_cast<size_t>(c)];
        std::vector<cv::Point> pts;
        pts.reserve(static_cast<size_t>(curve.levels));
        // Long (16-bit) curves: one vertex per horizontal pixel is enough.
        const int stride = std::max(1, curve.levels / std::max(1, pw));
        for (int z = 0; z < curve.levels; z += stride) {
            pts.emplace_back(px(z), py(g[static_cast<size_t>(z)]));
        }
        pts.emplace_back(px(zmax), py(g.back()));
        cv::polylines(img, pts, false, colours[c], 2, cv::LINE_AA);
        const int ly = kTop + 18 + 20 * c;
        cv::line(img, {kLeft + 15, ly}, {kLeft + 45, ly}, colours[c], 2, cv::LINE_AA);
        detail::draw_text(img, names[c], {kLeft + 52, ly + 5}, 0.5, axis);
    }
    return detail::to_image(img);
}

}  // namespace

Result<void> ResponsePlotOptions::validate() const {
    if (width < 200 || height < 150) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "plot size " + std::to_string(width) + "x" + std::to_string(height) +
                              " is below the minimum 200x150");
    }
    return {};
}

Result<Image> draw_response_plot(const response::ResponseCurve& curve,
                                 const ResponsePlotOptions& options) {
    HDR_RETURN_IF_ERROR(curve.validate());
    HDR_RETURN_IF_ERROR(options.validate());
    return detail::guarded("response plot",
                           [&] { return draw(curve, options.width, options.height); });
}

}  // namespace hdr::plot
