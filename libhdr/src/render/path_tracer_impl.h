// SPDX-License-Identifier: MIT
#pragma once

// The path tracer shared by render() and estimate_slab() (private): one spectral path from a
// point and direction to the light, with the estimator described in hdr/render/renderer.h
// (hero wavelengths with spectral MIS, exact free flights, NEE and refractive NEE with the
// balance heuristic, Fresnel boundaries, roulette).

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "hdr/core/rng.h"
#include "hdr/render/bssrdf.h"
#include "hdr/render/sampled_spectrum.h"
#include "hdr/render/scene.h"

namespace hdr::render::detail {

// What a path needs to know of the scene and the render.
struct TraceContext {
    const Scene* scene = nullptr;
    const Medium* medium = nullptr;
    const LightProbe* env = nullptr;
    float env_scale = 1.0f;
    bool matched = false;
    bool flat_spectrum = false;  // environment radiance = luminance at every λ (slab mode)
    int64_t max_depth = 0;
    float eps = 1e-4f;
    bool refractive_nee = true;  // NEE through a smooth boundary (RenderParams)
    // The BSSRDF mode (RenderParams::bssrdf): the body's interior replaced by this profile.
    const DiffuseProfile* bssrdf = nullptr;
    // BSSRDF mode: the entry points x_i sampled for a camera ray's first exit point x_o
    // (RenderParams::bssrdf_probes; splitting, each with 1/bssrdf_probes of the weight and its
    // own point of the pixel's sequence). Nearly all the glass's variance lies downstream of
    // x_o (the entry point, its light sample and its continuation), while the camera ray, its
    // reflected branch and the background pixels cost about as much as two or three entry
    // points (docs/measurements.md "#14 (session 5)").
    int bssrdf_probes = 1;
    // Zoned similarity (RenderParams::zoned_similarity; zoned_impl.h): deeper than the body's
    // inset shape `zone_inner` the medium is `deep_medium` (the similarity-theory medium).
    // nullptr: the exact medium everywhere (also when no point is deep enough).
    std::shared_ptr<const Medium> deep_medium;
    Shape zone_inner;
    // hero_after (RenderParams::hero_after): after this many scattering events a path carries
    // only its hero wavelength (its contributions are then weighted 1 for the hero, 0 for the
    // others); < 0: spectral MIS on every event.
    int64_t hero_after = -1;
    bool depth_window = false;  // RenderParams::depth_window
    // RenderParams::guiding (DwivediGuiding): the guided walk's share of the paths (0: off), its
    // vertices' probability of Dwivedi's direction, and ν0 (0: from the albedo).
    float guide_probability = 0.0f;
    float guide_direction_probability = 0.5f;
    float guide_nu0 = 0.0f;
};

/// Sets ctx's zones for zoned similarity with depth `d_tmfp` (>= 0, may be +inf) in transport
/// mean free paths of the medium's least extinguished wavelength (zoned.cpp).
void set_zoned_similarity(TraceContext* ctx, double d_tmfp);

/// One path from `o` in direction `d` (|d| = 1) at the wavelengths `lambdas` (hero first):
/// per wavelength, the estimate of the radiance arriving at `o` from direction −d, weighted by
/// the spectral balance heuristic (see renderer.h; spectrum_to_rgb with the hero's selection
/// pdf turns it into RGB). Adds the path's vertices (scattering and surface events) to
/// `*vertices`. `r_init`: the ratios p_λ(λ_j) / p_λ(λ_hero) of the wavelength-selection pdfs,
/// which start the path-pdf ratios (ones for uniform λ sampling). `split_first`: at the ray's
/// first hit of a refracting body, follow both the reflected (weight F, traced as its own path)
/// and the refracted branch (weight 1 − F) instead of choosing one with probability F: the
/// highlights of bright probe regions on the glass (F ≈ 0.03–0.1 of a light 25× brighter than
/// the milk) then carry no Fresnel-choice noise.
SampledSpectrum trace_path(const TraceContext& ctx,
                           const SampledSpectrum& lambdas,
                           const Eigen::Vector3f& o,
                           const Eigen::Vector3f& d,
                           Rng& rng,
                           uint64_t* vertices,
                           const SampledSpectrum& r_init = SampledSpectrum::Ones(),
                           bool split_first = false,
                           const float* strata = nullptr);

/// The random numbers of a path's first BSSRDF vertex (probe axis, radius, azimuth, hit, light
/// sample, continuation) that render() takes from a stratified set per pixel (`strata` of
/// trace_path: TraceContext::bssrdf_probes × kBssrdfStrata numbers in [0, 1), each uniform on
/// its own, kBssrdfStrata per entry point).
inline constexpr int kBssrdfStrata = 10;

/// SplitMix64 (Steele, Lea & Flood 2014): the seed hash of pixels and slab faces.
inline uint64_t splitmix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

}  // namespace hdr::render::detail
