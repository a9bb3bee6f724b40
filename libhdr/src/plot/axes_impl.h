// SPDX-License-Identifier: MIT
#pragma once

// Private helpers shared by the plots: the one axis/tick routine, nice tick values, the
// BGR canvas to RGB Image conversion, and the guard that keeps OpenCV's exceptions inside.
// Drawing is OpenCV's (the only OpenCV use in plot, STYLE.md §1).

#include <new>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "hdr/core/error.h"
#include "hdr/core/image.h"

namespace hdr::plot::detail {

/// The Hershey font every plot uses.
inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/// Which edge of the plot area an axis runs along.
enum class Side { kLeft, kBottom, kRight };

/// A tick: its pixel position along the axis (x for kBottom, y for kLeft and kRight) and
/// its label (empty: a mark only).
struct Tick {
    int at = 0;
    std::string label;
};

struct AxisStyle {
    cv::Scalar ink{0, 0, 0};         ///< ticks and labels (BGR)
    std::optional<cv::Scalar> grid;  ///< grid lines across the plot area at each tick (BGR)
    double font_scale = 0.4;
    int tick_length = 5;  ///< pixels outwards from the axis line
    int label_gap = 8;    ///< pixels from the axis line to the label's near edge
};

/// Draws the ticks of one axis of `area` (grid line, tick mark, label). Labels are centred on
/// their tick along the axis; left labels are right-aligned against the axis, right and
/// bottom labels start `label_gap` pixels out. The frame itself is the caller's (cv::rectangle),
/// so that it can be drawn over or under the data.
void draw_axis(cv::Mat& canvas,
               const cv::Rect& area,
               Side side,
               std::span<const Tick> ticks,
               const AxisStyle& style);

/// Tick values at a "nice" step (1, 2 or 5 × 10^k) giving about `target` ticks over
/// [lo, hi], from the first multiple of the step at or above lo. Preconditions: hi > lo,
/// target >= 1.
std::vector<double> nice_ticks(double lo, double hi, int target);

/// A tick value as "%g", with values within 1e-12 of 0 written "0" (not "-1e-17").
std::string format_tick(double v);

/// A text label with its top-left corner's baseline at `origin` (cv::putText, anti-aliased).
void draw_text(cv::Mat& canvas,
               const std::string& text,
               cv::Point origin,
               double font_scale,
               const cv::Scalar& colour);

/// The 8-bit BGR canvas as an RGB Image with values code / 255 (exactly the codes again when
/// written as 8-bit PNG by io::write_image).
Image to_image(const cv::Mat& bgr);

/// Runs `draw` (returning an Image), turning OpenCV's exceptions and allocation failures into
/// kInternal errors naming `what` (STYLE.md §4: nothing is thrown out of the library).
template <typename Draw>
Result<Image> guarded(const std::string& what, Draw&& draw) {
    try {
        return draw();
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, what, std::string("OpenCV: ") + e.what());
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kInternal, what, "out of memory");
    }
}

}  // namespace hdr::plot::detail
