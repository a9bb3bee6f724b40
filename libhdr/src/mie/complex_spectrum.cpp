// SPDX-License-Identifier: MIT
#include "hdr/mie/complex_spectrum.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "mie/errors_impl.h"

namespace hdr::mie {

using detail::bad;
using detail::num;

ComplexSpectrum ComplexSpectrum::constant(Complex value) {
    ComplexSpectrum s;
    s.constant_ = value;
    return s;
}

Result<ComplexSpectrum> ComplexSpectrum::table(std::vector<double> wavelength_um,
                                               std::vector<Complex> values) {
    if (wavelength_um.empty() || wavelength_um.size() != values.size()) {
        return bad("spectral index table: need ≥ 1 wavelength and as many values (got " +
                   std::to_string(wavelength_um.size()) + " and " + std::to_string(values.size()) +
                   ")");
    }
    for (size_t i = 0; i < wavelength_um.size(); ++i) {
        if (!(std::isfinite(wavelength_um[i]) && wavelength_um[i] > 0.0) ||
            (i > 0 && !(wavelength_um[i] > wavelength_um[i - 1]))) {
            return bad("spectral index table: wavelength #" + std::to_string(i) + " = " +
                       num(wavelength_um[i]) + " µm: must be > 0 and strictly increasing");
        }
        if (!std::isfinite(values[i].real()) || !std::isfinite(values[i].imag())) {
            return bad("spectral index table: value #" + std::to_string(i) + " is not finite");
        }
    }
    ComplexSpectrum s;
    s.wavelength_um_ = std::move(wavelength_um);
    s.values_ = std::move(values);
    return s;
}

Result<Complex> ComplexSpectrum::at(double wavelength_um) const {
    if (wavelength_um_.empty()) {
        return constant_;
    }
    constexpr double kTol = 1e-9;
    const double lo = wavelength_um_.front(), hi = wavelength_um_.back();
    if (!(wavelength_um >= lo - kTol && wavelength_um <= hi + kTol)) {
        return bad("wavelength " + num(wavelength_um) + " µm is outside the index table [" +
                   num(lo) + ", " + num(hi) + "] µm");
    }
    if (wavelength_um <= lo) {
        return values_.front();
    }
    if (wavelength_um >= hi) {
        return values_.back();
    }
    const auto it = std::upper_bound(wavelength_um_.begin(), wavelength_um_.end(), wavelength_um);
    const size_t i = static_cast<size_t>(it - wavelength_um_.begin());
    const double t =
        (wavelength_um - wavelength_um_[i - 1]) / (wavelength_um_[i] - wavelength_um_[i - 1]);
    return (1.0 - t) * values_[i - 1] + t * values_[i];
}

}  // namespace hdr::mie
