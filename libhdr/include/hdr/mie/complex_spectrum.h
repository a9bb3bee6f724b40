// SPDX-License-Identifier: MIT
#pragma once

/// A complex refractive index as a function of vacuum wavelength, n(λ) + iκ(λ).
///
/// Use this for: the host and particle indices handed to hdr/mie/bulk.h (a constant, or a
/// measured table such as those of hdr/media/materials.h). Not for: parsing an index written
/// as text (hdr/mie/complex_parse.h), or one sphere at one wavelength (hdr/mie/sphere.h takes
/// the index itself). The sign convention is hdr::mie's (sphere.h): κ ≥ 0 absorbs.

#include <vector>

#include "hdr/core/error.h"
#include "hdr/mie/sphere.h"

namespace hdr::mie {

/// A complex refractive index as a function of vacuum wavelength: constant, or a table
/// interpolated linearly (real and imaginary parts separately). Wavelengths outside a table's
/// range are an error in at() (no silent extrapolation). A value type; const methods are
/// thread-safe.
class ComplexSpectrum {
public:
    ComplexSpectrum() = default;
    /// The same index at every wavelength.
    static ComplexSpectrum constant(Complex value);
    /// A table at strictly increasing wavelengths (µm, > 0); finite values, one per
    /// wavelength, at least one entry (one entry: valid only at that wavelength ± 1e-9 µm).
    /// Errors (kInvalidArgument) name the offending entry.
    static Result<ComplexSpectrum> table(std::vector<double> wavelength_um,
                                         std::vector<Complex> values);

    /// Index at λ (µm); error (kInvalidArgument) outside the table's range.
    Result<Complex> at(double wavelength_um) const;

private:
    Complex constant_{1.0, 0.0};
    std::vector<double> wavelength_um_;
    std::vector<Complex> values_;
};

}  // namespace hdr::mie
