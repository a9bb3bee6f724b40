// SPDX-License-Identifier: MIT
#pragma once

/// Spectral sampling for the renderer: wavelength sets (hero-wavelength style), the CIE 1931
/// colour matching functions, and the RGB <-> spectrum conversions at either end of a path.
///
/// Use this for: turning RGB light-probe radiance into spectral radiance at the wavelengths a
/// path carries, and the path's spectral estimate back into linear Rec.709 RGB. Not for:
/// colour management in general (no chromatic adaptation, no other primaries).
///
/// Radiometric convention: a spectrum s(λ) maps to XYZ = ∫ s(λ) (x̄, ȳ, z̄)(λ) dλ / ∫ ȳ dλ over
/// [kLambdaMin, kLambdaMax], so that the constant spectrum 1 has Y = 1; then XYZ -> linear
/// Rec.709 (D65) with the sRGB matrix (IEC 61966-2-1). The CIE data and the matrix are the
/// shared ones of hdr/core/cie.h (CIE 015:2004 Table T.4, 5 nm, linearly interpolated).

#include <array>

#include <Eigen/Core>

namespace hdr::render {

inline constexpr float kLambdaMin = 380.0f;  ///< nm
inline constexpr float kLambdaMax = 780.0f;  ///< nm
/// Wavelengths carried by one path (Wilkie et al. 2014, "Hero wavelength spectral sampling",
/// EGSR): one hero wavelength uniform in [kLambdaMin, kLambdaMax) and the others rotated by
/// (kLambdaMax − kLambdaMin) / kPathWavelengths, so each is marginally uniform.
inline constexpr int kPathWavelengths = 4;

using SampledSpectrum =
    Eigen::Array<float, kPathWavelengths, 1>;  ///< one value per path wavelength

/// The wavelengths (nm) of a path whose hero is kLambdaMin + u (kLambdaMax − kLambdaMin),
/// u in [0, 1). Element 0 is the hero.
SampledSpectrum sample_wavelengths(float u);

/// The hero-wavelength sampling density p(λ) ∝ |r̄| + |ḡ| + |b̄| of the rgb_matching functions
/// (plus 2 % of its maximum so every λ is reachable), per nm, normalised on [kLambdaMin,
/// kLambdaMax]: it sends samples where the RGB estimate is most sensitive (importance
/// sampling the spectral-to-RGB step; the per-channel optimum is ∝ |weight|).
float wavelength_pdf(float lambda_nm);
/// Inverse of the CDF of wavelength_pdf: λ in nm for u in [0, 1) (monotone, so stratified
/// u stay stratified in λ).
float sample_wavelength_pdf(float u);

/// CIE 1931 2° colour matching functions (x̄, ȳ, z̄) at `lambda_nm` (hdr::cie1931_at).
std::array<float, 3> cie_xyz(float lambda_nm);

/// The linear Rec.709 "matching functions" M_sRGB · (x̄, ȳ, z̄)(λ) / ∫ȳ: the weights with which
/// one spectral radiance sample at λ contributes to R, G, B (integrate over λ in nm).
std::array<float, 3> rgb_matching(float lambda_nm);

/// The spectral basis b_R, b_G, b_B (λ) used to lift RGB to a spectrum
/// s(λ) = R b_R(λ) + G b_G(λ) + B b_B(λ). It is a smooth partition of [380, 780] nm (logistic
/// steps at 490 and 590 nm) corrected by a 3×3 matrix so that the lifted spectrum of any RGB
/// maps back to exactly that RGB under rgb_matching (so a uniform environment of RGB radiance
/// 1 renders as 1). Values may be slightly negative for saturated colours.
std::array<float, 3> rgb_basis(float lambda_nm);

/// Spectral radiance at each path wavelength of RGB radiance `rgb`.
SampledSpectrum rgb_to_spectrum(const std::array<float, 3>& rgb, const SampledSpectrum& lambdas);

/// Precomputed basis values at a path's wavelengths: spectrum(rgb) = rgb · columns.
struct SpectralBasis {
    SampledSpectrum r, g, b;
    explicit SpectralBasis(const SampledSpectrum& lambdas);

    SampledSpectrum operator()(float red, float green, float blue) const {
        return red * r + green * g + blue * b;
    }
};

/// Monte Carlo estimate of RGB from one path: Σ_i value_i · rgb_matching(λ_i) / (n p),
/// p = `hero_pdf` (per nm; default the uniform 1 / (kLambdaMax − kLambdaMin)). With values
/// already weighted by the spectral balance heuristic (renderer.h) this is unbiased for the
/// RGB of the spectrum the path sees.
std::array<float, 3> spectrum_to_rgb(const SampledSpectrum& value,
                                     const SampledSpectrum& lambdas,
                                     float hero_pdf = 1.0f / (kLambdaMax - kLambdaMin));

}  // namespace hdr::render
