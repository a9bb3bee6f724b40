// SPDX-License-Identifier: MIT
#include "hdr/pipeline/stack.h"

#include <utility>
#include <vector>

#include "hdr/io/exif.h"
#include "hdr/io/stack_file.h"
#include "hdr/pipeline/response_csv.h"

namespace hdr::pipeline {

Result<merge::StackMergeResult> merge_stack(std::span<const std::string> images,
                                            std::span<const double> exposures,
                                            const StackParams& params,
                                            const StageProgressFn& progress) {
    if (images.size() != exposures.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(exposures.size()) + " exposure values for " +
                              std::to_string(images.size()) + " images");
    }
    if (images.size() < 2) {
        return make_error(ErrorCode::kInvalidData,
                          images.empty() ? "" : images[0],
                          images.empty() ? "no images"
                                         : "is the only image: merging needs at least two "
                                           "exposures");
    }
    if (!params.response_file.empty() && params.response != merge::ResponseSource::kGiven) {
        return make_error(ErrorCode::kInvalidArgument,
                          params.response_file,
                          "a response file needs response = kGiven");
    }
    HDR_RETURN_IF_ERROR(io::check_exposure_values(images, exposures));
    HDR_ASSIGN_OR_RETURN(const std::vector<CodeImage> frames, io::read_stack_images(images));

    if (params.response_file.empty()) {
        return merge::merge_frames(frames, exposures, params, progress);
    }
    merge::StackMergeParams with_curve = params;
    HDR_ASSIGN_OR_RETURN(with_curve.response_curve, read_response_csv(params.response_file));
    if (Result<void> fit = merge::check_response(with_curve.response_curve, frames[0].bits);
        !fit.ok()) {
        return Error{ErrorCode::kInvalidData, fit.error().message}.with_context(
            params.response_file);
    }
    return merge::merge_frames(frames, exposures, with_curve, progress);
}

}  // namespace hdr::pipeline
