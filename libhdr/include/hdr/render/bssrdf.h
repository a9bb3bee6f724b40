// SPDX-License-Identifier: MIT
#pragma once

/// A tabulated diffuse reflectance profile R_d(r, λ) of a medium behind a smooth dielectric
/// boundary, computed by this library from exact half-space Monte Carlo (the medium's own
/// phase function, e.g. Mie, and the Fresnel boundary; no dipole or diffusion formula), for
/// rendering dense media as a BSSRDF (hdr-render --bssrdf) or by another renderer.
///
/// Use this for: milk, skin, marble and other media whose light leaves a few mean free paths
/// to millimetres from where it entered, when minutes matter more than the last per cent
/// (RenderParams::bssrdf; its measured error is in apps/hdr-render/README.md, "BSSRDF").
/// Not for: thin or clear layers (light that goes through the body, single scattering seen
/// through clear media), where the half-space and separability assumptions below fail: use
/// the exact estimator.
///
/// The model (separable, as pbrt-v4's `SeparableBSSRDF`, src/pbrt/bssrdf.h, and Jensen et al.
/// 2001): S(x_o, ω_o; x_i, ω_i) = π W(μ_o) R_d(|x_o − x_i|) W(μ_i), with μ the cosine to the
/// surface normal outside the medium.
/// - R_d(r) (mm⁻²): the flux leaving the surface per unit area at distance r from a point lit
///   by unit flux of uniformly diffuse light (cosine-distributed over the outside hemisphere,
///   Fresnel-transmitted, every internal reflection followed), so ∫ R_d dA = total_reflectance
///   (the medium's diffuse "multiple-scattering albedo" including both Fresnel crossings; the
///   specular reflection at the entry is not in it: the renderer handles it at the surface).
/// - W(μ) (sr⁻¹): the angular distribution of the leaving light under that illumination,
///   normalised so that ∫_hemisphere W μ dω = 1, tabulated from the same Monte Carlo; by
///   reciprocity it also weights the incidence direction. Then under uniform radiance L the
///   diffusely reflected radiance is π W(μ_o) ρ_d L.
///
/// Half-space Monte Carlo (compute): per grid wavelength of the medium, random walks in
/// optical units (σ_t = 1) from a point of the surface z = 0 into z > 0: incidence direction
/// cosine-distributed outside, weight 1 − F(μ) (Fresnel, Born & Wolf §1.5.3), refracted;
/// exact exponential free flights; scattering with the medium's phase function at that grid
/// wavelength (its own Mie table, sampled exactly) and weight × albedo; at the surface from
/// inside, the fraction 1 − F leaves (tallied at its radius and exit cosine) and the walk
/// continues reflected with weight × F (total internal reflection: F = 1); Russian roulette
/// below weight 0.05. Radii scale with 1/σ_t: R_d(r; σ_t) = σ_t² R*(σ_t r), so one table per
/// grid wavelength holds all that wavelength needs.
///
/// Why per wavelength rather than pbrt-v4's BSSRDFTable over albedo × radius (photon beam
/// diffusion, Habel et al. 2013, for one phase function): a composed medium has its own Mie
/// phase function at each wavelength, which an albedo table for a single phase function
/// cannot hold; the medium's own wavelength grid is few enough to simulate directly, and the
/// table is cached (to_text/from_text, keyed by fingerprint()) so that a render does not pay
/// for it again (its cost for milk: docs/measurements.md #14).
///
/// Tabulation: per grid wavelength, the leaving flux in annuli of geometrically growing radius
/// (ρ_0 = 0, ρ_1 = 1e-3, ρ_{k+1} = 1.12 ρ_k in optical units, up to the last radius reached),
/// held as piecewise-constant R_d per annulus made non-increasing in r by the area-weighted
/// least-squares fit that keeps the flux (pool adjacent violators; see bssrdf.cpp), and W in 16
/// bins uniform in μ². Between grid wavelengths the profile, the pdf and W are mixtures of the two
/// neighbours' (linear in λ, as Medium's coefficients), so `pdf` is exactly the density
/// `sample_radius` draws from.
///
/// Sampling (as pbrt-v4's TabulatedBSSRDF::SampleSr/PDF_Sr, src/pbrt/bssrdf.h): a radius with
/// area density pdf(r) = R_d(r) / ρ_d (a neighbour grid wavelength chosen by its mixture
/// weight, an annulus by its flux by inverting the cumulative table, the radius uniform over
/// the annulus' area); the renderer projects it onto the surface with probe rays along three
/// axes and combines axes and wavelengths by the balance heuristic (renderer.h).
///
/// Units: r in mm (scene units), λ in nm. Immutable after construction; thread-safe to share.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/render/medium.h"

namespace hdr::render {

/// The fraction of R_d's flux within probe_radius() at every wavelength.
inline constexpr double kProbeQuantile = 0.999;

/// How compute() simulates.
struct ProfileParams {
    /// Walks per grid wavelength, >= 16. The total diffuse reflectance's relative standard
    /// error is about 0.5/√paths (16384: 0.4 %); the profile's shape is resolved about as well
    /// within the radius holding most of the flux.
    int64_t paths = 16384;
    uint64_t seed = 1;
    int threads = 0;  ///< 0 = all hardware threads
    /// Scattering events after which a walk is abandoned (its weight is lost and counted in
    /// ProfileReport::abandoned_weight), >= 1000. A safety cap for albedo 1; a walk in whole
    /// milk ends by roulette after ~3e4 events.
    int64_t max_events = 10000000;

    Result<void> validate() const;
};

struct ProfileReport {
    uint64_t events = 0;            ///< scattering events, all walks
    double abandoned_weight = 0.0;  ///< weight lost to max_events, per walk, worst wavelength
    double seconds = 0.0;           ///< wall clock
};

class DiffuseProfile {
public:
    /// Simulates the half-space of `medium` (every grid wavelength) behind a boundary of
    /// relative refractive index `ior` (medium / outside; 1 = index matched). `progress` gets
    /// the fraction of wavelengths done; `report` (optional) the statistics.
    /// Errors (kInvalidArgument): invalid params, ior <= 0 or non-finite, a grid wavelength
    /// with σ_t = 0 or albedo 1 with ior 1 and no absorption anywhere (every walk would run to
    /// max_events).
    static Result<DiffuseProfile> compute(const Medium& medium,
                                          float ior,
                                          const ProfileParams& params = {},
                                          ProfileReport* report = nullptr,
                                          const ProgressFn& progress = {});

    /// A 64-bit hash of what compute() depends on: the medium's grid, coefficients and phase
    /// tables (or HG g), `ior`, params.paths, params.seed and params.max_events (not threads:
    /// the result does not depend on them). The cache key of hdr-render --bssrdf.
    static uint64_t fingerprint(const Medium& medium, float ior, const ProfileParams& params);

    /// R_d(r, λ) in mm⁻² (see above), r >= 0 in mm.
    float profile(float r_mm, float lambda_nm) const;
    /// The area density in the plane of sample_radius, mm⁻²: ∫ pdf 2πr dr = 1.
    float pdf(float r_mm, float lambda_nm) const;
    /// A radius in mm with area density pdf(r, λ); u1, u2, u3 independent uniforms in [0, 1).
    float sample_radius(float lambda_nm, float u1, float u2, float u3) const;
    /// ρ_d(λ) = ∫ R_d dA: the total diffuse reflectance, in [0, 1].
    float total_reflectance(float lambda_nm) const;
    /// 1/σ_t(λ), mm: the mean free path between events.
    float mean_free_path(float lambda_nm) const;
    /// ∫ r R_d dA / ρ_d, mm: the mean distance at which the light leaves.
    float mean_exit_radius(float lambda_nm) const;
    /// The radius beyond which R_d(λ) = 0 (the largest one the simulation reached), mm.
    float max_radius(float lambda_nm) const;

    /// The largest max_radius over all wavelengths, mm.
    float max_radius() const { return reach_; }

    /// The radius within which, at every wavelength, kProbeQuantile of the flux leaves, mm:
    /// the renderer's probes reach this far (so it loses at most 1 − kProbeQuantile of R_d).
    float probe_radius() const { return probe_radius_; }

    /// W(μ, λ) in sr⁻¹ (see above), μ in [0, 1] the cosine outside the medium. Held as
    /// W = T(μ) V(μ, λ), T = 1 − F(μ) the exact Fresnel transmission and V piecewise constant
    /// in μ², so that W vanishes at grazing angles as the transmission does.
    float exit_weight(float mu, float lambda_nm) const;
    /// V(μ, λ) = W / T (sr⁻¹): what the renderer multiplies by when it has chosen the
    /// transmitted branch of the boundary with probability T.
    float exit_ratio(float mu, float lambda_nm) const;

    /// A wavelength's place on the grid (lower grid index, weight of the upper one), for the
    /// overloads below that skip the lookup: a renderer locates its path's wavelengths once.
    struct Location {
        int k = 0;
        float t = 0.0f;
    };

    Location locate(float lambda_nm) const {
        Location l;
        locate(lambda_nm, &l.k, &l.t);
        return l;
    }

    float profile(float r_mm, Location at) const;
    float pdf(float r_mm, Location at) const;
    float exit_ratio(float mu, Location at) const;

    /// The grid wavelengths (the medium's), nm.
    const std::vector<float>& lambda_nm() const { return lambda_; }

    float ior() const { return ior_; }

    uint64_t key() const { return key_; }

    /// The whole table as text (one line per quantity, %.9g numbers: from_text gives back the
    /// same floats), headed by the format name and the fingerprint.
    std::string to_text() const;
    /// Parses to_text's output. Errors (kInvalidData): anything else, naming `name` and the
    /// line; a table of another fingerprint than `expected_key` (when non-zero).
    static Result<DiffuseProfile> from_text(std::string_view text,
                                            const std::string& name,
                                            uint64_t expected_key = 0);

    std::string to_string() const;

private:
    // One grid wavelength's table in optical units (σ_t = 1).
    struct Table {
        float sigma_t = 0.0f;            // mm⁻¹
        std::vector<double> mass;        // leaving flux per annulus, per unit incident flux
        std::vector<double> cdf;         // cdf[k] = Σ_{j<=k} mass / ρ_d
        std::vector<double> weight_mu;   // W per μ² bin
        double rho = 0.0;                // Σ mass
        double mean_radius = 0.0;        // optical units
        std::vector<float> density;      // R_d per annulus, mm⁻² (finish())
        std::vector<float> pdf_density;  // density / rho, mm⁻² (finish(); 0 for rho = 0)
    };

    static double edge(size_t k);  // annulus k spans [edge(k), edge(k + 1)), optical units
    // R_d of annulus j in mm⁻² and its pdf, in double (finish() stores them as floats).
    static double annulus_density(const Table& t, size_t j);
    static float table_profile(const Table& t, float r_mm);
    static float table_pdf(const Table& t, float r_mm);
    void locate(float lambda_nm, int* k, float* t) const;
    void finish();  // the cumulative tables and reach_ from the masses

    std::vector<float> lambda_;
    std::vector<Table> tables_;
    float ior_ = 1.0f;
    uint64_t key_ = 0;
    float reach_ = 0.0f;         // max_radius()
    float probe_radius_ = 0.0f;  // probe_radius()
};

}  // namespace hdr::render
