// SPDX-License-Identifier: MIT
#pragma once

/// A camera response: g(z) = ln f⁻¹(z) per colour channel, the natural log of the relative
/// exposure that produces code value z (Debevec & Malik 1997, section 2.1).
///
/// Use this for: passing a recovered, loaded or linear response from calibration to merging.
/// Not for: files (hdr/pipeline/response_csv.h reads and writes the CSV form, and
/// hdr/plot/response_plot.h draws it).

#include <array>
#include <vector>

#include "hdr/core/error.h"

namespace hdr::response {

struct ResponseCurve {
    /// Number of code values (256 for 8-bit data; for 16-bit data see the calibration docs).
    int levels = 256;
    /// g[c][z] = ln f⁻¹(z) for channel c in R, G, B order; each has `levels` entries.
    std::array<std::vector<double>, 3> g;

    /// The linear response g(z) = ln(z / (levels − 1)), with z = 0 mapped to ln(0.5 / (levels−1))
    /// so it stays finite.
    static ResponseCurve linear(int levels);

    /// kInvalidData when there are fewer than 2 levels, a channel does not have `levels`
    /// entries, or a value is not finite.
    Result<void> validate() const;
};

}  // namespace hdr::response
