// SPDX-License-Identifier: MIT
#pragma once

/// Choosing the pixels whose code values feed camera response recovery.
///
/// Use this for: picking a few hundred to a few thousand pixels of a registered bracketed stack
/// for `recover_response_debevec` (which calls it for you), or to inspect which pixels it used.
/// Not for: alignment (frames must already be registered) or masking moving objects (use the
/// robust loss of the solver for those).
///
/// Debevec & Malik 1997 (section 2.1) only ask that the samples have "a reasonably even
/// distribution of pixel values between Zmin and Zmax" and sit in regions of low intensity
/// variance, chosen by hand. We do this automatically:
///   1. A pixel is a candidate unless, in every frame, at least one of its channels is clipped
///      (code 0 or 2^bits − 1): such a pixel constrains nothing (this also drops constant
///      padding such as the pure-blue border of the Memorial stack, R = 0 in every frame).
///   2. Candidates are binned by their "brightness rank", the sum over frames of their mean
///      code value, which increases with scene radiance; taking the same number of samples
///      per bin makes the samples cover the whole code range in every frame rather than
///      following the image histogram (which is dominated by a few tones). Quota a bin cannot
///      fill passes to the others.
///   3. Within a bin, pixels whose 3×3 neighbourhood in the reference frame (the middle
///      exposure) spans more than `max_local_range` of the code range in any channel, or that
///      are among the `reject_fraction` roughest of their bin, are avoided: there a sub-pixel
///      misalignment or blur between frames changes the code value a lot and the equations
///      become inconsistent. They are used (smoothest first) only when a bin's smooth pixels
///      cannot fill its quota, so that small bright features still get samples.
///   4. The smooth pixels of a bin are drawn round-robin over the cells of a coarse spatial
///      grid, in a seeded random order, so that they spread over the image.
/// For speed, candidates are examined on a regular lattice (seeded offset) with about 16 pixels
/// per requested sample (every pixel of small images), so the cost is O(count × frames), not
/// O(pixels). Deterministic given the seed.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"

namespace hdr::response {

struct SampleSelectionParams {
    /// Number of pixels to select (>= 1). Fewer are returned only when the stack has fewer
    /// usable pixels. 1000: see DebevecParams::samples (docs/measurements.md #15).
    int count = 1000;
    /// A pixel is "rough" (step 3) if its 3×3 neighbourhood range (max − min) in the reference
    /// frame exceeds this fraction of the code range, in (0, 1] ...
    double max_local_range = 0.25;
    /// ... or if it is among this fraction of its brightness bin with the largest local range,
    /// in [0, 1). Rough pixels only fill quotas that smooth ones cannot.
    double reject_fraction = 0.25;
    /// Number of brightness-rank bins (>= 1).
    int brightness_bins = 64;
    /// Spatial grid is `grid` × `grid` cells (>= 1).
    int grid = 16;
    uint64_t seed = 1;

    Result<void> validate() const;
};

/// A selected pixel position.
struct SamplePixel {
    int x = 0;
    int y = 0;
    bool operator==(const SamplePixel&) const = default;
};

struct SampleSelectionReport {
    size_t candidates = 0;         ///< lattice pixels not clipped in all frames
    size_t rejected_gradient = 0;  ///< candidates of sampled bins classed rough (step 3)
    size_t rough_used = 0;         ///< rough pixels used to fill a bin's quota
    int reference_frame = 0;       ///< index of the frame used for the local-range test
    std::string to_string() const;
};

/// Selects sample pixels. `exposure_values` (same length as `frames`) only picks the
/// reference frame (the median exposure). Preconditions (HDR_CHECK): frames non-empty, all of
/// one size/channel count/bit depth, exposure_values the same length; params valid.
/// Returns fewer than `params.count` pixels (possibly none) if the stack has fewer candidates.
std::vector<SamplePixel> select_samples(std::span<const CodeImage> frames,
                                        std::span<const double> exposure_values,
                                        const SampleSelectionParams& params,
                                        SampleSelectionReport* report = nullptr);

/// The same for frames held elsewhere (CodeView, e.g. 8-bit codes stored as bytes): the same
/// pixels as for CodeImages of the same codes.
std::vector<SamplePixel> select_samples(std::span<const CodeView> frames,
                                        std::span<const double> exposure_values,
                                        const SampleSelectionParams& params,
                                        SampleSelectionReport* report = nullptr);

}  // namespace hdr::response
