// SPDX-License-Identifier: MIT
#pragma once

/// HDR light probes: direction <-> image mappings (Debevec angular maps and latitude–longitude
/// maps), radiance lookup, luminance importance sampling, and filtered conversion between the
/// two mappings.
///
/// Use this for: lighting a render with an environment (`LightProbe`), or resampling a probe
/// from one mapping to the other (`convert_probe`). Not for: reading files
/// (hdr/pipeline/light_probe.h's read_light_probe reads one; here, pass the decoded `Image`).
///
/// World frame (Debevec's light-probe convention): +Y is up, the viewer looks along −Z, +X is
/// to the right. Image coordinates (s, t) are in [0, 1]², s to the right, t DOWN from the top
/// row (row index = t · height), as every reader in libhdr stores rows top first.
/// - Angular map (Debevec, "Light probe image gallery"): with ρ = arccos(−D_z) /
///   (2π √(D_x² + D_y²)), (u, v) = (½ + ρ D_x, ½ + ρ D_y) and (s, t) = (u, 1 − v): the image
///   centre is −Z (forward), the top of the image is +Y (up), the rim of the disc is +Z.
///   Tested against grace_probe.hdr, whose dome and lamps are at the top of the image.
/// - Lat-long (equirectangular) map: t = θ / π with θ the angle from +Y (top row = zenith);
///   s = ½ + φ / (2π) with φ = atan2(D_x, −D_z) (image centre −Z, +X right of centre).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"

namespace hdr::render {

enum class ProbeMapping { kAngular, kLatLong };

const char* to_string(ProbeMapping m);

/// The mapping implied by an image's shape: square -> angular, width = 2 height -> lat-long.
/// Error kUnsupported naming `name` otherwise (or if it has fewer than 3 channels, or is
/// smaller than 2×1 pixels).
Result<ProbeMapping> probe_mapping_from_shape(const Image& image, const std::string& name);

/// (s, t) image coordinates of unit direction `d` for a mapping (see the header comment).
Eigen::Vector2f direction_to_image(ProbeMapping m, const Eigen::Vector3f& d);
/// Unit direction of image coordinates (s, t); for an angular map points outside the unit
/// disc return false.
bool image_to_direction(ProbeMapping m, const Eigen::Vector2f& st, Eigen::Vector3f* d);
/// Solid angle per unit image area dω / (ds dt) at (s, t): angular map 4π sin(πr)/r with r
/// the normalised disc radius (4π² at the centre, 0 outside the disc); lat-long 2π² sin θ.
float solid_angle_density(ProbeMapping m, const Eigen::Vector2f& st);

/// A light probe: an RGB radiance image plus a mapping, with importance sampling by luminance
/// × pixel solid angle. Lookups are nearest-pixel (the sampled density is then exactly
/// proportional to the looked-up luminance). Immutable after construction; thread-safe.
class LightProbe {
public:
    /// Takes an RGB(A) image (only R, G, B used). Errors naming `name`: kUnsupported for a
    /// shape that does not fit `mapping` (angular: square; lat-long: 2:1), kCorruptData for
    /// non-finite or negative pixels.
    static Result<LightProbe> create(const Image& image,
                                     ProbeMapping mapping,
                                     const std::string& name);
    /// The same with the mapping told from the image's shape (probe_mapping_from_shape).
    /// Errors naming `name`: probe_mapping_from_shape's, or create's.
    static Result<LightProbe> create(const Image& image, const std::string& name);
    /// A uniform environment of RGB radiance `rgb` (a small lat-long map).
    static LightProbe constant(const std::array<float, 3>& rgb);

    /// Radiance (linear RGB) arriving from direction `d` (unit; the direction light travels
    /// is −d).
    std::array<float, 3> eval(const Eigen::Vector3f& d) const;

    struct Sample {
        Eigen::Vector3f direction;  ///< unit, towards the environment
        float pdf = 0.0f;           ///< per steradian
        std::array<float, 3> radiance{};
    };

    /// Draws a direction with density ∝ luminance × solid angle, u in [0, 1)².
    Sample sample(float u1, float u2) const;
    /// Density (1/sr) of `sample` at unit direction `d`; integrates to 1 over the sphere.
    float pdf(const Eigen::Vector3f& d) const;

    /// Solid-angle-weighted mean radiance (1/4π) ∫ L dω, summed over pixels exactly.
    std::array<double, 3> mean_radiance() const;

    ProbeMapping mapping() const { return mapping_; }

    const Image& image() const { return image_; }

private:
    int pixel_index(const Eigen::Vector3f& d) const;

    Image image_;  // RGB
    ProbeMapping mapping_ = ProbeMapping::kLatLong;
    std::vector<float> pixel_pdf_;         // P(pixel) (0 where not sampleable)
    std::vector<double> marginal_cdf_;     // over rows, size h + 1
    std::vector<double> conditional_cdf_;  // per row, size h * (w + 1)
};

/// The output width of convert_probe that keeps the source's resolution: twice the source's
/// height for a lat-long output, the source's height for an angular one (`source_height` is
/// the probe image's height in pixels).
int default_probe_width(int source_height, ProbeMapping to);

/// Re-projection beyond this factor over default_probe_width adds no detail, only memory and
/// time (a 40000-wide lat-long probe is 9.6 GB of float RGB): convert_probe refuses it.
inline constexpr int kMaxProbeUpsampling = 4;

/// Bytes of the float RGB image convert_probe returns for mapping `to` and width `width`.
uint64_t probe_conversion_bytes(ProbeMapping to, int width);

/// Resamples `probe` (RGB, mapping `from`) into mapping `to` with output width `width`
/// (angular: width × width; lat-long: width × width/2, width even). Each output pixel is
/// the average of an n × n grid of jittered-free sub-pixel samples, each a bilinear lookup in
/// the source, with n chosen so that sub-samples are no further apart than source pixels
/// (box-filtered supersampling ≈ area averaging). Angular-map pixels outside the disc are 0.
/// `progress` (optional) gets the fraction of output rows done.
/// Errors: kUnsupported when the source shape does not fit `from`; kInvalidArgument when
/// width < 2 (or odd for lat-long), or above kMaxProbeUpsampling × default_probe_width (the
/// message gives the output's size and memory), or when the output cannot be allocated.
Result<Image> convert_probe(const Image& probe,
                            ProbeMapping from,
                            ProbeMapping to,
                            int width,
                            const ProgressFn& progress = {});

}  // namespace hdr::render
