// SPDX-License-Identifier: MIT
#pragma once

// Private to libhdr/src/io: one pass over an image's values that finds what a format cannot
// hold, so that writers choose (EXR half or float) and report (WriteReport) without guessing.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iomanip>
#include <limits>
#include <span>
#include <sstream>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "hdr/core/image.h"

namespace hdr::io::detail {

// IEEE 754 binary16 (OpenEXR's half), rounded to nearest even as Imath::half does.
inline constexpr float kHalfMax = 65504.0f;       ///< largest finite half
inline constexpr float kHalfOverflow = 65520.0f;  ///< smallest magnitude that rounds to inf
/// Largest magnitude that rounds to 0: 2^-25, half of the smallest subnormal 2^-24 (a tie,
/// which goes to the even neighbour 0).
inline constexpr float kHalfUnderflow = 0x1p-25f;

/// A value for a message, 6 significant digits ("645120", "1.7e+38").
inline std::string format_number(double v) {
    std::ostringstream s;
    s << std::setprecision(6) << v;
    return s.str();
}

/// Counts over every channel value of an image against a range [lo, hi] of magnitudes.
struct ValueScan {
    double max_finite = 0;  ///< largest finite |v|
    size_t above = 0;       ///< finite v >= hi
    size_t below_neg = 0;   ///< finite v <= -hi
    size_t tiny = 0;        ///< 0 < |v| <= lo
    size_t negative = 0;    ///< v < 0, -inf included
    size_t nan = 0;
    size_t pos_inf = 0;
    size_t neg_inf = 0;

    size_t nonfinite() const { return nan + pos_inf + neg_inf; }
};

inline ValueScan merge_scans(ValueScan a, const ValueScan& b) {
    a.max_finite = std::max(a.max_finite, b.max_finite);
    a.above += b.above;
    a.below_neg += b.below_neg;
    a.tiny += b.tiny;
    a.negative += b.negative;
    a.nan += b.nan;
    a.pos_inf += b.pos_inf;
    a.neg_inf += b.neg_inf;
    return a;
}

/// One parallel pass over `image` (rows in parallel; the counts do not depend on the split).
inline ValueScan scan_values(const Image& image, float hi, float lo) {
    const size_t row_values = static_cast<size_t>(image.width()) * image.channels();
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, image.height(), 16),
        ValueScan{},
        [&](const tbb::blocked_range<int>& rows, ValueScan acc) {
            float peak = 0.0f;
            for (int y = rows.begin(); y < rows.end(); ++y) {
                const std::span<const float> row(image.row(y), row_values);
                for (const float v : row) {
                    const float a = std::fabs(v);
                    if (std::isnan(v)) {
                        ++acc.nan;
                        continue;
                    }
                    if (std::isinf(v)) {
                        ++(v > 0 ? acc.pos_inf : acc.neg_inf);
                        acc.negative += v < 0;
                        continue;
                    }
                    peak = std::max(peak, a);
                    acc.above += v >= hi;
                    acc.below_neg += v <= -hi;
                    acc.tiny += a > 0.0f && a <= lo;
                    acc.negative += v < 0.0f;
                }
            }
            acc.max_finite = std::max(acc.max_finite, static_cast<double>(peak));
            return acc;
        },
        merge_scans);
}

/// RGBE's limits per pixel (the exponent is shared): the largest channel m of each pixel
/// (times `gain`, the EXPOSURE the writer multiplies in), after negative and NaN channels
/// become 0. `clamped`: m >= 2^127 (+inf included); `flushed`: 0 < m < 2^-128. The per-value
/// counts (negative, NaN, infinities, largest finite) come in the same pass.
struct RgbeScan {
    size_t clamped = 0;
    size_t flushed = 0;
    ValueScan values;  ///< as scan_values(rgb, FLT_MAX, 0) would count
};

inline RgbeScan scan_rgbe(const Image& rgb, float gain) {
    const float big = 0x1p127f;
    const float small = 0x1p-128f;
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, rgb.height(), 16),
        RgbeScan{},
        [&](const tbb::blocked_range<int>& rows, RgbeScan acc) {
            float peak = 0.0f;
            for (int y = rows.begin(); y < rows.end(); ++y) {
                const float* p = rgb.row(y);
                for (int x = 0; x < rgb.width(); ++x, p += 3) {
                    float m = 0.0f;
                    for (int c = 0; c < 3; ++c) {
                        const float raw = p[c];
                        const float v = raw * gain;
                        m = v > m ? v : m;  // NaN and negatives never win
                        acc.values.nan += std::isnan(raw);
                        acc.values.pos_inf += raw == INFINITY;
                        acc.values.neg_inf += raw == -INFINITY;
                        acc.values.negative += raw < 0.0f;
                        const float a = std::fabs(raw);
                        peak = a > peak && a <= std::numeric_limits<float>::max() ? a : peak;
                    }
                    acc.clamped += m >= big;
                    acc.flushed += m > 0.0f && m < small;
                }
            }
            acc.values.max_finite = std::max(acc.values.max_finite, static_cast<double>(peak));
            return acc;
        },
        [](RgbeScan a, const RgbeScan& b) {
            a.clamped += b.clamped;
            a.flushed += b.flushed;
            a.values = merge_scans(a.values, b.values);
            return a;
        });
}

}  // namespace hdr::io::detail
