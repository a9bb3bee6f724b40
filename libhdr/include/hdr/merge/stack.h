// SPDX-License-Identifier: MIT
#pragma once

/// A bracketed stack of image files to one radiance map, as one library call: read the
/// frames, optionally align them, get the camera response (recovered with Debevec & Malik,
/// loaded from a CSV, or linear), and merge (merge.h). This is `hdr-merge` without the
/// command line, for programs that assemble many stacks.
///
/// Use this for: stacks on disk. Not for: frames already in memory (call align_translation,
/// recover_response_debevec and merge_exposures directly).

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/merge/align.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/refine.h"
#include "hdr/response/debevec.h"

namespace hdr::merge {

/// Where the response comes from.
enum class ResponseSource {
    kRecover,  ///< recover_response_debevec on the (aligned) frames
    kFile,     ///< StackMergeParams::response_file (CSV of response_curve.h)
    kLinear,   ///< ResponseCurve::linear
};

struct StackMergeParams {
    ResponseSource response = ResponseSource::kRecover;
    std::string response_file;  ///< for kFile
    /// Align the frames by translation first (align.h); the shifts go to the merge, and the
    /// response is recovered on the aligned crops.
    bool align = false;
    response::DebevecParams debevec;  ///< for kRecover
    /// For kRecover: refine the recovered curve against the frames (refine.h), so that the
    /// map predicts the photographs (re-exposure error on the real stacks of the tests 2–16%
    /// lower). `refinement.merge` is replaced by `merge` (without shifts).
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
    /// The alignment when `align`.
    std::optional<AlignReport> alignment;
};

/// Progress of a multi-stage call: the stage ("calibrating", "refining", "merging") and the
/// fraction of it done, in [0, 1]. Serialised, possibly from worker threads.
using StageProgressFn = std::function<void(std::string_view stage, double fraction)>;

/// Reads `images` (8/16-bit JPEG, PNG, TIFF; io::read_stack_images), taken with relative
/// exposure values `exposures` (seconds or t·ISO/N²; io::check_exposure_values), and merges
/// them. Errors name the file at fault: unreadable or mismatched frames, one frame only,
/// duplicate or invalid exposure values, an unreadable response file or one whose level count
/// does not fit the frames, or a failed calibration or merge (see the functions above).
Result<StackMergeResult> merge_stack(std::span<const std::string> images,
                                     std::span<const double> exposures,
                                     const StackMergeParams& params = {},
                                     const StageProgressFn& progress = {});

}  // namespace hdr::merge
