// SPDX-License-Identifier: MIT
#pragma once

/// Merging a bracketed exposure stack into one scene radiance map.
///
/// Use this for: turning N frames of integer code values (8- or 16-bit, same size and
/// channel count), their exposure values and a camera response (recovered, loaded or linear)
/// into a float radiance map, optionally with a per-pixel confidence map. Not for: recovering
/// the response (hdr/response/debevec.h), aligning frames (hdr/merge/align.h, whose shifts
/// this takes), or reading files (hdr/io).
///
/// The estimator, per channel c and pixel p, over frames k with code value Z_k and exposure
/// Δt_k (Debevec & Malik 1997, "Recovering High Dynamic Range Radiance Maps from
/// Photographs", SIGGRAPH 97, eq. (6)):
///
///   arithmetic (default):  L = Σ_k w_k · f⁻¹(Z_k) / Δt_k  /  Σ_k w_k
///   log-domain:         ln L = Σ_k w_k · (g(Z_k) − ln Δt_k) / Σ_k w_k
///
/// with w_k = w(Z_k) · Δt_k / max_j Δt_j by default (MergeParams::weight_by_exposure), or
/// w_k = w(Z_k) as in the paper.
/// with g = ln f⁻¹ from the ResponseCurve. Eq. (6) as printed is the log-domain form (which
/// OpenCV's MergeDebevec implements); the arithmetic form weights the linear estimates and is
/// less biased by noise in dark codes, so it is the default.
///
/// Pixels that no frame sees well (Σ_k w = 0: every frame clipped at the top, or cut off by
/// saturation_cutoff, or black at the bottom for that channel) are never left empty: if the
/// shortest exposure is in the upper half of the codes (clipped) they
/// take its value f⁻¹(Z)/Δt (a lower bound on the true radiance), otherwise the longest
/// exposure's (an upper bound); MergeReport counts them.
///
/// Implementation: one pass over the frames, row tiles processed in parallel with oneTBB,
/// per-frame lookup tables of w(z) and w(z)·f⁻¹(z)/Δt (or w(z)·(g(z) − ln Δt)) so the inner
/// loop is two table reads and two adds per sample. Memory: the output (and confidence map if
/// asked), plus per-thread row accumulators; frames are read in place.

#include <cstddef>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"
#include "hdr/response/response_curve.h"
#include "hdr/response/weighting.h"

namespace hdr::merge {

/// How the per-frame radiance estimates are averaged.
enum class MergeMean {
    kArithmetic,  ///< L = Σ w f⁻¹(Z)/Δt / Σ w (default)
    kLog,         ///< ln L = Σ w (g(Z) − ln Δt) / Σ w (OpenCV MergeDebevec style)
};

/// "arithmetic", "log"; an unknown name is an error listing them.
Result<MergeMean> parse_merge_mean(const std::string& name);
const char* to_string(MergeMean m);

/// An integer translation that lines a frame up with the reference: the aligned frame is
/// aligned(x, y) = frame(x − dx, y − dy), so content moves right by dx and down by dy (the
/// convention of OpenCV's AlignMTB::shiftMat). Samples that fall outside the frame count as
/// missing (weight 0), not as black; a pixel no frame covers (only possible when no frame has
/// a zero shift) is 0 and counted as black.
struct Shift {
    int dx = 0;
    int dy = 0;
    bool operator==(const Shift&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Shift& s);

struct MergeParams {
    /// w(z) over the frames' code values; the same choices as calibration.
    response::Weighting weighting = response::Weighting::kHat;
    MergeMean mean = MergeMean::kArithmetic;
    /// Multiply w(Z_k) by Δt_k / max Δt. Under photon (shot) noise a frame's estimate
    /// f⁻¹(Z)/Δt of radiance L has variance ∝ L/Δt, so Δt is its inverse-variance weight (the
    /// minimum-variance combination of Hasinoff, Durand & Freeman, "Noise-optimal capture
    /// for high dynamic range photography", CVPR 2010, and Granados et al., "Optimal HDR
    /// reconstruction with linear digital cameras", CVPR 2010); w(Z) still fades out clipped
    /// and black codes. Long exposures then dominate wherever they are well exposed, and the
    /// noisy dark codes of short frames no longer pull the arithmetic mean (tests/merge/
    /// pipeline_test.cpp compares both weightings on noisy synthetic stacks and on the real
    /// stacks: docs/measurements.md #15). On by default; false gives D&M's eq. (6) weights
    /// exactly. With it, the confidence map is Σ_k w(Z_k) Δt_k / max Δt (in
    /// units of the longest frame).
    bool weight_by_exposure = true;
    /// With weight_by_exposure: codes at or above this fraction of the top code (0.94: 240 of
    /// 255) get weight 0. Frame weights of up to 2^10 would otherwise let a long frame's
    /// nearly clipped value, biased low by the response's shoulder and by the clipping of
    /// noisy values, outweigh a well-exposed shorter frame. 240 of 255 leaves the shoulder
    /// of a typical camera curve (its last few percent of codes) out. In (0.5, 1].
    double saturation_cutoff = 0.94;
    /// Also return the confidence map (see MergeResult::confidence).
    bool confidence = false;
    /// One shift per frame (empty: no shifts). See Shift.
    std::vector<Shift> shifts;
    /// Per-frame, per-pixel weight multipliers (empty: none), one Image per frame, each the
    /// frames' size with 1 channel (one weight per pixel) or the frames' channel count (one per
    /// sample), values finite and >= 0, indexed in output (aligned) coordinates: frame k's
    /// sample at (x, y) gets weight w_k · frame_weights[k](x, y). This is how deghosting
    /// (hdr/merge/deghost.h: 0 where a frame disagrees with the reference), warped alignment
    /// (0 where a warped frame has no data) and raw clipping masks (0 for a clipped channel)
    /// reach the merge. Where every frame's weight is 0 in a channel, the fallback (see the file
    /// comment) picks among the frames whose multiplier there is > 0 (so a deghosted merge falls
    /// back to the reference, whose multiplier is 1), or among all frames if none is.
    std::vector<Image> frame_weights;
    /// Worker threads; 0 uses oneTBB's default (all cores). Must be >= 0.
    int threads = 0;
    /// Rows per parallel work item; 0 picks a size from the image width. Must be >= 0.
    int tile_rows = 0;

    Result<void> validate() const;
};

/// What the merge did, beyond the pixels.
struct MergeReport {
    size_t pixels = 0;  ///< width · height
    size_t clipped_pixels =
        0;  ///< pixels with a channel clipped in every frame (took the shortest exposure's value)
    size_t black_pixels =
        0;  ///< pixels with a channel black in every frame (took the longest exposure's value)
    double min_radiance = 0;  ///< smallest merged value over all channels (relative units)
    double max_radiance = 0;  ///< largest merged value

    std::string to_string() const;
};

struct MergeResult {
    /// Relative scene radiance, float, the frames' size and channel count (RGB or grey).
    /// Units: f⁻¹(Z)/Δt, i.e. the response's relative exposure per unit of the given
    /// exposure values (seconds, or the relative exposure values of hdr/io/exif.h).
    Image radiance;
    /// Only when MergeParams::confidence: per pixel and channel, Σ_k w(Z_k) with w scaled to
    /// a peak of 1, i.e. roughly how many well-exposed frames support the value (0 where the
    /// fallback was used).
    Image confidence;
    MergeReport report;
};

/// Merges `frames` (taken with exposure values `exposures`, any order) through `response`.
///
/// Preconditions (HDR_CHECK): frames.size() == exposures.size(); `progress`, when given, is
/// called with fractions in [0, 1] from worker threads, serialised.
/// Errors, with a message naming the frame index: kInvalidData for the data (fewer than two
/// frames; frames of different size, channel count or bit depth; non-positive or non-finite
/// exposure values, or all of them equal (frames that share one are averaged); a response whose
/// level count does not fit the frames, see check_response); a response that fails validate() (its
/// own code); kInvalidArgument for shifts of the wrong count or larger than the frame,
/// frame_weights of the wrong count, size or channels or with negative or non-finite values, and
/// invalid params. Thread-safety: reentrant; frames are only read.
Result<MergeResult> merge_exposures(std::span<const CodeImage> frames,
                                    std::span<const double> exposures,
                                    const response::ResponseCurve& response,
                                    const MergeParams& params = {},
                                    const ProgressFn& progress = {});

/// The same merge of frames held elsewhere, read in place (core/code_image.h's CodeView: e.g.
/// 8-bit frames as bytes, never widened). Same results bit for bit, same errors ("frame K: the
/// view covers N values, not W·H·C" for a view whose size does not match).
Result<MergeResult> merge_exposures(std::span<const CodeView> frames,
                                    std::span<const double> exposures,
                                    const response::ResponseCurve& response,
                                    const MergeParams& params = {},
                                    const ProgressFn& progress = {});

/// Whether `response` can merge frames of `bits` bits: valid, a power-of-two level count, and
/// no more levels than the frames have codes (fewer is fine: g is interpolated). Errors: the
/// response's validate() error, or kInvalidData describing the misfit; the caller adds the file
/// name.
Result<void> check_response(const response::ResponseCurve& response, int bits);

/// The frames cut to the region every shifted frame covers, each cut at its own offset, so
/// that the crops are aligned pixel for pixel (for response recovery on a hand-held stack).
/// Preconditions (HDR_CHECK): frames share size and channels, one shift per frame, and the
/// shifts leave a non-empty common region.
std::vector<CodeImage> aligned_crops(std::span<const CodeImage> frames,
                                     std::span<const Shift> shifts);

/// Simulates a photograph: the code value z whose exposure range contains L·Δt, i.e. the
/// inverse of the merge for one frame, Z = f(L·Δt) with f the inverse of exp(g) (nearest
/// level in ln exposure, g made non-decreasing first). Used to check a merge by re-exposure
/// (Debevec & Malik 1997, section 2.2: the recovered map should predict the photographs).
/// `bits` is the output depth (8 or 16); the response is indexed as in merge_exposures.
/// Preconditions (HDR_CHECK): radiance has 1 or 3 channels, exposure > 0, bits 8 or 16,
/// response valid with levels <= 2^bits.
CodeImage reexpose(const Image& radiance,
                   double exposure,
                   const response::ResponseCurve& response,
                   int bits = 8);

}  // namespace hdr::merge
