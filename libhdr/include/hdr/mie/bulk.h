// SPDX-License-Identifier: MIT
#pragma once

/// Bulk optical properties of a participating medium made of spherical particles in a host,
/// by Lorenz–Mie theory integrated over particle sizes, per wavelength (Frisvad, Christensen
/// & Jensen, ACM TOG 26(3) 2007, §3–§5).
///
/// Use this for: σ_s, σ_a, σ_t, g and (optionally) a tabulated phase function of a medium
/// of one or more particle types (each with its own spectral index, size distribution and
/// concentration) in a possibly absorbing host, at one wavelength or on a spectral grid.
/// Not for: the composition of specific media (milk, water, ice live in hdr/media), or RGB
/// conversion.
///
/// Units: wavelengths in µm (vacuum), radii in µm, cross sections in µm², and the output
/// coefficients in mm⁻¹ (what the renderer uses).
///
/// Model, per wavelength λ (Frisvad §4–5 and media-models.md "Bulk assembly"):
///   per type: σ_t,i = Σ_nodes C_ext(r) N, σ_s,i = Σ C_sca(r) N, g_i = Σ g C_sca N / σ_s,i;
///   σ_t = Σ_i σ_t,i + 4π Im(n_med)/λ (host absorption), σ_s = Σ_i σ_s,i, σ_a = σ_t − σ_s,
///   g = Σ_i σ_s,i g_i / σ_s, bulk index = Re(n_med) + i σ_a λ/(4π);
/// p(θ) = Σ_i Σ_nodes C_sca p_r(θ) N / σ_s (σ_s-weighted mean phase function).
/// C_ext < 0 (absorbing host) is kept; σ_a may then be below the host absorption.
///
/// Threads: the radius nodes are evaluated in parallel with oneTBB (BulkOptions::threads)
/// into per-node slots and summed serially, so results do not depend on the thread count.

#include <complex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/mie/complex_spectrum.h"
#include "hdr/mie/phase_table.h"
#include "hdr/mie/size_distribution.h"
#include "hdr/mie/sphere.h"

namespace hdr::mie {

/// One kind of particle in the medium.
struct ParticleType {
    std::string name = "particles";  ///< used in error messages and reports
    ComplexSpectrum n_particle = ComplexSpectrum::constant({1.5, 0.0});  ///< n + iκ
    SizeDistribution size;  ///< default-constructed: monodisperse, r = 0.5 µm
    Concentration concentration;
};

/// Options of the bulk computation.
struct BulkOptions {
    QuadratureOptions quadrature;  ///< radius quadrature for the cross sections and g
    /// Build a σ_s-weighted PhaseTable (costs O(nodes × terms × angles); it uses its own,
    /// coarser radius step phase_max_dx since p varies slower with r than C_sca does).
    bool phase_table = false;
    PhaseTableOptions phase;
    double phase_max_dx = 0.25;
    int threads = 0;  ///< 0: all cores (oneTBB default); 1: serial
    Result<void> validate() const;
};

/// Contribution of one particle type at one wavelength.
struct SpeciesProperties {
    std::string name;
    double sigma_s = 0;         ///< scattering coefficient, mm⁻¹
    double sigma_t = 0;         ///< extinction coefficient (without the host), mm⁻¹ (may be < 0)
    double g = 0;               ///< asymmetry parameter of this type
    double number_density = 0;  ///< particles per µm³ (all nodes)
    double volume_fraction = 0;     ///< Σ N (4π/3) r³
    int n_nodes = 0;                ///< radius nodes used
    double rel_error_estimate = 0;  ///< nested-rule estimate max(|Δσ_s|/σ_s, |Δσ_t|/|σ_t|)
};

/// Bulk optical properties at one wavelength.
struct BulkProperties {
    double wavelength_um = 0;
    Complex n_medium;            ///< host index at λ
    double sigma_s = 0;          ///< mm⁻¹
    double sigma_a = 0;          ///< mm⁻¹ (σ_t − σ_s)
    double sigma_t = 0;          ///< mm⁻¹
    double host_absorption = 0;  ///< 4π Im(n_med)/λ, mm⁻¹ (included in σ_t and σ_a)
    double g = 0;                ///< σ_s-weighted mean asymmetry parameter
    Complex bulk_index;          ///< Re(n_med) + i σ_a λ/(4π) (dimensionless)
    std::vector<SpeciesProperties> species;
    std::optional<PhaseTable> phase;  ///< when BulkOptions::phase_table
    double rel_error_estimate = 0;    ///< max over species

    std::string to_string() const;
};

/// Bulk properties at wavelength λ (µm, > 0) of the particles in a host of index n_medium.
/// Errors: invalid options, wavelength or concentrations, spectra not covering λ, spheres
/// outside the solver's limits (message names the particle type and radius), a radius grid
/// needing more than max_nodes nodes. No particles: the host alone.
Result<BulkProperties> compute_bulk(const ComplexSpectrum& n_medium,
                                    std::span<const ParticleType> particles,
                                    double wavelength_um,
                                    const BulkOptions& options = {});

/// A spectral grid: first, first + step, … up to last (inclusive within 1e-9 µm).
struct WavelengthGrid {
    double first_um = 0.375;
    double last_um = 0.775;
    double step_um = 0.025;  ///< 17 wavelengths by default (Frisvad's 375–775 nm in 25 nm)
    Result<void> validate() const;
    std::vector<double> wavelengths_um() const;
};

/// compute_bulk at each wavelength of the grid, in order. `progress` (optional) is called
/// after each wavelength from the calling thread.
Result<std::vector<BulkProperties>> compute_bulk_spectrum(const ComplexSpectrum& n_medium,
                                                          std::span<const ParticleType> particles,
                                                          const WavelengthGrid& grid,
                                                          const BulkOptions& options = {},
                                                          const ProgressFn& progress = {});

}  // namespace hdr::mie
