// SPDX-License-Identifier: MIT
#pragma once

/// Linear tone reproduction: one scale factor for the whole image, then clipping.
///
/// Use this for: the "linear mapping" baselines of the tone-mapping literature (the whole
/// range, or only its lower part, as in the comparisons of Ward Larson, Rushmeier & Piatko
/// 1997), a fixed
/// exposure, or a percentile-based white point. Not for: scenes whose dynamic range exceeds the
/// display's when both ends must stay visible (use `ward_histogram.h`).
///
/// Definitions (Y is Rec.709 luminance of the input, M the largest colour channel value of the
/// whole image, both in the input's own units):
///   - white point W: the value that maps to display white (v = 1);
///     kWholeRange: W = M (the largest value the image holds is white, nothing clips);
///     kLowerRange: W = F · M. "The lower fraction F of the dynamic range" is measured in
///       linear terms from zero (scene-referred values have a true zero), so F = 1 is the whole
///       range and F = 0.001 maps the lower 0.1% of [0, M] linearly and clips the rest;
///     kPercentile: W = the P-th percentile of Y over all pixels (nearest rank);
///     kExposure: W = 1 (input value 1 is white), so only the exposure below applies.
///   - v = Y · 2^exposure_stops / W per pixel, applied to R, G and B alike (hue kept);
///   - clipping: a pixel whose largest channel exceeds 1 is desaturated towards the grey of the
///     same luminance until it fits (luminance kept, up to Y = 1; brighter pixels are white).
///   - W <= 0 (a zero image) gives a black image, not a division by zero.

#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/tonemap/display.h"

namespace hdr::tonemap {

enum class LinearMode { kWholeRange, kLowerRange, kPercentile, kExposure };

struct LinearParams {
    LinearMode mode = LinearMode::kWholeRange;
    /// kLowerRange: fraction F of [0, M] mapped linearly, in (0, 1].
    double range_fraction = 1.0;
    /// kPercentile: percentile P of pixel luminance mapped to white, in (0, 100].
    double percentile = 99.0;
    /// Extra exposure in stops (any mode), |stops| <= 64.
    double exposure_stops = 0.0;
    DisplayParams display;
    /// Worker threads (a TBB arena; 0 = all available).
    int threads = 0;

    Result<void> validate() const;
};

struct LinearReport {
    InputFaults faults;
    double max_value = 0.0;         ///< M, the largest colour channel value (after fault handling)
    double white = 0.0;             ///< W, the luminance mapped to v = 1 (before exposure)
    double scale = 0.0;             ///< v = scale · Y (0 for a black image)
    size_t clipped_pixels = 0;      ///< pixels whose largest channel exceeded 1 before clipping
    LogHistogram histogram;         ///< ln Y over (a subsample of) pixels with Y > 0, 100 bins
    std::vector<CurvePoint> curve;  ///< the mapping at the histogram's bin centres
};

struct LinearResult {
    Image image;  ///< encoded display values in [0, 1]; 3 channels (1 for grey input)
    LinearReport report;
};

/// Maps `image` (1, 3 or 4 channels, RGB radiance in any unit; alpha is dropped) linearly.
/// Errors: kInvalidArgument for invalid params, kUnsupported for other channel counts or an
/// empty image. Thread-safe (no shared state).
Result<LinearResult> tonemap_linear(const Image& image, const LinearParams& params);

/// The same, consuming `image`: its buffer is sanitised in place and reused for the result when
/// it has 1 or 3 channels (no second full-size allocation: on a 10-megapixel frame that saves
/// 120 MB of page faults). Results are identical to the const& overload.
Result<LinearResult> tonemap_linear(Image&& image, const LinearParams& params);

}  // namespace hdr::tonemap
