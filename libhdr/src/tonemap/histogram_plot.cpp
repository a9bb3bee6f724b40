// SPDX-License-Identifier: MIT
#include "hdr/tonemap/histogram_plot.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace hdr::tonemap {

namespace {

double finite_count(double c) {
    return std::isfinite(c) && c > 0.0 ? c : 0.0;
}

Image draw(const HistogramPlotData& data, int width, int height) {
    // Drawn with OpenCV in BGR 8-bit, converted to our RGB float image at the end.
    cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const int left = 60;
    const int right = width - 50;
    const int top = 30;
    const int bottom = height - 45;
    const cv::Scalar axis_colour(40, 40, 40);
    const cv::Scalar bar_colour(200, 170, 120);      // light blue
    const cv::Scalar adjusted_colour(90, 120, 230);  // orange-red
    const cv::Scalar curve_colour(30, 30, 30);
    const auto font = cv::FONT_HERSHEY_SIMPLEX;

    cv::rectangle(canvas, {left, top}, {right, bottom}, axis_colour, 1);
    const LogHistogram& hist = data.histogram;
    const size_t n = hist.counts.size();
    const double lo = hist.log_min / std::log(10.0);  // decades
    const double hi = hist.log_max / std::log(10.0);
    const bool have = n > 0 && std::isfinite(lo) && std::isfinite(hi) && hi > lo;
    auto x_of = [&](double log10_l) {
        return left + static_cast<int>(std::lround((log10_l - lo) / (hi - lo) * (right - left)));
    };
    if (have) {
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
                canvas, {x0, y_of_count(hist.counts[i])}, {x1, bottom}, bar_colour, cv::FILLED);
        }
        if (data.adjusted.size() == n) {
            for (size_t i = 0; i < n; ++i) {
                const int x0 = x_of(lo + step * static_cast<double>(i));
                const int x1 = x_of(lo + step * static_cast<double>(i + 1));
                const int y = y_of_count(data.adjusted[i]);
                cv::line(canvas, {x0, y}, {x1, y}, adjusted_colour, 2);
            }
        }
        // Decade ticks.
        for (int d = static_cast<int>(std::ceil(lo)); d <= static_cast<int>(std::floor(hi)); ++d) {
            const int x = x_of(d);
            cv::line(canvas, {x, bottom}, {x, bottom + 5}, axis_colour, 1);
            const std::string label = "1e" + std::to_string(d);
            cv::putText(
                canvas, label, {x - 14, bottom + 20}, font, 0.4, axis_colour, 1, cv::LINE_AA);
        }
        // The mapping curve against the right-hand axis (display value 0..1).
        std::vector<cv::Point> pts;
        for (const CurvePoint& p : data.curve) {
            if (p.world > 0.0 && std::isfinite(p.world) && std::isfinite(p.display_value)) {
                const double lx = std::log10(p.world);
                const int y = bottom - static_cast<int>(std::lround(
                                           std::clamp(p.display_value, 0.0, 1.0) * (bottom - top)));
                pts.emplace_back(x_of(lx), y);
            }
        }
        if (pts.size() >= 2) {
            cv::polylines(canvas, pts, false, curve_colour, 2, cv::LINE_AA);
        }
    }
    for (int k = 0; k <= 4; ++k) {
        const int y = bottom - (bottom - top) * k / 4;
        cv::line(canvas, {right, y}, {right + 5, y}, axis_colour, 1);
        cv::putText(canvas,
                    std::to_string(k * 25) + "%",
                    {right + 8, y + 4},
                    font,
                    0.4,
                    axis_colour,
                    1,
                    cv::LINE_AA);
    }
    cv::putText(canvas,
                std::string("world luminance (") + data.world_unit + ", log scale)",
                {left, height - 8},
                font,
                0.45,
                axis_colour,
                1,
                cv::LINE_AA);
    cv::putText(canvas, "histogram", {left + 5, top - 10}, font, 0.45, bar_colour, 1, cv::LINE_AA);
    if (!data.adjusted.empty()) {
        cv::putText(canvas,
                    "after ceiling",
                    {left + 100, top - 10},
                    font,
                    0.45,
                    adjusted_colour,
                    1,
                    cv::LINE_AA);
    }
    cv::putText(canvas,
                "mapping (display value)",
                {left + 230, top - 10},
                font,
                0.45,
                curve_colour,
                1,
                cv::LINE_AA);

    Image out(width, height, 3);
    for (int y = 0; y < height; ++y) {
        const cv::Vec3b* s = canvas.ptr<cv::Vec3b>(y);
        float* d = out.row(y);
        for (int x = 0; x < width; ++x) {
            d[3 * x + 0] = s[x][2] / 255.0f;
            d[3 * x + 1] = s[x][1] / 255.0f;
            d[3 * x + 2] = s[x][0] / 255.0f;
        }
    }
    return out;
}

}  // namespace

Result<Image> draw_histogram_plot(const HistogramPlotData& data, int width, int height) {
    HDR_CHECK(width >= 200 && height >= 150) << "plot size " << width << "x" << height;
    // OpenCV allocates the canvas and draws; neither its exceptions nor an allocation failure
    // may leave the library (STYLE.md §4).
    const std::string what =
        "histogram plot " + std::to_string(width) + "x" + std::to_string(height);
    try {
        return draw(data, width, height);
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, what, std::string("OpenCV: ") + e.what());
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kInternal, what, "out of memory");
    }
}

}  // namespace hdr::tonemap
