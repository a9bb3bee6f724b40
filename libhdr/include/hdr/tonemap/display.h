// SPDX-License-Identifier: MIT
#pragma once

/// Shared pieces of tone reproduction: the display transfer function, the handling of bad
/// input pixels, and the histogram/curve records every operator reports.
///
/// Use this for: choosing how display values are encoded (sRGB or a pure gamma), decoding
/// them again (tests, plots), and reading an operator's report. Not for: the operators
/// themselves (`linear.h`, `ward_histogram.h`).
///
/// Every tone-mapping operator in `hdr::tonemap` returns an `Image` of *encoded display
/// values* in [0, 1]: the linear display value v (fraction of display white, after the
/// operator and gamut handling) passed through the transfer function chosen here. Write it with
/// `io::write_image` (8 or 16 bits) or hand it to a frame buffer as is. Choose
/// `TransferFunction::kLinear` to get v itself.

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "hdr/core/error.h"

namespace hdr::tonemap {

/// How linear display values v in [0, 1] are encoded.
enum class TransferFunction {
    kSrgb,    ///< IEC 61966-2-1 sRGB: 12.92 v below 0.0031308, else 1.055 v^(1/2.4) - 0.055
    kGamma,   ///< pure power law v^(1/gamma)
    kLinear,  ///< no encoding: v itself
};

/// Output encoding options shared by every operator.
struct DisplayParams {
    TransferFunction transfer = TransferFunction::kSrgb;
    /// Exponent for `kGamma` (display gamma, e.g. 2.2); must be in [0.2, 10].
    double gamma = 2.2;

    Result<void> validate() const;
};

/// Encodes one linear display value (clamped to [0, 1] first). Exact (no table); the operators
/// use a table-driven version that agrees to within 2e-6.
double encode_display(double v, const DisplayParams& display);

/// Inverse of `encode_display` on [0, 1].
double decode_display(double e, const DisplayParams& display);

/// Counts of input pixels that are not valid radiance, each pixel in one category (the first
/// that applies: non-finite, clamped, negative). Such channels are fixed before any arithmetic
/// and never reach the output: +infinity is clamped to the largest finite colour value of the
/// image (a highlight beyond the file's range stays the brightest thing in the picture, not a
/// black hole; 0 if the image has no finite positive value), NaN and -infinity are replaced
/// by 0, negative values by 0.
struct InputFaults {
    size_t negative_pixels = 0;   ///< pixels with a finite channel < 0 (and no other fault)
    size_t nonfinite_pixels = 0;  ///< pixels with a NaN or -inf channel: replaced by 0
    size_t clamped_pixels = 0;    ///< pixels with a +inf channel (and no NaN/-inf): clamped
    double clamped_to = 0.0;      ///< the value +inf was clamped to (when clamped_pixels > 0)

    size_t total() const { return negative_pixels + nonfinite_pixels + clamped_pixels; }

    /// "2 +inf pixels clamped to 645120, 1 NaN/-inf pixel replaced by 0, 3 negative pixels
    /// replaced by 0" (the parts that are not zero; "no bad pixels" when none).
    std::string to_string() const;
};

/// A histogram of natural-log luminance with uniform bins over [log_min, log_max].
/// The luminance unit is the operator's (cd/m² for Ward, relative for linear).
struct LogHistogram {
    double log_min = 0.0;        ///< ln of the lower edge of bin 0
    double log_max = 0.0;        ///< ln of the upper edge of the last bin
    std::vector<double> counts;  ///< (weighted) sample count per bin

    double bin_width() const {
        return counts.empty() ? 0.0 : (log_max - log_min) / static_cast<double>(counts.size());
    }

    double total() const;
};

/// One point of a tone curve: world luminance -> linear display value v in [0, 1] (before the
/// transfer function). For Ward, `display_luminance` = ld_min + (ld_max - ld_min) v in cd/m².
struct CurvePoint {
    double world = 0.0;
    double display_value = 0.0;
    double display_luminance = 0.0;
};

std::ostream& operator<<(std::ostream& os, const InputFaults& f);

}  // namespace hdr::tonemap
