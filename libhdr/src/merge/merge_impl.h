// SPDX-License-Identifier: MIT
#pragma once

// Internal to the merge module: the input checks of merge_exposures, shared with the steps
// that prepare its inputs (deghost.cpp) so that they reject exactly what the merge rejects, and
// the exposure order that alignment and deghosting chain along.

#include <algorithm>
#include <numeric>
#include <span>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"
#include "hdr/merge/merge.h"
#include "hdr/response/response_curve.h"

namespace hdr::merge::detail {

/// merge_exposures' checks (params, frames, exposure values, response fit, shifts, frame
/// weights), with its error codes and messages. Precondition: frames.size() == exposures.size().
Result<void> check_merge_inputs(std::span<const CodeImage> frames,
                                std::span<const double> exposures,
                                const response::ResponseCurve& response,
                                const MergeParams& params);

/// merge_exposures writing the radiance map into `radiance` when it is already width x height
/// x channels of the frames (an Image made ahead, e.g. while the response is being fitted, so
/// that the kernel's zeroing of its fresh pages fills idle cores: merge_frames, issue #17);
/// anything else is replaced by a new Image. The same result as merge_exposures.
Result<MergeResult> merge_exposures_into(std::span<const CodeView> frames,
                                         std::span<const double> exposures,
                                         const response::ResponseCurve& response,
                                         const MergeParams& params,
                                         const ProgressFn& progress,
                                         Image radiance);

/// Frame indices from the shortest to the longest exposure value (ties in input order), and
/// where `reference` stands in that order: alignment and deghosting chain outwards from it.
struct ExposureOrder {
    std::vector<int> order;
    int reference_position = 0;
};

inline ExposureOrder exposure_order(std::span<const double> exposures, int reference) {
    ExposureOrder o;
    o.order.resize(exposures.size());
    std::iota(o.order.begin(), o.order.end(), 0);
    std::stable_sort(o.order.begin(), o.order.end(), [&](int a, int b) {
        return exposures[static_cast<size_t>(a)] < exposures[static_cast<size_t>(b)];
    });
    o.reference_position =
        static_cast<int>(std::find(o.order.begin(), o.order.end(), reference) - o.order.begin());
    return o;
}

}  // namespace hdr::merge::detail
