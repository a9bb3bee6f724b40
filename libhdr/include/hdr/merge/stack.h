// SPDX-License-Identifier: MIT
#pragma once

/// A bracketed stack of frames in memory to one radiance map, as one call: optionally align
/// the frames, get the camera response (recovered with Debevec & Malik and refined, given by
/// the caller, or linear), and merge (merge.h). This is `hdr-merge` after reading its inputs.
///
/// Use this for: frames already decoded (CodeImage), e.g. from a camera SDK or a test.
/// Not for: stacks on disk (hdr/pipeline/stack.h's merge_stack reads the files, checks their
/// exposure values and a response CSV, then calls merge_frames), or for one step alone (call
/// align_translation, recover_response_debevec, refine_response or merge_exposures).

#include <functional>
#include <optional>
#include <span>
#include <string_view>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/merge/align.h"
#include "hdr/merge/deghost.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/refine.h"
#include "hdr/response/debevec.h"
#include "hdr/response/response_curve.h"

namespace hdr::merge {

/// Where the response comes from.
enum class ResponseSource {
    kRecover,  ///< recover_response_debevec on the (aligned) frames, then refine_response
    kGiven,    ///< StackMergeParams::response_curve (e.g. read from a CSV by the pipeline)
    kLinear,   ///< ResponseCurve::linear
};

struct StackMergeParams {
    ResponseSource response = ResponseSource::kRecover;
    /// For kGiven: the response to merge with; its level count must fit the frames
    /// (check_response).
    response::ResponseCurve response_curve;
    /// Align the frames first (align.h, align_frames with `alignment`, whose model is
    /// translation by default): translation shifts go to the merge; similarity and homography
    /// warps resample the frames (warp_frames) and their coverage goes to
    /// merge.frame_weights. The response is recovered on the region every aligned frame
    /// covers. Frames the alignment drops are left out of the merge (StackMergeResult::kept).
    bool align = false;
    /// When `align` is false: measure the translation anyway (align_translation) and align by
    /// translation if some frame is off by at least `misalignment_px` pixels in x or y, or
    /// cannot be aligned (StackMergeResult::misalignment_detected says so). The tripod stacks
    /// of the tests measure 0 px and are left alone; the hand-held St. Louis stack measures
    /// 9-10 px and is aligned. Frames large enough are first measured on a coarse level (block
    /// averages of 2×2 pixels at the default misalignment_px, 4×4 from 4 px, a shorter side of
    /// at least 256 coarse pixels): when every pair is measured, trusted and unshifted there,
    /// the stack is left alone without the full-resolution measurement; anything else gets the
    /// full-resolution check as before (the rule and why it cannot pass a shift the check
    /// would flag: coarse_level_aligned in merge/stack.cpp; what it saves:
    /// docs/measurements.md #17, "(session 5) whole merge").
    bool detect_misalignment = true;
    int misalignment_px = 2;
    AlignParams alignment;
    /// Ghost-free merging (deghost.h) once the response is known: weights against a
    /// reference frame go to merge.frame_weights. `deghosting.reference` is an input index.
    bool deghost = false;
    DeghostParams deghosting;
    response::DebevecParams debevec;  ///< for kRecover
    /// For kRecover: refine the recovered curve against the frames (refine.h), so that the
    /// map predicts the photographs (what it gains on the real stacks: docs/measurements.md
    /// #15). `refinement.merge` is replaced by `merge` (without shifts).
    bool refine = true;
    RefineParams refinement;
    MergeParams merge;  ///< `shifts` is filled in when `align`
};

struct StackMergeResult {
    MergeResult merged;             ///< radiance (and confidence when merge.confidence)
    response::ResponseCurve curve;  ///< the response used
    /// The solver's report when the response was recovered.
    std::optional<response::ResponseReport> calibration;
    /// The refinement's report when the response was recovered and refined.
    std::optional<RefineReport> refinement;
    /// The alignment when the frames were aligned (`align`, or a detected misalignment).
    std::optional<AlignReport> alignment;
    /// Whether alignment was applied because detect_misalignment found the stack misaligned.
    bool misalignment_detected = false;
    /// With detect_misalignment (and no `align`): the largest translation found, pixels in x
    /// or y (0 for a tripod stack, and whenever the coarse level settled the check: below its
    /// block size), whether or not it led to alignment.
    int measured_shift_px = 0;
    /// The input indices of the frames merged: all of them, unless the alignment dropped some.
    std::vector<int> kept;
    /// The ghost weights when `deghost`, one map per kept frame (report.reference and
    /// rejected_fraction by input index).
    std::optional<DeghostResult> deghost;
};

/// Merges `frames` (8- or 16-bit, same size and channels), taken with relative exposure values
/// `exposures` (seconds or t·ISO/N², any order): align (if asked or detected), response,
/// refinement (for kRecover, if asked), deghosting (if asked), merge, in that order, each as
/// the function of its header.
/// Errors: kInvalidArgument when the counts differ or a parameter is invalid; kInvalidData for
/// fewer than two frames (also after the alignment dropped some), a given response whose level
/// count does not fit the frames ("response: ..."), a deghosting reference that the alignment
/// dropped, and whatever align_frames, recover_response_debevec, refine_response,
/// deghost_weights or merge_exposures reject (frames that differ, bad exposure values; the
/// messages name the frame index). Deterministic; multithreaded inside each step.
Result<StackMergeResult> merge_frames(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const StackMergeParams& params = {},
                                      const StageProgressFn& progress = {});

/// The same for frames held elsewhere (CodeView, read in place). Without `align` and
/// `deghost` the views are read in place (8-bit frames are never widened): the merge with a
/// given or linear response, and, for a recovered one, the misalignment check's coarse level,
/// response recovery and refinement (issue #17: hdr-merge's default on a JPEG stack). The
/// full-resolution alignment (asked, or when the coarse level does not settle the check) and
/// deghosting work on CodeImages, so for those the views are first copied into them. Same
/// results and errors as the CodeImage form.
Result<StackMergeResult> merge_frames(std::span<const CodeView> frames,
                                      std::span<const double> exposures,
                                      const StackMergeParams& params = {},
                                      const StageProgressFn& progress = {});

}  // namespace hdr::merge
