// SPDX-License-Identifier: MIT
#pragma once

/// A bracketed stack of image files to one radiance map, as one library call: read the
/// frames, check their exposure values, read the response CSV if one is given, and merge them
/// (merge::merge_frames: optional alignment, response recovered and refined, given or linear,
/// merge). This is `hdr-merge` without the command line, for programs that assemble many
/// stacks.
///
/// Use this for: stacks on disk. Not for: frames already in memory (merge::merge_frames,
/// hdr/merge/stack.h), or exposure values from EXIF (io::exposures_from_exif gives them).

#include <span>
#include <string>

#include "hdr/core/error.h"
#include "hdr/merge/stack.h"

namespace hdr::pipeline {

/// merge::StackMergeParams (alignment, response source, refinement, merge) plus the file the
/// response comes from.
struct StackParams : merge::StackMergeParams {
    /// A response CSV (hdr/pipeline/response_csv.h) to merge with: read, checked against the
    /// frames' depth, and passed as `response_curve`. Needs response == kGiven (a file given
    /// with another source is kInvalidArgument, not ignored). Empty: `response_curve` as set.
    std::string response_file;
};

/// Reads `images` (8/16-bit JPEG, PNG, TIFF; io::read_stack_images), taken with relative
/// exposure values `exposures` (seconds or t·ISO/N²; io::check_exposure_values), and merges
/// them with merge::merge_frames. Errors name the file at fault: one image only
/// (kInvalidData), counts that differ (kInvalidArgument), duplicate or invalid exposure values,
/// unreadable or mismatched frames, an unreadable response file or one whose level count does
/// not fit the frames; and merge_frames' errors (failed calibration or merge).
Result<merge::StackMergeResult> merge_stack(std::span<const std::string> images,
                                            std::span<const double> exposures,
                                            const StackParams& params = {},
                                            const StageProgressFn& progress = {});

}  // namespace hdr::pipeline
