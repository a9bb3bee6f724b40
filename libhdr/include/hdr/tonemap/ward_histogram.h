// SPDX-License-Identifier: MIT
#pragma once

/// Ward histogram adjustment with its human visibility model: G. Ward Larson, H. Rushmeier,
/// C. Piatko, "A Visibility Matching Tone Reproduction Operator for High Dynamic Range
/// Scenes", IEEE TVCG 3(4):291-306, 1997 (LBNL-39882).
///
/// Use this for: displaying a high dynamic range radiance map (a render, a merged exposure
/// stack) so that what is visible in the scene is visible on the display, optionally as a
/// human observer would see it (contrast sensitivity, glare, colour and acuity loss in the
/// dark). Not for: exact photometry (use `linear.h`), or local detail enhancement.
///
/// Citations. Each step names the paper's quantity and the routine of Radiance's pcond (the
/// authors' implementation, src/px/pcond.c, pcond3.c, pcond4.c) that computes it; we checked
/// every constant and formula below against that source. We do not cite the paper's section
/// and equation numbers: the ones written here before were from memory and could not be
/// checked against the paper's text, so rather none than wrong ones.
///
/// The algorithm (where the paper leaves a choice we follow pcond; deviations are marked
/// "deviation"):
///  1. Absolute luminance L = scale · Y in cd/m², Y the Rec.709 luminance of the pixel.
///     Default scale 179 lm/W (Radiance's WHTEFFICACY): pixels are radiance in W/sr/m², with
///     any file EXPOSURE already divided out by the reader (see `kMetaExposure`).
///  2. Foveal image (the paper's one-degree adaptation samples; pcond.c getfovimg): the
///     picture box-filtered to about one sample per degree of the field of view: the extent
///     of the image plane (Radiance's sqrt(hn2)) over the 1° FOVDIA, i.e. 2 tan(fov/2) / 1°
///     for perspective views (-vtv), 2 sin(fov/2) / 1° for hemispherical fisheyes (-vth),
///     fov / 1° across and 2 tan(fov/2) / 1° down for cylindrical panoramas (-vtc), fov / 1°
///     for angular fisheyes (-vta) and for `fov_degrees` of 180° or more. The field of view comes
///     from `fov_degrees`, else the image's VIEW metadata (`-vh`, `-vv`, `-vt?`), else pcond's
///     default (a 40° perspective view across the longer side).
///  3. Histogram of brightness B = ln L (100 bins, pcond HISTRES) over the foveal samples plus
///     16 stratified point samples per foveal sample (pcond; they catch small bright sources),
///     the point set weighted to equal the foveal set. Bounds: ln(1.01 max L) down to ln(min L),
///     widened by one empty bin whose count is half the lowest bin (pcond), within
///     [1e-7, 1e5] cd/m² (pcond LMIN, LMAX).
///  4. Mapping by the cumulative distribution P (pcond3.c BLw/cf):
///     ln Ld = ln Ld_min + (ln Ld_max - ln Ld_min) P(ln Lw), P interpolated linearly in bins.
///  5. Linear ceiling (pcond3.c mkbrmap/clampf): contrast may not be exaggerated beyond a
///     linear mapping, d ln Ld / d ln Lw <= 1, i.e. no bin count above
///     T Δb / (ln Ld_max - ln Ld_min), T the current total and Δb the bin width. Bins are
///     trimmed to the ceiling and the ceiling recomputed until one pass trims at most 2.5%
///     (pcond CVRATIO) of the total. Deviation: pcond compares the trimmings with 2.5% of the
///     ORIGINAL total, we with 2.5% of the current one; that never stops earlier (checked
///     against a transcription of pcond's loop in the tests) and bounds the final slope by
///     1 / (1 - 2.5%), where pcond's rule let it reach 1.034 on grace.hdr. If the trimmed total
///     falls below 2.5% of the original, or the scene's range already fits the display
///     (bw_max - bw_min <= ln(Ld_max/Ld_min), pcond.c check2do), the operator falls back to a
///     linear mapping Ld = s Lw with s = sqrt(Ld_min Ld_max) / Lwa (Lwa the log-average
///     brightness of the histogram samples, pcond bwavg; with `contrast`,
///     s = ΔLt(sqrt(Ld_min Ld_max)) / ΔLt(Lwa), Ward 1994, pcond.c mapimage). Deviation:
///     without `contrast` s is clamped so that the sampled range lands inside [Ld_min, Ld_max]
///     when it fits (pcond may push it past white); with `contrast` it is only clamped at the
///     top; and the display model of step 7 applies to it too (pcond's linear mode writes
///     v = Ld / Ld_max).
///  6. Human visibility, each part separately:
///     contrast (pcond -s; pcond3.c clampf with htcontrs): the ceiling becomes
///       T Δb ΔLt(Ld) Lw / (ΔLt(Lw) Ld (ln Ld_max - ln Ld_min)),
///       with ΔLt the threshold-versus-intensity function of Ferwerda et al. 1996
///       (`threshold_vs_intensity`).
///     glare (pcond -v; pcond4.c compveil/addveil): veiling luminance at each foveal sample,
///       the average of all other samples weighted by 1/θ² (Holladay's falloff; pcond uses
///       0.5 / (1 - cos θ), the same for small θ), times 8%; the picture becomes
///       0.92 L + veil (pcond VADAPT = 0.08: the veil's share of adaptation), the veil
///       bilinearly interpolated to full resolution. pcond normalises by the sum of the
///       weights instead of using an absolute glare constant, and so do we. Skipped (reported)
///       when the scene's range is under e^4.5 (pcond.c check2do). See `tonemap_ward` for how it
///       avoids the O(n²) sum and how close it stays to pcond's.
///     color_loss (pcond -c; pcond3.c scotscan): below 5.62 cd/m² colour fades linearly in L to
///       the scotopic grey 0.062 R + 0.608 G + 0.330 B, reached at 5.62e-3 cd/m² (pcond's
///       TopMesopic, BotMesopic and scotopic weights). Skipped (reported) when the darkest 5%
///       are photopic (pcond.c check2do).
///     acuity (pcond -a; pcond4.c initacuity/acusample): each pixel is resampled from a
///       box-filtered MIP pyramid at the level whose sample spacing matches 1 / acuity(La)
///       (Shaler 1937 data, cycles per degree, La the local foveal luminance), blending the two
///       bracketing levels linearly in the spacing. Acuity is held constant outside Shaler's
///       data, as pcond4.c hacuity does. Skipped (reported) when even the darkest 5% resolve
///       finer than a pixel (pcond.c check2do).
///  7. Display model: a display value v in [0, 1] emits Ld_min + (Ld_max - Ld_min) v cd/m²
///     (pcond3.c mapscan), so v = (Ld - Ld_min) / (Ld_max - Ld_min); RGB is scaled by v / Y
///     (hue kept), out-of-gamut pixels are desaturated towards their grey, then encoded.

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

struct WardParams {
    double ld_min = 1.0;    ///< darkest usable display luminance, cd/m², > 0
    double ld_max = 100.0;  ///< display white, cd/m², > ld_min
    /// Horizontal field of view in degrees, (0, 360]. Unset: the image's VIEW, else 40° on
    /// the longer side.
    std::optional<double> fov_degrees;
    /// cd/m² per unit of pixel luminance, > 0. Unset: 179 (radiance in W/sr/m²).
    std::optional<double> scale;
    HumanVisibility human;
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
    double bw_min = 0.0;      ///< ln cd/m², lower edge of the histogram
    double bw_max = 0.0;      ///< ln cd/m², upper edge
    std::vector<double> cdf;  ///< cumulative distribution at the bin edges (bins + 1 values)
    bool black = false;       ///< nothing visible: every pixel maps to v = 0

    /// Display luminance (cd/m², within [ld_min, ld_max]) for world luminance `lw` (cd/m²).
    double display_luminance(double lw) const;
    /// Linear display value v = (Ld - ld_min) / (ld_max - ld_min) in [0, 1].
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
    HumanVisibility applied;         ///< the human options that were actually applied
    std::vector<std::string> notes;  ///< why requested options were skipped
    WardCurve curve;
    std::vector<CurvePoint> curve_points;  ///< the mapping at the bin centres (pcond -x)
    size_t clipped_pixels = 0;             ///< pixels desaturated to fit the gamut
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
/// Glare without the O(n²) blow-up: the veil at sample i is k Σ_j w_ij L_j / Σ_j w_ij with
/// w_ij = 1/θ_ij². With the foveal grid at about 1° per sample, θ_ij is approximated by the
/// grid distance between i and j in degrees (exact at the view centre for perspective views,
/// within cos²(fov/2) at the edges), which makes both sums 2-D convolutions with the kernel
/// 1/(dx² + dy²) (zero at the origin). They are computed by FFT (OpenCV's DFT-based filter2D)
/// in O(n log n); a 360° x 180° panorama's 64,800 samples take milliseconds instead of 4·10⁹
/// pair terms. The approximation grows with the field of view (the grid distance departs
/// from the true angle away from the centre); how far the veil is from pcond's exact sum
/// (true angles, 0.5 / (1 - cos θ), pairs 90° or more apart left out) over 40° and 60° views
/// and next to a source is measured by tests/tonemap/ward_test.cpp, and the speed against
/// `pcond -h` by bench/bench_tonemap.cpp and a process-to-process run: docs/measurements.md
/// #15.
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

/// Visual acuity (cycles per degree) at adaptation luminance `la` (cd/m²): linear
/// interpolation in log10 La of Shaler's 1937 data (the 20 points of pcond4.c hacuity),
/// constant outside the data as there.
double visual_acuity(double la);

}  // namespace hdr::tonemap
