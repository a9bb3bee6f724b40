// SPDX-License-Identifier: MIT
#pragma once

/// A picture of what a tone-mapping operator did: the log-luminance histogram as bars, the
/// trimmed histogram (Ward) over it, and the mapping curve (world log luminance -> display
/// value) as a line, with axes labelled in decades.
///
/// Use this for: `tone-map --histogram-out` (which writes the image with io::write_image), and
/// for looking at a report. Not for: analysis (read the report's numbers instead), or files
/// (this returns the picture; writing it is the caller's).

#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/tonemap/display.h"

namespace hdr::plot {

struct HistogramPlotData {
    tonemap::LogHistogram histogram;         ///< bars
    std::vector<double> adjusted;            ///< optional second set of bars over the same bins
    std::vector<tonemap::CurvePoint> curve;  ///< the mapping: world luminance -> display value v
    const char* world_unit = "cd/m2";        ///< label of the x axis unit
};

/// Draws the plot into a `width` x `height` RGB image with values in [0, 1] (sRGB-encoded
/// colours, 8-bit codes / 255, ready for io::write_image). Preconditions (HDR_CHECK):
/// width >= 200, height >= 150. An empty histogram gives a plot with axes only; non-finite or
/// negative counts are drawn as 0 and curve points that are not finite are left out.
/// Errors: kInternal when the canvas cannot be allocated or OpenCV's drawing fails (the
/// message says which); nothing is thrown.
Result<Image> draw_histogram_plot(const HistogramPlotData& data, int width = 800, int height = 500);

}  // namespace hdr::plot
