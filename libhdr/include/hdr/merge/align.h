// SPDX-License-Identifier: MIT
#pragma once

/// Translation alignment of a hand-held exposure stack with median threshold bitmaps
/// (Ward 2003, "Fast, Robust Image Registration for Compositing High Dynamic Range Photographs
/// from Hand-Held Exposures", JGT 8(2)).
///
/// Use this for: integer-pixel shifts between frames before merging (feed the result to
/// MergeParams::shifts), or similarity/homography warps (align_frames, then warp_frames). Not
/// for: parallax or moving objects (ghosts: hdr/merge/deghost.h).
///
/// Method (Ward 2003, sections 2-3): each frame is reduced to grey, a pyramid of
/// `max_bits` levels is built by halving, and at each level, from the coarsest, the nine
/// shifts around twice the previous estimate are scored by the number of differing threshold
/// bits, ignoring pixels within `exclude_range` codes of the threshold (the exclusion bitmap).
/// The search range is ±(2^max_bits − 1) pixels.
///
/// Two deviations from the paper, both for frames that are nearly black or nearly white
/// (where a median threshold is pure noise and OpenCV's AlignMTB returns shifts of 20-60 px):
///  - The threshold is a common percentile per frame pair rather than the median: the pixel
///    order is preserved by any monotone response, so the p-th percentile bitmap marks the
///    same pixels in both frames for any p; p is chosen so that both thresholds stay as far as
///    possible from the clipped ends. p = 0.5 is Ward's median threshold bitmap.
///  - Frames are aligned to their neighbour in exposure order, walking outwards from the
///    reference, since adjacent exposures share the most well-exposed pixels. A pair whose
///    best threshold lies within `min_margin` codes of an end, whose informative pixels are
///    fewer than `min_informative_fraction`, or whose shift reaches the search limit is not
///    trusted: that frame inherits its neighbour's shift and is flagged.
/// Written here rather than calling cv::AlignMTB because those guards need the per-pair
/// thresholds and bitmaps, which AlignMTB does not expose; OpenCV does the pixel work.
///
/// Beyond translation (align_frames with AlignModel::kSimilarity or kHomography), for
/// hand-held frames that also rotate: the translation above starts, then OpenCV's ECC
/// (cv::findTransformECC; Evangelidis & Psarakis 2008, "Parametric image alignment using
/// enhanced correlation coefficient maximization", IEEE TPAMI 30(10), eq. 3) refines a warp per
/// neighbouring pair, coarse to fine over an image pyramid, on exposure-invariant images: each
/// frame's grey replaced by its own rank (the fraction of the frame's pixels at or below it),
/// which any monotone response and exposure leave unchanged (the continuous form of Ward's
/// percentile bitmaps), with clipped and black pixels masked out. ECC has no similarity model,
/// so kSimilarity fits the affine model and projects its 2×2 part onto the nearest rotation and
/// uniform scale (least squares) at the finest level. Warps are chained outwards from the
/// reference. A frame whose ECC fails to converge, ends below `min_correlation`, or moves a
/// corner by more than `max_motion` of the diagonal is dropped (FrameAlignment::dropped, with a
/// note), never merged blurred, unless its bitmaps agree with its neighbour's after their
/// translation (max_bit_error_for_translation): then it keeps that translation, with a note.
/// A frame too dark or clipped to measure inherits its neighbour's warp (trusted = false), as
/// in translation. The full model is kept only if it beats a sub-pixel translation by
/// `min_gain` in correlation. warp_frames resamples the kept frames. Accuracy
/// (tests/merge/align_test.cpp): on synthetic stacks warped by known homographies, corner RMS error
/// below 0.3 px.

#include <array>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/merge/merge.h"

namespace hdr::merge {

/// The motion model of align_frames.
enum class AlignModel {
    kTranslation,  ///< integer shifts from median threshold bitmaps (the fast default)
    kSimilarity,   ///< rotation, uniform scale and translation (ECC affine, projected)
    kHomography,   ///< a full projective warp per frame (ECC homography)
};

/// "translation", "similarity", "homography"; an unknown name is an error listing them.
Result<AlignModel> parse_align_model(const std::string& name);
const char* to_string(AlignModel m);

/// A 3×3 projective matrix, row-major, that maps reference pixel coordinates (x, y, 1) to the
/// frame's (after division by the third component): aligned(p) = frame(W p). The translation
/// of a Shift (dx, dy) is {1, 0, −dx, 0, 1, −dy, 0, 0, 1}. Pixel centres are at integers.
using Warp = std::array<double, 9>;
constexpr Warp kIdentityWarp = {1, 0, 0, 0, 1, 0, 0, 0, 1};

struct AlignParams {
    /// align_frames' motion model (align_translation ignores it).
    AlignModel model = AlignModel::kTranslation;
    /// ECC runs on a pyramid whose finest level is the frame downscaled so that its longer
    /// side is at most this (the warp is then scaled to full size). 64..16384. Larger sizes
    /// cost far more CPU for no better corner error (docs/measurements.md #17).
    int ecc_max_size = 1024;
    /// ECC iterations per pyramid level. 1..1000.
    int ecc_iterations = 300;
    /// A pair whose final ECC correlation coefficient is below this is dropped. (0, 1).
    double min_correlation = 0.8;
    /// The similarity or homography must raise the ECC correlation by at least this much over
    /// the best (sub-pixel) translation, or the translation is kept. [0, 1).
    double min_gain = 0.002;
    /// A pair that ECC cannot align (no convergence, or a correlation below min_correlation)
    /// keeps its bitmaps' translation, with a note, instead of being dropped, when the bitmaps
    /// trust it and disagree on at most this fraction of their informative bits after the
    /// shift: the darkest frames of real stacks (black but for a few windows, where mid-ranks
    /// are mostly noise) differ in far fewer bits than a frame of another scene or a rotated
    /// one, and the default lies between the two. [0, 1).
    double max_bit_error_for_translation = 0.02;
    /// A warp that moves a corner of the frame by more than this fraction of the diagonal
    /// (beyond the translation search) is dropped as implausible. (0, 1].
    double max_motion = 0.1;
    /// Pyramid levels; shifts up to ±(2^max_bits − 1) pixels. 1..10.
    int max_bits = 6;
    /// Half-width of the exclusion band around the threshold, in 8-bit grey codes. 0..32.
    int exclude_range = 4;
    /// A pair's threshold must be at least this many 8-bit codes from 0 and 255. 1..127.
    int min_margin = 8;
    /// Fraction of pixels that must lie outside the exclusion band in both frames. [0, 1).
    double min_informative_fraction = 0.005;
    /// Reference frame index, or -1 to pick the frame whose median grey is closest to 128.
    int reference = -1;

    Result<void> validate() const;
};

/// The alignment of one frame.
struct FrameAlignment {
    Shift shift;                ///< translation to apply to the frame (see Shift)
    Warp warp = kIdentityWarp;  ///< the full warp (translation models: the shift's)
    bool trusted = true;        ///< false: the shift (warp) was inherited from the neighbour
    /// false: the frame is too dark, clipped or featureless to measure (why it inherits). A
    /// frame that was measurable but not trusted hit the translation search limit.
    bool measurable = true;
    /// true: the frame could not be aligned and must not be merged (note says why).
    bool dropped = false;
    double correlation = 0;  ///< ECC correlation coefficient of the pair (warp models)
    int aligned_to = -1;     ///< the neighbour frame it was compared with (-1: the reference)
    double percentile = 0;   ///< threshold percentile used for the pair, in (0, 1)
    double bit_error = 0;    ///< differing informative bits at the best shift / informative bits
    double bit_error_unshifted = 0;  ///< the same with no shift between the pair
    std::string note;                ///< why it is not trusted, empty otherwise
};

/// How the alignment went, frame by frame.
struct AlignReport {
    int reference = 0;
    AlignModel model = AlignModel::kTranslation;
    std::vector<FrameAlignment> frames;  ///< one per input frame, in input order

    std::string to_string() const;
};

struct AlignResult {
    /// One shift per input frame, in input order, ready for MergeParams::shifts (the same
    /// shifts as report.frames[k].shift).
    std::vector<Shift> shifts;
    AlignReport report;
};

/// Aligns `frames` (same size and channels, 8 or 16 bit; 16-bit codes are reduced to 8 bits
/// for the bitmaps) taken with `exposures` (used only to order the frames).
/// Errors: kInvalidArgument for bad params or a count of exposure values that differs from
/// the frames'; kInvalidData (naming the frame index) for fewer than two frames, frames that
/// differ from frame 0 in size, channels or depth, and exposure values that are not positive
/// and finite. An untrusted pair is not an error (see FrameAlignment::trusted).
/// Deterministic; multithreaded over frames.
Result<AlignResult> align_translation(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const AlignParams& params = {});

/// Aligns `frames` with params.model: kTranslation is align_translation (warps filled in from
/// the shifts); kSimilarity and kHomography refine it with ECC (see the file comment), and
/// fill in FrameAlignment::warp, correlation and dropped. `shifts` are the rounded
/// translations of the warps. Same errors as align_translation, plus kInternal for an OpenCV
/// failure other than non-convergence (which drops the frame). Deterministic.
Result<AlignResult> align_frames(std::span<const CodeImage> frames,
                                 std::span<const double> exposures,
                                 const AlignParams& params = {});

/// The frames of an alignment resampled onto the reference's pixel grid.
struct WarpedFrames {
    std::vector<CodeImage> frames;  ///< the kept frames, warped (bilinear), in input order
    /// Per kept frame, 1 channel: 1 where the warped frame has data, 0 outside it, for
    /// MergeParams::frame_weights.
    std::vector<Image> coverage;
    std::vector<int> kept;  ///< the input index of each kept frame
};

/// Resamples every frame that `report` does not drop with its warp (aligned(p) = frame(W p),
/// bilinear, codes rounded); the reference and identity warps are copied. Preconditions
/// (HDR_CHECK): one FrameAlignment per frame, frames of one size. Errors: kInternal for an
/// OpenCV failure. Multithreaded over frames.
Result<WarpedFrames> warp_frames(std::span<const CodeImage> frames, const AlignReport& report);

/// The largest rectangle (x0, y0, width, height) inside which every coverage map is 1 (a
/// greedy shrink from the full frame), for response recovery on warped frames. Empty maps give
/// the full frame of size `width`×`height`.
std::array<int, 4> common_coverage(std::span<const Image> coverage, int width, int height);

}  // namespace hdr::merge
