// SPDX-License-Identifier: MIT
#pragma once

// Private pieces of the Ward histogram operator, exposed for white-box tests.

#include <array>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hdr/core/cie.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/tonemap/ward_histogram.h"

namespace hdr::tonemap::detail {

/// Runs `f` (returning a Result) and turns what OpenCV (resize, filter2D) or an allocation
/// may throw into an Error, so that no exception leaves the library (STYLE.md §4).
template <typename F>
auto guard_exceptions(F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "tone mapping", std::string("OpenCV: ") + e.what());
    } catch (const std::bad_alloc&) {
        return make_error(ErrorCode::kInternal, "tone mapping", "out of memory");
    }
}

inline constexpr double kLumMin = 1e-7;     // cd/m², lowest visible world luminance (pcond)
inline constexpr double kLumMax = 1e7;      // cd/m², highest (pcond.h LMAX)
inline constexpr int kHistogramBins = 100;  // pcond HISTRES
inline constexpr double kCeilingTolerance = 0.025;  // pcond CVRATIO: 2.5% of the total
inline constexpr double kVeilFraction = 0.08;       // pcond VADAPT: share of adaptation from veil
inline constexpr double kBotMesopic = 5.62e-3;      // cd/m², top of the scotopic range (pcond)
inline constexpr double kTopMesopic = 5.62;         // cd/m², bottom of the photopic range (pcond)
inline constexpr double kVeilMinRange = 4.5;  // ln units; below, glare is insignificant (pcond)

/// The luminance of an RGB pixel: the Y row of its RGB -> XYZ matrix.
struct LumaWeights {
    float r = 0.2126f;  ///< Rec.709 / sRGB (libhdr's pixel convention, STYLE.md §3)
    float g = 0.7152f;
    float b = 0.0722f;

    float operator()(const float* rgb) const { return r * rgb[0] + g * rgb[1] + b * rgb[2]; }
};

/// Radiance's standard primaries (0.640, 0.330), (0.290, 0.600), (0.150, 0.060) with an
/// equal-energy white (color.h CIE_rf, CIE_gf, CIE_bf): what pcond2.c rgblum uses for a
/// picture without a PRIMARIES line.
inline constexpr LumaWeights kRadianceLuma{0.265074126f, 0.670114631f, 0.064811243f};

/// The display of `params` with the light of v = 0 and v = 1 set from the operator's display
/// model (ld_min and ld_max; black 0 for pcond's linear mode), for PQ and HLG.
DisplayParams ward_display(const WardParams& params, const WardCurve& curve);

/// Field of view and the foveal grid derived from it.
struct ViewGeometry {
    bool perspective = true;  ///< tangent-plane projection (else equal-angle)
    /// Radiance view type ('v', 'c', 'h', 'a'; 'a' also for a `fov_degrees` of 180° or more):
    /// sets the foveal sample counts as pcond does (2 tan(a/2), an angle for 'c' across and
    /// 'a', 2 sin(a/2) for 'h', in units of 1°).
    char type = 'v';
    double fov_h = 40.0;  ///< degrees
    double fov_v = 40.0;
    std::string source;
    int fvx = 2;  ///< foveal samples across / down (about 1 per degree)
    int fvy = 2;
};

/// The view of a `width` x `height` picture: `fov_degrees` if set (perspective below 180°,
/// equal-angle above), else the Radiance view string `*view` ("-vtv -vh 45 -vv 30 ...", other
/// options ignored), else pcond's default. A view without usable angles (parallel, or angles
/// of 5° or less) falls back to the default as in pcond. Errors: kInvalidData for a view
/// string (the image's metadata) whose -vh/-vv values do not parse.
Result<ViewGeometry> view_geometry(int width,
                                   int height,
                                   const std::string* view,
                                   const std::optional<double>& fov_degrees);

/// Foveal grids of at most this many samples get the exact O(n²) veil; larger ones (wide
/// panoramas) the FFT approximation.
inline constexpr size_t kExactVeilSamples = 4096;

/// Extent of one image axis in radians of the view plane (Radiance's setview: the length of
/// hvec or vvec, whose square is hn2 or vn2) for a view of type `type` ('v', 'c', 'h', 'a')
/// spanning `angle_deg` along that axis; `horizontal` matters for 'c'.
double axis_extent(char type, bool horizontal, double angle_deg);

/// Unit view direction at the centre of each foveal sample of `g`, row-major (row 0 at the
/// top), as Radiance's viewray (src/common/image.c) for the view type; the zero vector for
/// samples outside the view (the corners of a fisheye).
std::vector<std::array<double, 3>> foveal_directions(const ViewGeometry& g);

/// 1/θ² for the angle θ = acos(cos_theta) in (0, π/2], from a table (relative error < 1e-6).
double inverse_angle_squared(double cos_theta);

/// The paper's veil at each foveal sample i: kVeilFraction · Σ_j w_ij L_j / Σ_j w_ij over
/// the other samples j less than 90° away, w_ij = cos θ_ij / θ_ij² (`small_angle`: pcond4.c
/// compveil's cos θ_ij · 0.5 / (1 - cos θ_ij)), θ_ij the angle between the view directions.
/// O(n²) in the n foveal samples.
cv::Mat compute_veil_exact(const cv::Mat& foveal, const ViewGeometry& g, bool small_angle);

/// The FFT approximation for large grids: the angle between samples i and j taken as
/// θ = sqrt((Δx sx)² + (Δy sy)²) from their grid offsets and the sample spacings sx, sy
/// (radians of the view plane per sample at the view centre), so that the weight
/// cos θ / θ² (0 from 90°) is one convolution kernel; O(n log n).
cv::Mat compute_veil_fft(const cv::Mat& foveal, double sx, double sy);

/// The kernel of compute_veil_fft at grid offset (dx, dy).
double veil_kernel(double dx, double dy, double sx, double sy);

/// compute_veil_exact when the grid has at most kExactVeilSamples samples (`*exact` true),
/// else compute_veil_fft.
cv::Mat compute_veil(const cv::Mat& foveal, const ViewGeometry& g, bool small_angle, bool* exact);

/// Brightness histogram and limits as in step 3 of ward_histogram.h.
struct BrightnessHistogram {
    double bw_min = 0.0;
    double bw_max = 0.0;
    std::vector<double> bins;
    double total = 0.0;
    double bw_avg = 0.0;  ///< weighted mean of ln L over the samples
    double lw_min = 0.0;  ///< sampled extremes, cd/m²
    double lw_max = 0.0;
    bool empty = true;  ///< no sample above kLumMin
};

/// Builds the histogram from foveal luminances (weight 1) and point luminances (total weight
/// equal to the foveal set), all in cd/m².
BrightnessHistogram build_histogram(const std::vector<float>& foveal,
                                    const std::vector<float>& points);

/// Trims `hist` to the linear (or, with `contrast`, the tvi) ceiling (pcond3.c mkbrmap; see
/// step 5 of ward_histogram.h for where the paper and pcond differ, which `compat` selects).
/// Returns false if
/// the trimmed total falls below the tolerance (no compression needed / possible).
/// On success `curve.cdf` holds the mapping and `*adjusted` the trimmed bins.
bool apply_ceiling(const BrightnessHistogram& hist,
                   bool contrast,
                   const WardCompat& compat,
                   WardCurve* curve,
                   std::vector<double>* adjusted,
                   int* iterations);

}  // namespace hdr::tonemap::detail
