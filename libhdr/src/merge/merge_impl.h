// SPDX-License-Identifier: MIT
#pragma once

// Internal to the merge module: the input checks of merge_exposures, shared with the steps
// that prepare its inputs (deghost.cpp) so that they reject exactly what the merge rejects.

#include <span>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/merge/merge.h"
#include "hdr/response/response_curve.h"

namespace hdr::merge::detail {

/// merge_exposures' checks (params, frames, exposure values, response fit, shifts, frame
/// weights), with its error codes and messages. Precondition: frames.size() == exposures.size().
Result<void> check_merge_inputs(std::span<const CodeImage> frames,
                                std::span<const double> exposures,
                                const response::ResponseCurve& response,
                                const MergeParams& params);

}  // namespace hdr::merge::detail
