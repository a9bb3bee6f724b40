// SPDX-License-Identifier: MIT
#pragma once

/// The medium renderer: spectral Monte Carlo solution of the radiative transfer equation in a
/// homogeneous medium inside a dielectric body, lit by a light probe; the slab validation
/// estimator; and exact combination of partial renders split across machines.
///
/// Use this for: radiance images of media (`render`), reflectance/transmittance checks against
/// exact radiative-transfer tables (`estimate_slab`), and merging the parts of a render that was
/// split by sample ranges (`combine_partial_renders`). Not for: surfaces beyond one diffuse
/// table top.
///
/// The estimator (one path per sample, camera to light):
/// - Spectral: hero-wavelength sampling (Wilkie et al. 2014, EGSR), kPathWavelengths
///   wavelengths per path. Free-flight distances and scattering directions are sampled with the
///   hero's σ_t and phase function; every wavelength's contribution is weighted by the balance
///   heuristic over all the path's wavelengths' path pdfs (Wilkie et al. eq. 8; the ratios
///   r_j = p_j / p_hero are tracked along the path, as pbrt-v4's `r_u`), so chromatic σ_t is
///   handled without bias and the weights stay bounded by kPathWavelengths · Π albedo.
/// - Free-flight sampling: exact (delta-tracking is unnecessary in a homogeneous medium),
///   t = −ln(1 − ξ) / σ_t,hero, and the exit intersection is computed only when the sampled
///   point lies outside the (convex) body. Mie phase functions sharing a μ grid are looked up
///   once per vertex for all of a path's wavelengths and sampled with alias tables
///   (PhaseTableSet).
/// - Hero wavelengths are stratified over a pixel's samples (below). In dense chromatic media
///   (whole milk: σ_t 26–104 mm⁻¹ over the spectrum, ~1500 events) the spectral MIS weights
///   collapse onto one wavelength per path whatever the estimator; `single_wavelength` then
///   gives the same mean at a lower cost per sample (bench_render --noise measures both).
/// - Next-event estimation to the probe from medium and table vertices where the connection
///   crosses no refracting boundary (index-matched bodies), with the transmittance along it;
///   combined with phase/BRDF sampling by the balance heuristic (Veach 1997, §9.2), extended to
///   the spectral pdfs so that the (technique, hero) weights sum to one.
/// - Refractive next-event estimation through a smooth boundary (`refractive_nee`): from a
///   scattering vertex within 8 mean free paths of a planar face (box, slab, cylinder cap) or
///   of a cylinder's side (and within 3 % of its radius), a probe direction w is sampled and the
///   inside direction that refracts exactly into w is solved for (closed form for a plane; a
///   1-D specular constraint on the exit azimuth for the side, cf. Hanika et al. 2015,
///   "Manifold next event estimation"); the pdf is converted to inside solid angle with the
///   exact |dw/dd| (η² cos θ_i / cos θ_o for a plane, Walter et al. 2009; with the curvature
///   term for the side), and the Fresnel transmission, η² radiance scaling and transmittance
///   are applied. Phase-sampled paths that leave straight through the same patch get the
///   balance-heuristic weight against it (the connection is re-solved for their direction),
///   so the estimator stays unbiased; spheres use phase sampling only. Without it, light from
///   a small bright probe region reaches milk behind glass only when a leaving path happens to
///   point at it.
/// - Splitting at the camera ray's first hit of a refracting body: the reflected (weight F)
///   and refracted (1 − F) branches are both followed, so highlights carry no Fresnel-choice
///   noise.
/// - Smooth dielectric boundaries: unpolarised Fresnel reflectance (Born & Wolf §1.5.3),
///   total internal reflection, reflect-or-refract chosen with probability F, and the n²
///   radiance scaling on refraction (radiance/n² is invariant, Veach 1997 §5.2).
/// - A glass wall (Body::wall, nested dielectrics): every crossing of air/glass, glass/medium
///   (relative index ior / wall ior) and the free surface is such a boundary, found by
///   Body::next_crossing; refractive NEE then connects only through the free surface (the
///   single-interface solution does not hold through the glass: phase sampling alone reaches
///   light through the side and base, unbiased), its connections tested against the glass
///   above; the BSSRDF mode refuses a wall.
/// - Russian roulette after every vertex with survival probability min(1, max_i w_i), w_i the
///   current spectral weight with the boundary's η² radiance scaling divided out (pbrt-v4's
///   `etaScale`): unbiased, and in a high-albedo medium the kill probability per vertex is
///   ≈ 1 − albedo, so thousand-event paths survive. There is no depth cap unless
///   `RenderParams::max_depth` is set.
/// - Determinism: sample s of pixel (x, y) uses Rng(hash(seed, x, y), s), so an image is
///   bit-identical for a given seed whatever the thread count, and sample ranges can be
///   rendered separately and combined (to float rounding: docs/measurements.md #15).
/// - Noise-targeted rendering (`RenderParams::noise_target`): each tile takes samples in
///   batches of `noise_batch` per pixel until its estimated relative error (below) is at most
///   the target, or `spp` (the cap) is reached. The estimate of a tile of P pixels after n
///   samples is E = sqrt((1/P) Σ_p s²_p / n) / ((1/P) Σ_p Ȳ_p), with Ȳ_p the pixel's mean
///   luminance (Rec.709 Y) and s²_p the unbiased sample variance of its per-sample luminance:
///   the standard error of one render's pixels relative to the tile's mean, which is what two
///   renders with different seeds measure as sqrt(mean (Y₁ − Y₂)² / 2) / mean Y
///   (tests/render/noise_target_test.cpp checks the two agree within a factor 1.3). The stop
///   decision uses only the tile's own samples, which depend only on the seed and the sample
///   indices, so the image is deterministic whatever the thread count, and each pixel of a
///   tile that took n samples equals that pixel of a fixed render with spp = n (bit for bit).
///   Like any adaptive stop it is biased in principle (a tile that by chance saw no rare
///   bright path looks converged early); at least `noise_batch` samples (default 16) are taken
///   before the first decision to keep that small.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"
#include "hdr/render/bssrdf.h"
#include "hdr/render/scene.h"

namespace hdr::render {

/// The zoned-similarity depth hdr-render --zoned-similarity uses unless told otherwise, in
/// transport mean free paths (RenderParams::zoned_similarity): chosen from the slab and
/// milk-glass errors against the exact estimator (apps/hdr-render/README.md, "Zoned
/// similarity"; docs/measurements.md #14 (session 5)).
inline constexpr double kDefaultZonedDepth = 8.0;

/// The largest image side render() accepts (a 65536² image is 51 GB of float RGB).
inline constexpr int kMaxRenderSide = 65536;

/// Zero-variance-based (Dwivedi) guiding of the exact estimator's walk in the body (exact:
/// path_tracer.cpp init_guiding, guiding_impl.h). A share `probability` of the paths take the
/// guided walk: at each scattering vertex the direction is drawn, with probability
/// `direction_probability`, towards the nearest boundary point with p(μ0) ∝ 1 / (ν0 − μ0),
/// else from the phase function, and the distance with σ_t (1 − μ0 / ν0) (Křivánek & d'Eon
/// 2014, Meng et al. 2016); the other paths take the classical walk. Both walks' path pdfs
/// are carried for every wavelength and combined by the balance heuristic (one sample, with
/// the spectral MIS), so any setting converges to the same image. It does not pay on the milk
/// glass (a forward phase and a transport albedo near 1: ν0 ≈ 180 mean free paths), hence off
/// by default: docs/measurements.md #14 (session 6).
struct DwivediGuiding {
    /// The share of paths that take the guided walk, in [0, 1); 0: off (the default).
    double probability = 0.0;
    /// In a guided walk, the probability of Dwivedi's direction at a vertex, in [0, 1] (1: the
    /// zero-variance-based walk of an isotropic medium; 0: distances only, the phase function
    /// keeping a forward medium's peak).
    double direction_probability = 0.5;
    /// ν0 in mean free paths of each wavelength, > 1 (smaller: more strongly towards the
    /// boundary); 0: each wavelength's own, from its transport albedo
    /// σ_s (1 − g) / (σ_s (1 − g) + σ_a) (d'Eon & Křivánek 2020 eq. 67) times σ_t / σ_t'.
    double nu0 = 0.0;
};

struct RenderParams {
    int width = 256;           ///< pixels, in [1, kMaxRenderSide]
    int height = 256;          ///< pixels, in [1, kMaxRenderSide]
    int spp = 16;              ///< samples per pixel, >= 1
    int64_t first_sample = 0;  ///< index of the first sample (for split renders), >= 0
    uint64_t seed = 1;
    int threads = 0;        ///< 0 = all hardware threads
    int tile_size = 16;     ///< pixels, >= 1
    int64_t max_depth = 0;  ///< scattering/surface events per path; 0 = unlimited
    /// Next-event estimation through the smooth dielectric boundary (refractive NEE, see
    /// above). Unbiased either way; off only to measure what it buys.
    bool refractive_nee = true;
    /// Each path carries only its hero wavelength (no spectral MIS): the plain single-
    /// wavelength estimator, for tests and noise comparisons. Unbiased either way.
    bool single_wavelength = false;
    /// Spectral MIS on the first `hero_after` scattering events of a path only: from the
    /// (hero_after + 1)-th event on, the path carries its hero wavelength alone (its
    /// contributions weighted 1 for the hero, 0 for the others), so a long path in a dense
    /// chromatic medium is roulette-d and priced as a single-wavelength path while short paths
    /// (glints, single scattering) keep the spectral MIS that keeps their colour noise down.
    /// Unbiased: the weighting is chosen by the path's own number of events, the same for
    /// every choice of hero, so the weights of the wavelengths' techniques still sum to one
    /// (path_tracer.cpp, to_hero_only). < 0: spectral MIS throughout (the default).
    int64_t hero_after = -1;
    /// Roulette and splitting on a weight window around the path's expected contribution
    /// β e^{−σ_tr z} (z the depth below the body's surface; the diffusion solution as the
    /// adjoint, Vorba & Křivánek 2016): deep paths, whose light mostly never comes back out,
    /// are roulette-d, and the survivors that come back near the surface are split (at most 8
    /// copies). Unbiased either way (path_tracer.cpp, depth_window); its effect on the milk
    /// glass: docs/measurements.md #14 (session 5).
    bool depth_window = false;
    /// Zero-variance-based guiding of the walk in the body (exact; see DwivediGuiding). Not
    /// with `bssrdf` or `zoned_similarity`.
    DwivediGuiding guiding;
    /// Hero wavelengths stratified over each pixel's samples (see render's comment); false
    /// draws them independently per sample. Unbiased either way.
    bool stratify_wavelengths = true;
    /// Noise-targeted rendering (see above): 0 = off (every pixel takes `spp` samples); else
    /// the relative error at which a tile stops, in (0, 1), with `spp` as the cap.
    double noise_target = 0.0;
    /// Samples per pixel between two stop decisions of noise-targeted rendering, >= 2.
    int noise_batch = 16;
    /// Also return each pixel's estimated variance of its mean (RenderResult::variance).
    /// Needs spp >= 2 (and noise_batch >= 2 with a noise target).
    bool variance = false;
    /// BSSRDF mode, an APPROXIMATION (hdr-render --bssrdf): the body's interior is replaced by
    /// this diffuse profile of its medium (hdr/render/bssrdf.h; computed for the body's ior and
    /// the medium's wavelength grid). A path that meets the body is reflected (Fresnel) or
    /// leaves it again at a point sampled from the profile (probe rays along three axes, the
    /// balance heuristic over axes and wavelengths), where the light arriving is estimated by
    /// next-event estimation and a cosine-distributed direction weighted by W(μ); a camera
    /// ray's first exit point is split into bssrdf_probes entry points, each with its own point
    /// of the pixel's rotated Kronecker sequence (unbiased). Paths
    /// take a few events instead of ~1500 in milk; light that crosses the body (to the table
    /// behind it) and the body's curvature within the profile's reach are not modelled. Its
    /// measured error is in apps/hdr-render/README.md ("BSSRDF"). nullptr: the exact estimator.
    std::shared_ptr<const DiffuseProfile> bssrdf;
    /// BSSRDF mode: the entry points sampled for a camera ray's first exit point (splitting),
    /// >= 1; 1 is the unsplit estimator (why 8: docs/measurements.md #14).
    int bssrdf_probes = 8;
    /// Zoned similarity, an APPROXIMATION (hdr-render --zoned-similarity D): the body's
    /// medium is exact (its own σ_s and phase function) within depth D of the boundary and the
    /// similarity-theory medium (Medium::similarity: σ_s (1 − g), isotropic, the same σ_a)
    /// deeper, so the long diffuse part of a path takes cheap isotropic steps while the light
    /// that leaves the surface keeps the exact angular structure of its last events. D is in
    /// transport mean free paths ℓ* = Medium::max_transport_mean_free_path() (the wavelength
    /// where 1/(σ_s (1 − g) + σ_a) is longest): one zone for all wavelengths, so the spectral
    /// MIS is that of one zoned medium, and the unit in which similarity theory's error decays,
    /// so the same D fits slabs in optical units and milk in mm. A flight that crosses between
    /// the zones is sampled as a piecewise-homogeneous medium (exact for the zoned medium).
    /// D = 0 is plain similarity (the whole body), D = +inf the exact estimator (the same
    /// numbers for a seed). Its measured error: apps/hdr-render/README.md ("Zoned
    /// similarity"). nullopt: off. Not with `bssrdf`.
    std::optional<double> zoned_similarity;
    /// What is rendered, in words (hdr-render writes its scene, medium and probe flags):
    /// recorded with the image (RenderProvenance) so that combine_partial_renders refuses parts
    /// of different scenes. One line (no newline); empty: not recorded.
    std::string scene_label;

    /// Bytes render() allocates: the width × height float RGB image it returns, twice with
    /// `variance` (the scene's medium tables and probe are the caller's). For a check against the
    /// machine's memory before rendering; sizes beyond kMaxRenderSide count as they are.
    uint64_t estimated_bytes() const;

    /// kInvalidArgument for a size outside [1, kMaxRenderSide] per side (the message gives
    /// estimated_bytes()), spp < 1, or negative first_sample/threads/max_depth, tile_size < 1,
    /// a scene_label with a newline, noise_target outside [0, 1), noise_batch < 2, or
    /// `variance` with spp < 2, a zoned-similarity depth that is negative or NaN, or given with
    /// `bssrdf`, or `guiding` outside its ranges or given with `bssrdf` or `zoned_similarity`.
    Result<void> validate() const;
};

/// kInvalidArgument unless `profile` was computed for `body`: the same refractive index and the
/// medium's wavelength grid, and no glass wall (Body::wall: the profile models one medium/air
/// boundary). render() checks this for RenderParams::bssrdf.
Result<void> check_profile_matches(const DiffuseProfile& profile, const Body& body);

/// Per-render statistics.
struct RenderReport {
    uint64_t paths = 0;
    uint64_t vertices = 0;  ///< scattering events + surface interactions, all paths
    double seconds = 0.0;   ///< wall clock
    int threads = 0;
    bool cancelled = false;  ///< stopped by the cancel flag; the image is incomplete

    double mean_depth() const { return paths ? static_cast<double>(vertices) / paths : 0.0; }

    double vertices_per_second() const { return seconds > 0 ? vertices / seconds : 0.0; }

    std::string to_string() const;
};

struct RenderResult {
    /// width × height linear Rec.709 RGB; metadata: kMetaSampleCount = spp and the
    /// RenderProvenance {scene_label, {seed, first_sample, spp}}; with a noise target also the
    /// header line "NOISE_TARGET=<t>" (its pixels hold different sample counts, so
    /// combine_partial_renders refuses it) and "SAMPLES_PER_PIXEL=<min>..<max>".
    Image image;
    /// With RenderParams::variance: per pixel and channel, the estimated variance of the
    /// pixel's mean, s² / n (s² the unbiased sample variance of the per-sample values, n the
    /// pixel's samples); its square root is the pixel's standard error. Empty otherwise.
    Image variance;
    /// Per tile (row-major, tiles of tile_size²): the samples per pixel taken, and the
    /// estimated relative error E at the end (the formula above; 0 for a black tile).
    std::vector<int> tile_samples;
    std::vector<double> tile_errors;
    RenderReport report;
};

/// Renders `scene`. `progress` (optional) gets the fraction of tiles done; `cancel`
/// (optional) is polled between rows of tiles' pixels; when it becomes true the render stops
/// early and returns with report.cancelled set. Errors: kInvalidArgument for invalid params
/// or scene, and when the image cannot be allocated (the message gives its size; no
/// std::bad_alloc escapes).
Result<RenderResult> render(const Scene& scene,
                            const RenderParams& params,
                            const ProgressFn& progress = {},
                            const std::atomic<bool>* cancel = nullptr);

/// The laterally infinite slab of the validation mode: optical thickness `tau`, single-
/// scattering albedo `albedo`, HG phase with asymmetry `g`, refractive index `n_rel` relative
/// to the outside on both faces (1 = no boundary), observed at `view_deg` from the normal.
struct SlabParams {
    double albedo = 0.9;    ///< [0, 1]
    double tau = 2.0;       ///< > 0
    double g = 0.75;        ///< (−1, 1)
    double n_rel = 1.0;     ///< > 0
    double view_deg = 0.0;  ///< [0, 90)
    int64_t spp = 100000;   ///< paths per quantity, >= 1
    uint64_t seed = 1;
    int threads = 0;
    /// Render the similarity-theory medium instead (Medium::similarity: σ_s (1 − g),
    /// isotropic) to measure that approximation's error against the exact result.
    bool similarity = false;
    /// A tabulated phase function (e.g. milk's Mie phase at one wavelength) instead of HG
    /// with `g` (which is then not used); nullptr: HG.
    std::shared_ptr<const TabulatedPhase> phase;
    /// With `phase`: render its δ-M truncation with this fraction f (Medium::delta_m), to
    /// measure that approximation against the exact phase; 0 = exact.
    double delta_m = 0.0;
    /// Zoned similarity with depth D in transport mean free paths (RenderParams::
    /// zoned_similarity), to measure it against the exact estimator; nullopt: off. Not with
    /// `similarity` or `delta_m`.
    std::optional<double> zoned_similarity;
    /// RenderParams::guiding (exact), to check it against the references. Not with
    /// `zoned_similarity`.
    DwivediGuiding guiding;

    Result<void> validate() const;
};

struct SlabResult {
    double reflectance = 0, reflectance_se = 0;      ///< total (incl. specular), ± std. error
    double transmittance = 0, transmittance_se = 0;  ///< total (incl. unscattered)
    RenderReport report;
};

/// Estimates total reflectance and transmittance of a collimated beam from direction
/// `view_deg`, by reciprocity as the radiance seen at the slab from that direction under a
/// uniform sky of radiance 1 (sky side: R; far side: T), with the same path tracer as
/// `render` (spectral weights, NEE + MIS, Fresnel, roulette). Compare with van de Hulst 1980,
/// "Multiple Light Scattering", Table 35, and adding-doubling (Prahl 1995). `progress`
/// (optional) gets the fraction of paths traced. Errors: kInvalidArgument for invalid params
/// or when the per-chunk sums cannot be allocated (an absurd spp).
Result<SlabResult> estimate_slab(const SlabParams& params, const ProgressFn& progress = {});

/// Records `n` samples per pixel in `m`: kMetaSampleCount, plus a header line
/// "SAMPLE_COUNT=n" so that the count survives formats that keep only header lines (.hdr).
void set_sample_count(Metadata& m, int64_t n);

/// The samples per pixel recorded by set_sample_count (either form), or nullopt.
std::optional<int64_t> sample_count(const Metadata& m);

/// Sample indices first .. first + count − 1 of pixel seeds derived from `seed` (render's
/// Rng(hash(seed, x, y), index)).
struct SampleRange {
    uint64_t seed = 0;
    int64_t first = 0;
    int64_t count = 0;

    bool operator==(const SampleRange&) const = default;
};

/// What a render is of, recorded with its image so that partial renders can be checked
/// before they are combined: the scene in words (RenderParams::scene_label) and the sample
/// ranges the image averages (one for a render; the union for a combination).
struct RenderProvenance {
    std::string scene;
    std::vector<SampleRange> samples;

    bool operator==(const RenderProvenance&) const = default;
};

/// Records `p` in `m` as header lines "RENDER_SCENE=<scene>" (when not empty) and
/// "RENDER_SAMPLES=<seed>:<first>+<count>,..." (both survive .exr and .hdr), replacing earlier
/// ones.
void set_render_provenance(Metadata& m, const RenderProvenance& p);

/// The provenance recorded by set_render_provenance, or nullopt when `m` holds none (e.g. a
/// render made before it was recorded) or it does not parse.
std::optional<RenderProvenance> render_provenance(const Metadata& m);

/// Combines renders of the same scene made over disjoint sample ranges: the per-pixel mean
/// weighted by each part's kMetaSampleCount, so that parts of n_1 … n_k samples give exactly
/// the image of n_1 + … + n_k samples (up to float rounding) when the parts were rendered with
/// the same seed and consecutive `first_sample` ranges (or different seeds: then it is the
/// average of independent estimates). The result's sample count is the total, and its
/// provenance the parts' ranges. Errors: kInvalidArgument for no parts; kInvalidData for a
/// part without a positive sample count, of a different shape, rendered to a noise target
/// (header line NOISE_TARGET: its pixels hold different sample counts), and, from the parts'
/// provenance: parts of different scenes (RENDER_SCENE), parts holding the same samples (the
/// same seed and overlapping index ranges, e.g. one part given twice: they would be counted
/// twice), or a part with provenance beside one without (they cannot be checked). Parts that
/// all lack provenance are combined on their sample counts alone. kInvalidArgument also when
/// the result cannot be allocated.
/// `names` (same length as parts, or empty) are used in messages.
Result<Image> combine_partial_renders(std::span<const Image> parts,
                                      std::span<const std::string> names = {});

}  // namespace hdr::render
