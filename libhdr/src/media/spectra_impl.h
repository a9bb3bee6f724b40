// SPDX-License-Identifier: MIT
#pragma once

// Private helpers of the medium models: sampling an index function onto a table for
// mie::ComplexSpectrum, and log-spaced power-law bins.

#include <functional>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/media/materials.h"
#include "hdr/media/natural_water.h"
#include "hdr/mie/complex_spectrum.h"
#include "hdr/mie/size_distribution.h"

namespace hdr::media::detail {

/// Samples `index(λ_nm)` every `step_nm` on [kMinWavelengthNm, kMaxWavelengthNm] into a
/// mie::ComplexSpectrum (wavelengths in µm). Errors of `index` are passed on with `what`.
Result<mie::ComplexSpectrum> tabulate_index(const std::string& what,
                                            double step_nm,
                                            const std::function<Result<Complex>(double)>& index);

/// A power law n(r) ∝ r^(−e) on [r_min, r_max] as discrete log-spaced bins (number weights
/// = the exact integral of r^(−e) over each bin, radius = the bin's geometric centre), for
/// inclusions too large for a uniform size-parameter grid.
Result<mie::SizeDistribution> power_law_log_bins(const PowerLawSizes& sizes,
                                                 double bins_per_decade);

}  // namespace hdr::media::detail
