// SPDX-License-Identifier: MIT
#pragma once

/// Ward histogram adjustment with its human visibility model: G. Ward Larson, H. Rushmeier,
/// C. Piatko, "A Visibility Matching Tone Reproduction Operator for High Dynamic Range
/// Scenes", IEEE TVCG 3(4):291-306, 1997 (LBNL-39882).
///
/// Use this for: displaying a high dynamic range radiance map (a render, a merged exposure
/// stack) so that what is visible in the scene is visible on the display, optionally as a
/// human observer would see it (contrast sensitivity, glare, colour and acuity loss in the
/// dark). Not for: exact photometry (use `linear.h`), or local detail enhancement. For a large
/// file with bounded memory, the same operator over bands of rows: `ward_rows.h`.
///
/// Citations. Each step names the paper's quantity and the routine of Radiance's pcond (the
/// first author's implementation: src/px/pcond.c, pcond2.c, pcond3.c, pcond4.c of NREL/Radiance
/// at 2fcca99, the version in ../shared/tools/radiance) that computes it; we read that source
/// and checked every constant and formula below against it, and tests/tonemap/pcond_compare.cpp
/// runs pcond itself beside us (README.md, "Ward's operator and pcond"). We do not cite the
/// paper's section and equation numbers: we could not check them against the paper's text.
///
/// Where the paper and pcond agree we do what pcond does; where pcond departs from the paper we
/// follow the paper and `WardCompat` selects pcond's way ("paper/pcond" below); where the
/// paper says nothing we do what pcond does ("pcond"). The paper's side is our reading of its
/// pseudo-code and formulas, made without its text at hand: each difference is a switch.
///
///  1. Absolute luminance L = scale · Y in cd/m², Y the Rec.709 luminance of the pixel.
///     Default scale 179 lm/W (Radiance's WHTEFFICACY): pixels are radiance in W/sr/m², with
///     any file EXPOSURE already divided out by the reader (see `kMetaExposure`). pcond:
///     pcond2.c rgblum takes Y from the file's PRIMARIES, else Radiance's standard primaries
///     with an equal-energy white, 0.2651 R + 0.6701 G + 0.0648 B
///     (WardCompat::radiance_luminance); with a PRIMARIES line it also converts its output to
///     those standard primaries (pcond.c main chooses the output primaries before it reads the
///     header, then pcond2.c matscan), which we never do.
///  2. Foveal image (the paper's one-degree adaptation samples; pcond.c getfovimg): the
///     picture box-filtered to about one sample per degree of the field of view: the extent
///     of the image plane (Radiance's sqrt(hn2)) over the 1° FOVDIA, i.e. 2 tan(fov/2) / 1°
///     for perspective views (-vtv), 2 sin(fov/2) / 1° for hemispherical fisheyes (-vth),
///     fov / 1° across and 2 tan(fov/2) / 1° down for cylindrical panoramas (-vtc), fov / 1°
///     for angular fisheyes (-vta) and for `fov_degrees` of 180° or more. Sample i covers the
///     pixels x with i <= x fvx / w < i + 1, as pfilt -1 -b (pf3.c dobox). The field of view
///     comes from `fov_degrees`, else the image's VIEW metadata (`-vh`, `-vv`, `-vt?`), else
///     pcond's default (a 40° perspective view across the longer side).
///  3. Histogram of brightness B = ln L (100 bins, pcond HISTRES) over the foveal samples plus
///     16 stratified point samples per foveal sample (pcond3.c getlumsamp draws them at random
///     along the file; ours are stratified and seeded, so the two histograms differ by
///     sampling noise), the point set weighted to equal the foveal set. Bounds: ln(1.01 max L)
///     down to ln(min L), widened by one empty bin whose count is half the lowest bin (pcond3.c
///     comphist), within [1e-7, 1e7] cd/m² (pcond.h LMIN, LMAX).
///  4. Mapping by the cumulative distribution P (pcond3.c BLw/cf):
///     ln Ld = ln Ld_min + (ln Ld_max - ln Ld_min) P(ln Lw), P interpolated linearly in bins.
///  5. Linear ceiling (pcond3.c mkbrmap/clampf): contrast may not be exaggerated beyond a
///     linear mapping, d ln Ld / d ln Lw <= 1, i.e. no bin count above
///     T Δb / (ln Ld_max - ln Ld_min), T the current total and Δb the bin width. Bins are
///     trimmed to the ceiling and the ceiling recomputed until one pass trims at most 2.5%
///     (pcond CVRATIO) of the original total, and the mapping uses the trimmed histogram.
///     paper/pcond: pcond stops only when a pass trims at most 2.5% of the total before that
///     pass (`trimmings > mhistot*CVRATIO`: WardCompat::ceiling_current_total), which on dim
///     scenes with `contrast` runs on until the histogram is gone and pcond turns linear, and it
///     maps with the distribution made before the last pass (WardCompat::cdf_before_last_trim).
///     The final slope is at most 1 + 2.5% T0 / T (T0 the original, T the trimmed total).
///     If the trimmed total falls below 2.5% of the original, or the scene's range already fits
///     the display (bw_max - bw_min <= ln(Ld_max/Ld_min), pcond.c check2do), the operator falls
///     back to a linear mapping Ld = s Lw with s = sqrt(Ld_min Ld_max) / Lwa (Lwa the log-average
///     brightness of the histogram samples, pcond bwavg; with `contrast`,
///     s = ΔLt(sqrt(Ld_min Ld_max)) / ΔLt(Lwa), Ward 1994, pcond.c mapimage), shown as
///     v = s Lw / Ld_max (pcond: a display whose black is 0 in this mode), unclamped.
///     `fit_linear_range` instead clamps s so that the sampled range lands inside
///     [Ld_min, Ld_max] and uses the display model of step 7. (pcond -x writes this linear
///     mapping too large by WHTEFFICACY / Ld_max: pcond3.c putmapping reuses mapimage's scalef.)
///  6. Human visibility, each part separately:
///     contrast (pcond -s; pcond3.c clampf with htcontrs): the ceiling becomes
///       T Δb ΔLt(Ld) Lw / (ΔLt(Lw) Ld (ln Ld_max - ln Ld_min)),
///       with ΔLt the threshold-versus-intensity function of Ferwerda et al. 1996
///       (`threshold_vs_intensity`).
///     glare (pcond -v; pcond4.c compveil/addveil): the veiling luminance at each foveal
///       sample i is 8% (pcond VADAPT) of the mean of the other samples j less than 90° away,
///       weighted by cos θ_ij / θ_ij², θ_ij the angle between their view directions (Radiance's
///       viewray for the view type). paper/pcond: pcond's weight is cos θ · 0.5 / (1 - cos θ)
///       (WardCompat::veil_small_angle; 2.3% more at 30°). The foveal image becomes
///       0.92 L + veil and the histogram of step 3 is made again from it (compveil ends with
///       comphist: the veil is part of adaptation); each pixel becomes 0.92 L + veil, the veil
///       bilinearly interpolated. Skipped (reported) when the scene's range is under e^4.5
///       (pcond.c check2do). Over 4096 foveal samples (views wider than about 64°) the veil is
///       a convolution instead (see `tonemap_ward`).
///     color_loss (pcond -c; pcond3.c scotscan): below 5.62 cd/m² colour fades linearly in L to
///       the scotopic grey 0.062 R + 0.608 G + 0.330 B, reached at 5.62e-3 cd/m² (pcond's
///       TopMesopic, BotMesopic and scotopic weights). Skipped (reported) when the darkest 5%
///       are photopic (pcond.c check2do).
///     acuity (pcond -a; pcond4.c initacuity/acusample): each pixel is resampled from a
///       box-filtered MIP pyramid at the level whose sample spacing matches the sample rate
///       (1° / sqrt(ω)) / acuity(La) pixels per cycle, ω the solid angle of a pixel from the
///       view directions of the neighbouring foveal samples and La the (veiled) foveal
///       luminance, blending the two bracketing levels linearly in the spacing; acuity is the
///       paper's fit to Shaler's data, 17.25 atan(1.4 log10 La + 0.35) + 25.72 cycles/degree
///       (pcond4.c hacuity). paper/pcond: pcond takes half the pixel's solid angle
///       (`omega = 0.5 * sqrt(DOT(cp,cp))`, WardCompat::acuity_half_solid_angle), √2 more blur.
///       Skipped (reported) when even the darkest 5% resolve finer than a pixel at the view
///       centre (pcond.c check2do).
///     The foveal maps (veil, sample rate) and the pyramid levels are interpolated with
///     pcond's edge rule: linear extrapolation over the outer half sample (addveil, acuscan,
///     ascanval), resampled colours clamped at 0.
///  7. Display model: a display value v in [0, 1] emits Ld_min + (Ld_max - Ld_min) v cd/m²
///     (pcond3.c mapscan), so v = (Ld - Ld_min) / (Ld_max - Ld_min); RGB is scaled by v / Y
///     (hue kept). pcond: colours beyond [0, 1]³ are clipped per channel, as pcond writes them
///     unclipped and the display conversion clips (GamutMapping::kClip); kDesaturate keeps the
///     luminance instead. Then the display's encoding (display.h: sRGB, Display P3, BT.2100 PQ
///     or HLG, which encode the light Ld itself).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"
#include "hdr/tonemap/display.h"

namespace hdr::tonemap {

/// The parts of the human visibility model (step 6 above). `all()` is pcond -h.
struct HumanVisibility {
    bool contrast = false;    ///< pcond -s: ceiling from the threshold-versus-intensity function
    bool glare = false;       ///< pcond -v: veiling luminance from bright sources
    bool color_loss = false;  ///< pcond -c: mesopic/scotopic loss of colour
    bool acuity = false;      ///< pcond -a: loss of acuity in dark regions

    static HumanVisibility all() { return {true, true, true, true}; }

    bool any() const { return contrast || glare || color_loss || acuity; }
};

/// Where Radiance's pcond departs from the paper (the list at the top of this header and the
/// table in README.md). The defaults follow the paper; each flag selects pcond's way instead
/// and `pcond()` all of them.
struct WardCompat {
    /// Ceiling loop: stop when one pass trims at most 2.5% of the current, already trimmed
    /// total (pcond3.c mkbrmap: `trimmings > mhistot*CVRATIO`). Paper: of the original total
    /// (its ceiling pseudo-code fixes the tolerance before the loop).
    bool ceiling_current_total = false;
    /// Map with the cumulative distribution made before the last trimming pass (pcond3.c
    /// mkbrmap calls mkcumf at the top of each pass). Paper: with the final histogram.
    bool cdf_before_last_trim = false;
    /// Glare weight cos θ · 0.5 / (1 - cos θ) (pcond4.c compveil, "use approximation
    /// instead" of acos). Paper: cos θ / θ² (pcond's weight is 2.3% larger at 30°, 23% at 90°).
    bool veil_small_angle = false;
    /// Acuity sample rate from half the solid angle of a pixel (pcond4.c initacuity:
    /// `omega = 0.5 * sqrt(DOT(cp,cp))`), √2 more blur than the pixel's solid angle gives.
    bool acuity_half_solid_angle = false;
    /// Not a difference from the paper but a colour convention: luminance
    /// 0.2651 R + 0.6701 G + 0.0648 B, from Radiance's standard primaries with an equal-energy
    /// white (color.h CIE_rf/gf/bf), which pcond2.c rgblum assumes for a picture without a
    /// PRIMARIES line. Default: Rec.709, 0.2126 R + 0.7152 G + 0.0722 B (libhdr's pixels).
    bool radiance_luminance = false;

    static WardCompat pcond() { return {true, true, true, true, true}; }
};

/// How display colours outside [0, 1]³ are brought back (the paper says nothing about it).
enum class GamutMapping {
    /// Each channel clipped to [0, 1] (pcond: mapscan scales the colour by v / L and writes it
    /// unclipped; a display conversion such as ra_tiff then clips each channel). Lamp cores
    /// keep their hue at full brightness.
    kClip,
    /// Towards the pixel's grey (y, y, y) just enough that the largest channel is 1, keeping
    /// its luminance; white when y >= 1.
    kDesaturate,
};

struct WardParams {
    double ld_min = 1.0;    ///< darkest usable display luminance, cd/m², > 0
    double ld_max = 100.0;  ///< display white, cd/m², > ld_min
    /// Horizontal field of view in degrees, (0, 360]. Unset: the image's VIEW, else 40° on
    /// the longer side.
    std::optional<double> fov_degrees;
    /// cd/m² per unit of pixel luminance, > 0. Unset: 179 (radiance in W/sr/m²).
    std::optional<double> scale;
    HumanVisibility human;
    WardCompat compat;
    GamutMapping gamut = GamutMapping::kClip;
    /// Linear fallback (step 5): false as pcond.c mapimage, v = s Lw / Ld_max with
    /// s = sqrt(Ld_min Ld_max) / Lwa; true: v = (s Lw - Ld_min) / (Ld_max - Ld_min) with s
    /// clamped so that the sampled range stays on the display.
    bool fit_linear_range = false;
    DisplayParams display;
    /// Seed of the stratified point samples of step 3 (the result is deterministic for a seed
    /// and independent of the thread count).
    uint64_t seed = 1;
    /// Worker threads of our own parallel loops (a TBB arena; 0 = all available). OpenCV calls
    /// inside (the foveal and pyramid resizes, the glare FFT) use OpenCV's own pool.
    int threads = 0;

    Result<void> validate() const;
};

/// The world -> display mapping found by the operator; cheap to copy, usable on its own.
struct WardCurve {
    double ld_min = 1.0;
    double ld_max = 100.0;
    bool linear = false;  ///< true: Ld = linear_scale · Lw
    double linear_scale = 0.0;
    /// Linear: v = Ld / ld_max (pcond's linear mode) instead of (Ld - ld_min) / (ld_max - ld_min).
    bool linear_from_zero = false;
    double bw_min = 0.0;      ///< ln cd/m², lower edge of the histogram
    double bw_max = 0.0;      ///< ln cd/m², upper edge
    std::vector<double> cdf;  ///< cumulative distribution at the bin edges (bins + 1 values)
    bool black = false;       ///< nothing visible: every pixel maps to v = 0

    /// Display luminance (cd/m², within [ld_min, ld_max]; [0, ld_max] for a linear curve
    /// with linear_from_zero) for world luminance `lw` (cd/m²).
    double display_luminance(double lw) const;
    /// Linear display value v = (Ld - ld_min) / (ld_max - ld_min) in [0, 1] (Ld / ld_max for
    /// a linear curve with linear_from_zero).
    double display_value(double lw) const;
};

struct WardReport {
    InputFaults faults;
    double scale = 179.0;  ///< cd/m² per unit pixel luminance actually used
    double fov_h = 0.0;    ///< horizontal / vertical field of view used, degrees
    double fov_v = 0.0;
    std::string fov_source;  ///< "parameter", "VIEW metadata" or "default"
    int foveal_width = 0;    ///< foveal image size (about 1 sample per degree)
    int foveal_height = 0;
    size_t point_samples = 0;      ///< extra point samples in the histogram
    LogHistogram histogram;        ///< the brightness histogram (ln cd/m²), 100 bins
    std::vector<double> adjusted;  ///< the histogram after ceiling trimming (same bins)
    int ceiling_iterations = 0;
    double log_average = 0.0;  ///< Lwa: exp of the mean foveal brightness, cd/m²
    double world_min = 0.0;    ///< smallest / largest sampled luminance, cd/m²
    double world_max = 0.0;
    bool linear_fallback = false;  ///< true when the mapping is linear (see reason)
    std::string fallback_reason;
    HumanVisibility applied;  ///< the human options that were actually applied
    /// Glare: true when the veil was summed over every pair of foveal samples (at most 4096
    /// samples), false when the FFT approximation was used (wider views).
    bool veil_exact = false;
    std::vector<std::string> notes;  ///< why requested options were skipped
    WardCurve curve;
    std::vector<CurvePoint> curve_points;  ///< the mapping at the bin centres (pcond -x)
    size_t clipped_pixels = 0;             ///< pixels outside the gamut (clipped or desaturated)
};

struct WardResult {
    Image image;  ///< encoded display values in [0, 1]; 3 channels (1 for grey input)
    WardReport report;
};

/// Tone-maps `image` (1, 3 or 4 channels of radiance, RGB Rec.709; alpha is dropped) by
/// histogram adjustment. Uses the image's VIEW metadata for the field of view (see WardParams).
/// Errors: kInvalidArgument for invalid params, kInvalidData for an unparsable VIEW, kUnsupported
/// for other channel counts or an empty image. Thread-safe (no shared state).
///
/// Glare: for grids of at most 4096 foveal samples (views up to about 64° across) the veil is
/// the exact double sum of step 6, O(n²). Wider views would cost 4·10⁹ pairs for a 360° x 180°
/// panorama, so there the angle between samples i and j is approximated from their grid offset
/// times the sample spacing at the view centre, which makes both sums of the veil 2-D
/// convolutions with the kernel cos θ / θ², computed by FFT (OpenCV's DFT-based filter2D) in
/// O(n log n). How far that is from the exact veil over 40° and 60° views and next to a source
/// (tests/tonemap/ward_test.cpp, WardGlare.*), the exact sum's cost, and speed and memory
/// against pcond: docs/measurements.md #19.
Result<WardResult> tonemap_ward(const Image& image,
                                const WardParams& params,
                                const ProgressFn& progress = {});

/// The same, consuming `image` (e.g. a frame buffer or a freshly read file that is not needed
/// afterwards): its buffer is sanitised in place and reused for the result when it has 1 or 3
/// channels, saving a full-size allocation. Results are identical to the const& overload.
Result<WardResult> tonemap_ward(Image&& image,
                                const WardParams& params,
                                const ProgressFn& progress = {});

/// The threshold-versus-intensity function ΔLt(La) (cd/m², La in cd/m²) of Ferwerda,
/// Pattanaik, Shirley & Greenberg 1996 ("A model of visual adaptation for realistic image
/// synthesis", SIGGRAPH 96), as pcond3.c htcontrs combines it: log10 ΔLt is the rod curve,
/// (0.405 log10 La + 1.6)^2.18 - 2.86 below log10 La = -1.44 and log10 La - 0.395 up to
/// log10 La = -0.0184 (La ≈ 0.96 cd/m²), then the cone curve, (0.249 log10 La + 0.65)^2.7 - 0.72
/// up to log10 La = 1.9 and log10 La - 1.255 above; constant 10^-2.86 below La = 1.148e-4.
double threshold_vs_intensity(double adaptation_luminance);

/// Visual acuity (cycles per degree) at adaptation luminance `la` (cd/m²): the paper's fit to
/// Shaler's 1937 data, 17.25 atan(1.4 log10 La + 0.35) + 25.72 (pcond4.c hacuity), with La
/// taken at least 1e-7 cd/m² (pcond's visibility floor, 0.45 cycles/degree; the fit itself
/// turns negative below 3e-9 cd/m²).
double visual_acuity(double la);

}  // namespace hdr::tonemap
