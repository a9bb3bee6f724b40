// SPDX-License-Identifier: MIT
#pragma once

/// Spectral-to-RGB helpers shared by the spectral modules (media, render): the CIE 1931
/// colour matching functions and a documented reduction of a spectrum to linear Rec.709 RGB.
///
/// Use this for: turning a spectral quantity (a coefficient σ(λ), a radiance L(λ)) sampled at
/// a few wavelengths into linear Rec.709/sRGB values. Not for: display encoding (no gamma
/// here), other observers or primaries, or chromatic adaptation.
///
/// Data: CIE 1931 2° standard colorimetric observer, x̄(λ), ȳ(λ), z̄(λ) at 5 nm from 360 to
/// 830 nm (CIE 015:2004 "Colorimetry", Table T.4; the same values as the CVRL file
/// ciexyz31.csv sampled every 5 nm). Primaries: ITU-R BT.709 / sRGB with D65 white, XYZ to
/// linear RGB by the 4-digit matrix of IEC 61966-2-1:1999 (sRGB):
///     R =  3.2406 X − 1.5372 Y − 0.4986 Z
///     G = −0.9689 X + 1.8758 Y + 0.0415 Z
///     B =  0.0557 X − 0.2040 Y + 1.0570 Z
/// Thread-safe: everything here is pure.

#include <array>
#include <span>

namespace hdr {

/// The luminous efficacy of Radiance's equal-energy white, lm/W (Radiance color.h
/// WHTEFFICACY): a Radiance picture's value v (W/sr/m²) is v · 179 cd/m² of luminance. Shared
/// by the RGBE reader (EXPOSURE to photometric units) and Ward's operator (its world scale).
inline constexpr double kWhiteEfficacy = 179.0;

/// One sample of the CIE 1931 2° colour matching functions (dimensionless).
struct CieSample {
    double wavelength_nm = 0.0;
    double x_bar = 0.0;
    double y_bar = 0.0;
    double z_bar = 0.0;
};

/// The CIE 1931 2° table: 95 samples, 360, 365, …, 830 nm.
std::span<const CieSample> cie1931_table();

/// x̄, ȳ, z̄ at `wavelength_nm`, linearly interpolated in the 5 nm table; zero outside
/// [360, 830] nm.
CieSample cie1931_at(double wavelength_nm);

/// Linear Rec.709/sRGB from CIE XYZ (IEC 61966-2-1 matrix above), no clamping.
std::array<double, 3> xyz_to_linear_rec709(const std::array<double, 3>& xyz);

/// The colour-matching-weighted RGB average of a spectrum that is linear in its values
/// (a coefficient, not a radiance to display):
///
///   c_k = Σ_j v(λ_j) w_k(λ_j) / Σ_j w_k(λ_j),  k ∈ {R, G, B},
///   w(λ) = M_709 · (x̄(λ), ȳ(λ), z̄(λ)),
///
/// summed over the 5 nm CIE samples λ_j inside [wavelengths_nm.front(), .back()], with v
/// linearly interpolated between the given samples. This is the RGB of the spectrum under
/// an equal-energy illuminant, divided channel by channel by the RGB of a constant spectrum,
/// so that a constant spectrum c maps exactly to (c, c, c) (the convention renderers need
/// for σ_s, σ_a, g). w_R has a negative lobe near 440–540 nm (a property of the Rec.709
/// primaries), so a spectrum rising steeply into the blue gets a slightly smaller R than a
/// positive-weight average would give; the result may in principle be negative for
/// pathological spectra and is not clamped.
///
/// Preconditions (HDR_CHECK): at least two samples, same sizes, wavelengths strictly
/// increasing, and the range overlaps at least one CIE sample with non-zero weight.
std::array<double, 3> spectrum_to_rgb_average(std::span<const double> wavelengths_nm,
                                              std::span<const double> values);

}  // namespace hdr
