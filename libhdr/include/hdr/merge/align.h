// SPDX-License-Identifier: MIT
#pragma once

/// Translation alignment of a hand-held exposure stack with median threshold bitmaps
/// (Ward 2003, "Fast, Robust Image Registration for Compositing High Dynamic Range Photographs
/// from Hand-Held Exposures", JGT 8(2)).
///
/// Use this for: integer-pixel shifts between frames before merging (feed the result to
/// MergeParams::shifts). Not for: rotation, parallax or moving objects (ghosts).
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

#include <span>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/merge/merge.h"

namespace hdr::merge {

struct AlignParams {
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
    Shift shift;            ///< translation to apply to the frame (see Shift)
    bool trusted = true;    ///< false: the shift was inherited from the neighbour
    int aligned_to = -1;    ///< the neighbour frame it was compared with (-1: the reference)
    double percentile = 0;  ///< threshold percentile used for the pair, in (0, 1)
    double bit_error = 0;   ///< differing informative bits at the best shift / informative bits
    std::string note;       ///< why it is not trusted, empty otherwise
};

/// How the alignment went, frame by frame.
struct AlignReport {
    int reference = 0;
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

}  // namespace hdr::merge
