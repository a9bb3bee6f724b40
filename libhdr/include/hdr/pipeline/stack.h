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
#include <vector>

#include "hdr/core/error.h"
#include "hdr/io/exif.h"
#include "hdr/merge/stack.h"

namespace hdr::pipeline {

/// The frames of a stack and what is known of each one's exposure, whichever way it was given
/// (a stack file, EXIF, or times typed on a command line), through one rule
/// (io::relative_exposures: e_k = t_k · (ISO_k/ISO_0) · (N_0/N_k)²).
struct StackFrames {
    std::vector<std::string> images;
    std::vector<io::ExposureInfo> infos;  ///< time; f-number and ISO where known
    std::vector<double> exposures;        ///< relative exposure values, one per image
    /// What was assumed or worth knowing ("no ISO in any frame: assuming ...", "frames 1 and 2
    /// share an exposure value (4): they are averaged").
    std::vector<std::string> notes;

    /// One line per frame: index, file name, time, f-number, ISO, exposure value and its
    /// stops from frame 1 ("-" for what is not known), under a header line.
    std::string table() const;
};

/// A stack file (io::read_stack_file: `IMAGE SECONDS [F_NUMBER [ISO]]` or pfstools hdrgen).
/// Errors: the stack file's (naming its line), then io::relative_exposures'.
Result<StackFrames> frames_from_stack_file(const std::string& path);

/// The images' EXIF (io::read_exposure_info). Errors name the file.
Result<StackFrames> frames_from_exif(std::span<const std::string> images);

/// Times in seconds for the images, in order (f-number and ISO unknown, so held constant).
/// kInvalidArgument when the counts differ.
Result<StackFrames> frames_from_times(std::span<const std::string> images,
                                      std::span<const double> seconds);

/// merge::StackMergeParams (alignment, response source, refinement, merge) plus the file the
/// response comes from.
struct StackParams : merge::StackMergeParams {
    /// A response CSV (hdr/pipeline/response_csv.h) to merge with: read, checked against the
    /// frames' depth, and passed as `response_curve`. Needs response == kGiven (a file given
    /// with another source is kInvalidArgument, not ignored). Empty: `response_curve` as set.
    std::string response_file;
};

/// Reads `images` (8/16-bit JPEG, PNG, TIFF; io::read_stack_frames: 8-bit JPEGs as bytes,
/// merged in place), taken with relative exposure values `exposures` (seconds or t·ISO/N²;
/// io::check_exposure_values), and merges them with merge::merge_frames. Frames may share an
/// exposure value (they are averaged). Errors name the file at fault: one image only
/// (kInvalidData), counts that differ or an image given twice (kInvalidArgument), invalid or
/// all-equal exposure values, unreadable or mismatched frames, an unreadable response file or one
/// whose level count does not fit the frames; and merge_frames' errors (failed calibration or
/// merge).
Result<merge::StackMergeResult> merge_stack(std::span<const std::string> images,
                                            std::span<const double> exposures,
                                            const StackParams& params = {},
                                            const StageProgressFn& progress = {});

}  // namespace hdr::pipeline
