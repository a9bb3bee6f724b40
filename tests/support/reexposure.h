// SPDX-License-Identifier: MIT
#pragma once

// Re-exposure error (Debevec & Malik 1997, section 2.2: a radiance map should predict the
// photographs): the RMS code-value difference between each frame and the map re-exposed
// through the curve at the frame's exposure, over the samples well exposed in that frame.

#include <cmath>
#include <cstdint>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/image.h"
#include "hdr/merge/merge.h"
#include "hdr/response/response_curve.h"

namespace hdr::test {

/// Over the samples of 8-bit frames with codes 10..245 where pixel_mask (per pixel, empty: all)
/// is set.
inline double reexposure_rms(const Image& radiance,
                             const response::ResponseCurve& curve,
                             const std::vector<CodeImage>& frames,
                             const std::vector<double>& t,
                             const std::vector<uint8_t>& pixel_mask = {}) {
    double sum_sq = 0;
    size_t n = 0;
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeImage z = merge::reexpose(radiance, t[k], curve);
        const int nc = frames[k].channels;
        for (size_t i = 0; i < z.data.size(); ++i) {
            const int orig = frames[k].data[i];
            if (orig < 10 || orig > 245 || (!pixel_mask.empty() && !pixel_mask[i / nc])) {
                continue;
            }
            const double d = orig - static_cast<int>(z.data[i]);
            sum_sq += d * d;
            ++n;
        }
    }
    return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;
}

}  // namespace hdr::test
