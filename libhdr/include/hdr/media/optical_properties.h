// SPDX-License-Identifier: MIT
#pragma once

/// Spectral and RGB optical properties of a medium built from a particle composition, the
/// common output of the milk, natural-water and ice models (hdr/media/milk.h,
/// natural_water.h, ice.h).
///
/// Use this for: the options shared by the medium models (wavelength grid, integration
/// refinement, phase tables), their result (σ_s, σ_a, σ_t in mm⁻¹, g, bulk index, phase
/// tables per wavelength, RGB averages) and its JSON form. Not for: the Lorenz–Mie maths
/// (hdr/mie/bulk.h does it; this module only assembles compositions for it).
///
/// RGB averages (documented choice): each spectrum v(λ) is reduced with
/// hdr::spectrum_to_rgb_average (hdr/core/cie.h): weights w_k(λ) = M_709 · (x̄, ȳ, z̄)
/// (CIE 1931 2° observer, Rec.709/sRGB primaries, equal-energy illuminant), normalised per
/// channel so that a flat spectrum keeps its value. The Rec.709 matching functions have
/// negative lobes (r̄ near 440–540 nm, b̄ near 520–650 nm), so a coefficient that rises
/// steeply into the red (ice absorption) can project to a slightly negative channel; the
/// RGB σ_s, σ_a, σ_t are therefore floored at 0 (a renderer must not see gain), and
/// `rgb_floored` says whether that happened. σ_s, σ_a, σ_t are averaged directly; g is
/// averaged with σ_s as weight, g_k = avg_k(σ_s g) / avg_k(σ_s), so that the RGB triple keeps
/// the reduced scattering σ_s(1 − g) of each channel consistent with its spectral average.
/// RGB needs a grid covering 450–650 nm (so that every channel's weights have a positive
/// sum); on a narrower grid the RGB fields are NaN (null in JSON).

#include <array>
#include <complex>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/mie/bulk.h"
#include "hdr/mie/complex_spectrum.h"
#include "hdr/mie/phase_table.h"

namespace hdr::media {

/// Options shared by all medium models.
struct MediumOptions {
    double first_nm = 375.0;  ///< first wavelength, nm, in [375, 775]
    double last_nm = 775.0;   ///< last wavelength, nm, in [first_nm, 775]
    double step_nm = 25.0;    ///< wavelength step, nm, > 0 (17 wavelengths by default)

    /// Largest step in size parameter Re(k) Δr of the radius quadrature of continuous size
    /// distributions (mie::QuadratureOptions::max_dx). hdr::mie defaults to 0.1, fine enough
    /// for narrow distributions; the broad distributions of these media average the ripple
    /// structure out, so a step four times coarser (a quarter of the nodes) is enough, and
    /// every result reports its own error (max_rel_error_estimate below, the nested-rule
    /// difference of hdr/mie/size_distribution.h).
    double max_dx = 0.4;

    /// Scales every size-integration step: max_dx, the phase-table step, and the bin widths
    /// of binned distributions (casein micelles, ice inclusions); 0.5 halves all of them.
    /// In (0, 64].
    double size_step_scale = 1.0;

    bool phase_tables = false;  ///< compute a mie::PhaseTable per wavelength
    /// Its angular grid: 512 angles (θ grid exponent 2: first step 1.2e-5 rad, ~14 nodes in
    /// the forward lobe of x ≈ 100 fat globules). hdr::mie's default 2048 costs 4x more.
    mie::PhaseTableOptions phase{512, 2.0};
    /// Size-parameter step of the radius nodes used for the phase table
    /// (mie::BulkOptions::phase_max_dx; p varies more slowly with r than C_sca does).
    double phase_max_dx = 1.0;
    int threads = 0;  ///< passed to mie::BulkOptions (0: all cores)

    Result<void> validate() const;
    std::vector<double> wavelengths_nm() const;
};

/// What a medium model produced. Spectral vectors have one entry per wavelength.
struct OpticalProperties {
    std::string medium;  ///< "milk", "water", "ice"
    std::vector<double> wavelengths_nm;
    std::vector<double> sigma_s_per_mm;  ///< scattering coefficient, mm⁻¹
    std::vector<double> sigma_a_per_mm;  ///< absorption coefficient (particles + host), mm⁻¹
    std::vector<double> sigma_t_per_mm;  ///< extinction coefficient, mm⁻¹
    std::vector<double> g;               ///< asymmetry parameter ⟨cos θ⟩
    std::vector<std::complex<double>> bulk_index;  ///< Re n_host + i σ_a λ/(4π)
    std::vector<double> host_absorption_per_mm;    ///< 4π Im(n_host)/λ, mm⁻¹
    std::vector<mie::PhaseTable> phase;            ///< per wavelength, if requested; else empty
    /// Per wavelength, one entry per particle type (name, σ_s, σ_t, g, number density, …).
    std::vector<std::vector<mie::SpeciesProperties>> species;
    double max_rel_error_estimate = 0.0;  ///< worst nested-rule error estimate of the sizes

    std::array<double, 3> rgb_sigma_s{};  ///< RGB averages (see the header comment), mm⁻¹
    std::array<double, 3> rgb_sigma_a{};
    std::array<double, 3> rgb_sigma_t{};
    std::array<double, 3> rgb_g{};
    bool rgb_floored = false;  ///< an RGB coefficient projected below 0 and was set to 0

    /// The spectrum σ_s,i(λ) of the named particle type, mm⁻¹ (zeros if there is none).
    std::vector<double> species_sigma_s(const std::string& name) const;
    std::vector<double> species_sigma_a(const std::string& name) const;  ///< σ_t,i − σ_s,i

    /// Re of the bulk index at the grid wavelength nearest `nm` (e.g. 550 for a renderer's
    /// single interface index); 1 if the grid is empty.
    double real_index_near(double nm) const;

    std::string to_string() const;  ///< a human-readable table
};

/// The JSON form (one line per key, numbers with 6 significant digits):
/// {"medium": ..., "wavelengths_nm": [...], "sigma_s_per_mm": [...], "sigma_a_per_mm": [...],
///  "sigma_t_per_mm": [...], "g": [...], "rgb": {"sigma_s_per_mm": [r,g,b],
///  "sigma_a_per_mm": [...], "g": [...]}}
std::string to_json(const OpticalProperties& properties);

/// Computes the bulk spectrum of a host and particle types (via mie::compute_bulk on each
/// wavelength) and fills OpticalProperties, including the RGB averages. `medium` names the
/// result. Errors from hdr::mie are passed on with the medium name as context.
Result<OpticalProperties> compute_medium(const std::string& medium,
                                         const mie::ComplexSpectrum& host,
                                         const std::vector<mie::ParticleType>& particles,
                                         const MediumOptions& options,
                                         const ProgressFn& progress = {});

}  // namespace hdr::media
