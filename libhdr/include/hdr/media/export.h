// SPDX-License-Identifier: MIT
#pragma once

/// A medium of hdr::media written for other renderers: pbrt-v4's homogeneous medium and
/// Mitsuba 3's homogeneous medium with a `tabphase` phase function.
///
/// Use this for: handing milk, water or ice (OpticalProperties) to pbrt-v4 or Mitsuba 3 as
/// scene-file text. Not for: reading those formats, or media with a phase function per
/// wavelength in the target (neither target has one).
///
/// What the targets can hold, and what is therefore written (δ-M-consistent values):
/// - pbrt-v4 (`MakeNamedMedium ... "homogeneous"`): spectral σ_a and σ_s as piecewise-linear
///   spectra, and one Henyey–Greenstein g for all wavelengths. HG cannot hold Mie's narrow
///   forward (diffraction) peak, so the peak is truncated by δ-M (Wiscombe 1977, "The delta-M
///   method: rapid yet accurate radiative flux calculations for strongly asymmetric phase
///   functions", J. Atmos. Sci. 34: 1408, eqs. 2–7) at the lowest order that keeps the
///   target's one parameter: the truncated fraction is the second Legendre moment
///   f = χ₂ of the medium's mean phase function (the δ-Eddington choice, Joseph, Wiscombe &
///   Weinman 1976, J. Atmos. Sci. 33: 2452), and g* = (χ₁ − f)/(1 − f).
/// - Mitsuba 3 (`<medium type="homogeneous">`): spectral albedo and σ_t, and one `tabphase`
///   table on a regular grid of cos θ over [−1, 1] (`tabphase_size` nodes). Its last cell
///   (θ < acos(1 − 2/(N − 1)), 3.6° for N = 1024) cannot resolve the peak either: the table
///   holds the mean phase function at its nodes except at μ = 1, where it takes the value of
///   the node before (the peak above it is cut); g* is the exact mean cosine of that table as
///   Mitsuba normalises and interpolates it.
/// Both targets have one phase function for all wavelengths, while Mie's g(λ) varies (milk:
/// 0.87–0.93). So, at every grid wavelength, σ_s is rescaled to the target's g*:
///     σ_s*(λ) = σ_s(λ) (1 − g(λ)) / (1 − g*),  σ_a unchanged,
/// which is Wiscombe's δ-M scaling σ_s* = (1 − f(λ)) σ_s with f(λ) = (g(λ) − g*)/(1 − g*): it
/// keeps the reduced scattering σ_s (1 − g) and σ_a at each wavelength exactly, and with them
/// the diffusion limit (optically thick, high albedo: whole milk), while single scattering and
/// thin layers are only approximated. f(λ) < 0 (σ_s* > σ_s) where g(λ) < g*. A medium without
/// phase tables (Henyey–Greenstein with g(λ)) is written with the σ_s-weighted mean g as g*
/// (pbrt-v4 "float g"; Mitsuba 3 `hg`), exact where g does not vary.
/// The written files say all this in their comments, with f(λ) per wavelength.
///
/// Spectra: both targets evaluate a piecewise-linear spectrum as 0 outside its first and last
/// wavelength, while they sample 360–830 nm, so the exported spectra add end points at 360
/// and 830 nm holding the first and last grid values (the clamping hdr::render::Medium uses).
/// Units: coefficients per mm, as hdr::media computes them; the files' scale parameter is 1
/// (set it to 1000 for a scene modelled in metres).

#include <string>
#include <string_view>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/media/optical_properties.h"
#include "hdr/mie/phase_table.h"

namespace hdr::media {

enum class ExportFormat {
    kPbrtV4,    ///< pbrt-v4 scene text: MakeNamedMedium, homogeneous, HG g
    kMitsuba3,  ///< Mitsuba 3 scene XML: homogeneous medium, tabphase (or hg)
};

/// "pbrt-v4" or "mitsuba3"; anything else is kInvalidArgument listing them.
Result<ExportFormat> parse_export_format(std::string_view name);

/// "pbrt-v4, mitsuba3", for help texts.
std::string export_format_names();

struct ExportOptions {
    /// The medium's name in the file (pbrt-v4 named medium, Mitsuba 3 id); empty: the
    /// properties' own name. Letters, digits, '_' and '-' only.
    std::string name;
    /// Mitsuba 3's tabphase: nodes of the regular cos θ grid, in [3, 100000].
    int tabphase_size = 1024;

    Result<void> validate() const;
};

/// The values an export writes, before formatting (for tests and for renderers that take
/// them directly). Spectral vectors are on the properties' wavelength grid.
struct ExportedMedium {
    std::string name;
    std::vector<double> wavelengths_nm;
    std::vector<double> sigma_s_per_mm;  ///< σ_s*(λ), rescaled to g* (see the header)
    std::vector<double> sigma_a_per_mm;  ///< σ_a(λ), unchanged
    std::vector<double> truncation;      ///< f(λ) = 1 − σ_s*/σ_s = (g(λ) − g*)/(1 − g*)
    double g = 0.0;                      ///< the target phase function's mean cosine g*
    /// δ-M's f = χ₂ of the mean phase function (pbrt-v4 with Mie tables), else 0.
    double delta_m_fraction = 0.0;
    /// Mitsuba 3 with Mie tables: the tabphase values (sr⁻¹, normalised: 2π ∫ p dμ = 1) at
    /// μ_i = −1 + 2i/(N − 1); empty otherwise (the phase is HG with g).
    std::vector<double> tabphase;
    /// The mean phase function's mass that the tabphase table cut off above its last cell.
    double tabphase_cut_fraction = 0.0;
    bool from_mie = false;  ///< the properties carried Mie phase tables
};

/// The Legendre moment χ_k = 2π ∫ p(μ) P_k(μ) dμ of a phase table, exact for its
/// piecewise-linear-in-μ model (Gauss–Legendre per interval); χ₀ = 1, χ₁ = g. k in [0, 8].
double legendre_moment(const mie::PhaseTable& table, int k);

/// The σ_s-weighted mean of the properties' phase tables over the grid, Σ σ_s,i p_i / Σ σ_s,i,
/// on the first table's angles (each table evaluated there). Errors: no tables, or
/// a table that does not build (kInvalidArgument).
Result<mie::PhaseTable> mean_phase_table(const OpticalProperties& properties);

/// The values `format` can hold (see the header). Errors (kInvalidArgument): invalid options,
/// empty or inconsistent spectra, σ_s = 0 at every wavelength, or g* = 1.
Result<ExportedMedium> prepare_export(const OpticalProperties& properties,
                                      ExportFormat format,
                                      const ExportOptions& options = {});

/// The file text: pbrt-v4 scene directives or a Mitsuba 3 `<scene>` holding the medium (for
/// `<include>`), with comments giving the source, units, the δ-M scaling and f(λ). Errors as
/// prepare_export.
Result<std::string> export_medium(const OpticalProperties& properties,
                                  ExportFormat format,
                                  const ExportOptions& options = {});

}  // namespace hdr::media
