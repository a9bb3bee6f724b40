// SPDX-License-Identifier: MIT
#pragma once

/// A plot of a camera response curve, for eyeballing a calibration.
///
/// Use this for: a quick look at the three recovered curves (`hdr-merge --plot`, which writes
/// the image with io::write_image). Not for: publication figures (no anti-aliased fonts,
/// fixed layout), or files (this returns the picture; writing it is the caller's).

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/response/response_curve.h"

namespace hdr::plot {

struct ResponsePlotOptions {
    int width = 800;   ///< pixels, >= 200
    int height = 600;  ///< pixels, >= 150

    /// kInvalidArgument below the minimum size.
    Result<void> validate() const;
};

/// Draws g_R, g_G, g_B (red, green, blue lines) against code value on labelled axes ("code
/// value" horizontally, "ln exposure" vertically, with ticks and a grid) with a legend, into
/// a `width` x `height` RGB image with values in [0, 1] (8-bit colours / 255: written as an
/// 8-bit PNG by io::write_image they are the drawn codes exactly). Curves of more levels than
/// the plot is wide (16-bit) are drawn with one vertex per pixel column.
/// Errors: kInvalidData for a curve that fails validate(), kInvalidArgument for bad options,
/// kInternal when OpenCV's drawing or the allocation fails. Nothing is thrown.
Result<Image> draw_response_plot(const response::ResponseCurve& curve,
                                 const ResponsePlotOptions& options = {});

}  // namespace hdr::plot
