// SPDX-License-Identifier: MIT
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "plot/axes_impl.h"

namespace hdr::plot::detail {

void draw_axis(cv::Mat& canvas,
               const cv::Rect& area,
               Side side,
               std::span<const Tick> ticks,
               const AxisStyle& style) {
    const int left = area.x;
    const int right = area.x + area.width;
    const int top = area.y;
    const int bottom = area.y + area.height;
    for (const Tick& t : ticks) {
        int base = 0;
        const cv::Size ts = t.label.empty()
                                ? cv::Size()
                                : cv::getTextSize(t.label, kFont, style.font_scale, 1, &base);
        cv::Point label_at;
        switch (side) {
            case Side::kLeft:
                if (style.grid) {
                    cv::line(canvas, {left, t.at}, {right, t.at}, *style.grid, 1);
                }
                cv::line(canvas, {left - style.tick_length, t.at}, {left, t.at}, style.ink, 1);
                label_at = {left - style.label_gap - ts.width, t.at + ts.height / 2};
                break;
            case Side::kRight:
                if (style.grid) {
                    cv::line(canvas, {left, t.at}, {right, t.at}, *style.grid, 1);
                }
                cv::line(canvas, {right, t.at}, {right + style.tick_length, t.at}, style.ink, 1);
                label_at = {right + style.label_gap, t.at + ts.height / 2};
                break;
            case Side::kBottom:
                if (style.grid) {
                    cv::line(canvas, {t.at, top}, {t.at, bottom}, *style.grid, 1);
                }
                cv::line(canvas, {t.at, bottom}, {t.at, bottom + style.tick_length}, style.ink, 1);
                label_at = {t.at - ts.width / 2, bottom + style.label_gap + ts.height};
                break;
        }
        if (!t.label.empty()) {
            draw_text(canvas, t.label, label_at, style.font_scale, style.ink);
        }
    }
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
    const double raw = (hi - lo) / target;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    double step = 10.0 * p;
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
        if (m * p >= raw) {
            step = m * p;
            break;
        }
    }
    std::vector<double> out;
    // Accumulated as before the plots shared this routine (t += step), so the tick values,
    // and with them the labels, stay as they were.
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9; t += step) {
        out.push_back(t);
    }
    return out;
}

std::string format_tick(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
    return buf;
}

void draw_text(cv::Mat& canvas,
               const std::string& text,
               cv::Point origin,
               double font_scale,
               const cv::Scalar& colour) {
    cv::putText(canvas, text, origin, kFont, font_scale, colour, 1, cv::LINE_AA);
}

Image to_image(const cv::Mat& bgr) {
    Image out(bgr.cols, bgr.rows, 3);
    for (int y = 0; y < bgr.rows; ++y) {
        const auto* s = bgr.ptr<cv::Vec3b>(y);
        float* d = out.row(y);
        for (int x = 0; x < bgr.cols; ++x) {
            d[3 * x + 0] = s[x][2] / 255.0f;
            d[3 * x + 1] = s[x][1] / 255.0f;
            d[3 * x + 2] = s[x][0] / 255.0f;
        }
    }
    return out;
}

}  // namespace hdr::plot::detail
