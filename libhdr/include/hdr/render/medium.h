// SPDX-License-Identifier: MIT
#pragma once

/// Homogeneous participating media for the renderer: spectral scattering and absorption
/// coefficients on a wavelength grid, with a phase function per wavelength.
///
/// Use this for: describing what fills a shape (milk, water, a test medium). Coefficients are
/// given at grid wavelengths and interpolated linearly in λ (clamped outside the grid); the
/// phase function at λ is the linear mixture of the two neighbouring grid phase functions,
/// which is a valid phase function and is sampled exactly (pick a neighbour with its mixture
/// weight, then sample it). Not for: computing coefficients from a composition (hdr/media).
///
/// Units: wavelengths in nm; σ_s, σ_a per unit of scene length (the built-in scenes use mm,
/// so mm⁻¹).

#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/media/optical_properties.h"
#include "hdr/render/phase_function.h"
#include "hdr/render/sampled_spectrum.h"

namespace hdr::render {

/// The δ-M fraction hdr-render --delta-m uses unless told otherwise: the largest of the
/// fractions tried whose slab errors against the exact estimator stay below 1 % for whole
/// milk's Mie phase (the table: apps/hdr-render/README.md, "δ-M"; docs/measurements.md #14).
inline constexpr double kDefaultDeltaMFraction = 0.1;

class Medium {
public:
    /// A medium with a Henyey–Greenstein phase function of asymmetry g(λ) at each grid
    /// wavelength (interpolated linearly in λ; HG with the interpolated g).
    /// Errors (kInvalidArgument): empty or mismatched arrays, non-increasing λ, negative or
    /// non-finite coefficients, |g| >= 1.
    static Result<Medium> create_hg(std::vector<float> lambda_nm,
                                    std::vector<float> sigma_s,
                                    std::vector<float> sigma_a,
                                    std::vector<float> g);
    /// A medium with a tabulated phase function per grid wavelength (e.g. from Mie theory).
    static Result<Medium> create_tabulated(std::vector<float> lambda_nm,
                                           std::vector<float> sigma_s,
                                           std::vector<float> sigma_a,
                                           std::vector<TabulatedPhase> phase);
    /// A medium with Mie phase tables (hdr/mie) per grid wavelength; the same checks, and a
    /// table's errors are passed on.
    static Result<Medium> create_mie(std::vector<float> lambda_nm,
                                     std::vector<float> sigma_s,
                                     std::vector<float> sigma_a,
                                     std::span<const mie::PhaseTable> phase);
    /// The medium of a composition model (hdr/media: milk, natural water, ice) on its own
    /// wavelength grid: σ_s and σ_a per wavelength, and the Mie phase tables when the
    /// properties carry them (MediumOptions::phase_tables), else Henyey–Greenstein with its g.
    /// Errors as create_mie / create_hg, prefixed with the medium's name.
    static Result<Medium> from_properties(const media::OpticalProperties& properties);
    /// A wavelength-independent medium with HG phase (test media, the slab validation).
    static Medium grey(float sigma_s, float sigma_a, float g);

    /// The similarity-theory approximation of this medium (e.g. Wyman, Patterson & Wilson
    /// 1989, "Similarity relations for the interaction parameters in radiation transport",
    /// Appl. Opt. 28: the first-order relation σ_s' = σ_s (1 − g)): at each grid wavelength
    /// σ_s' = σ_s (1 − g), the same σ_a, and an isotropic phase function. Exact in the
    /// diffusive limit (optically thick, albedo → 1, where only σ_s (1 − g) and σ_a matter);
    /// wrong for single scattering, thin layers and the angular detail of reflected light.
    /// Paths then take about 1/(1 − g) times fewer events. An explicit
    /// approximation: hdr-render uses it only with --similarity.
    Medium similarity() const;

    /// δ-M truncation of the forward peak (Wiscombe 1977, "The delta-M method", J. Atmos.
    /// Sci. 34: 1408; σ_s → (1 − f) σ_s with the phase function rescaled): at each grid
    /// wavelength the tabulated phase function is TabulatedPhase::truncated(f), with mean
    /// cosine g*, and σ_s* = σ_s (1 − g) / (1 − g*), which keeps the reduced scattering
    /// σ_s (1 − g) and σ_a exactly (Wiscombe's scaling σ_s (1 − f) up to the removed part's
    /// mean cosine, ≈ 1 − 1e-4 for milk); σ_a unchanged. Paths take ≈ 1/(1 − f) times fewer
    /// events. An explicit approximation (hdr-render --delta-m; its measured error is in
    /// apps/hdr-render/README.md). Errors (kInvalidArgument): an HG medium (nothing to
    /// truncate: use the tabulated form), f outside [0, 0.99].
    Result<Medium> delta_m(double f) const;

    /// The transport mean free path ℓ* = 1 / (σ_s (1 − g) + σ_a) of the grid wavelength where
    /// it is longest (in scene units; whole milk: 0.35 mm at 775 nm): the length unit of
    /// zoned similarity's depth (RenderParams::zoned_similarity). +inf for a medium with a
    /// wavelength that neither absorbs nor scatters.
    double max_transport_mean_free_path() const;

    size_t size() const { return lambda_.size(); }

    const std::vector<float>& lambda_nm() const { return lambda_; }

    const std::vector<float>& sigma_s() const { return sigma_s_; }

    const std::vector<float>& sigma_a() const { return sigma_a_; }

    /// Asymmetry ⟨μ⟩ per grid wavelength (for tabulated media, each table's mean cosine).
    const std::vector<float>& g() const { return g_; }

    bool tabulated() const { return !phase_.empty(); }

    const std::vector<TabulatedPhase>& phase_tables() const { return phase_; }

    /// The tables as one PhaseTableSet (O(1) lookup and sampling) when they share their μ
    /// nodes, as the Mie tables of hdr/media do; nullptr otherwise (or for HG media).
    const PhaseTableSet* phase_set() const { return phase_set_.get(); }

    /// Interpolation of grid quantities at `lambda_nm`: the lower grid index and weight of the
    /// upper one.
    void locate(float lambda_nm, int* index, float* t) const;

    std::string to_string() const;

private:
    static Result<void> validate(const std::vector<float>& lambda,
                                 const std::vector<float>& s,
                                 const std::vector<float>& a,
                                 size_t phase_count);

    std::vector<float> lambda_, sigma_s_, sigma_a_, g_;
    std::vector<TabulatedPhase> phase_;
    std::shared_ptr<const PhaseTableSet> phase_set_;
};

inline std::ostream& operator<<(std::ostream& os, const Medium& m) {
    return os << m.to_string();
}

}  // namespace hdr::render
