// SPDX-License-Identifier: MIT
#pragma once

/// A bracket of camera raw files to one linear Rec.709 radiance map, as one call: read each
/// frame with LibRaw (io::read_raw: linear camera RGB and its clipped mask), merge them in
/// camera RGB without any response (merge::merge_linear: the data is linear, clipped samples
/// get zero weight per channel), then apply the white balance and LibRaw's rgb_cam matrix once
/// (io::camera_to_rec709). `hdr-merge a.dng b.dng c.dng -o out.exr` is this call.
///
/// Why merge before colour conversion: rgb_cam mixes the channels, so a clipped red would make
/// every Rec.709 channel of that pixel wrong; in camera RGB the clipping stays in its channel,
/// and the merge, being linear, commutes with the matrix for everything that is not clipped.
///
/// Use this for: raw brackets on disk (DNG, CR2/CR3, NEF, ARW, ...). Not for: JPEG/TIFF stacks
/// (hdr/pipeline/stack.h), frames in memory (merge::merge_linear).

#include <array>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"
#include "hdr/io/raw.h"
#include "hdr/merge/linear_merge.h"
#include "hdr/pipeline/stack.h"

namespace hdr::pipeline {

/// true when every image has a raw extension (io::is_raw_extension), false when none has;
/// kInvalidArgument naming the first odd one out when the stack mixes raw and other files.
Result<bool> is_raw_stack(std::span<const std::string> images);

/// The frames' exposure metadata as LibRaw reads it (io::read_raw_info: time, f-number, ISO),
/// through the rule of io::relative_exposures. Errors name the file.
Result<StackFrames> frames_from_raw(std::span<const std::string> images);

struct RawStackParams {
    /// The white balance of the output; kAsShot takes the *first* frame's as-shot balance
    /// (one balance for the whole stack, so that the frames' radiances agree), with a note
    /// when other frames recorded a different one.
    io::WhiteBalance white_balance;
    io::RawReadParams read;
    merge::LinearMergeParams merge;
};

struct RawStackResult {
    Image radiance;         ///< linear Rec.709 (D65), rgb_cam · diag(wb) · camera_radiance
    Image camera_radiance;  ///< the merge in camera RGB, before white balance and rgb_cam
    merge::LinearMergeReport report;
    std::array<double, 3> white_balance = {1, 1, 1};              ///< multipliers applied, G = 1
    std::array<double, 9> rgb_cam = {1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< the first frame's
    std::vector<io::RawInfo> infos;  ///< per frame, as read (with its clipped-site count)
    std::vector<std::string> notes;  ///< what is worth saying (white balances that differ)
};

/// Reads `images` (raw files) taken with relative exposure values `exposures` (from
/// frames_from_raw, or given), and merges them. The noise model's gain per frame is ISO / 100
/// where the file records the ISO, else 1. Errors name the file: fewer than two images
/// (kInvalidData), counts that differ (kInvalidArgument), non-positive exposure values,
/// io::read_raw's errors, frames of different size or from different cameras (kInvalidData),
/// a white balance the first frame cannot give; and merge_linear's.
Result<RawStackResult> merge_raw_stack(std::span<const std::string> images,
                                       std::span<const double> exposures,
                                       const RawStackParams& params = {},
                                       const StageProgressFn& progress = {});

}  // namespace hdr::pipeline
