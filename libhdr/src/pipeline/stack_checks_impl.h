// SPDX-License-Identifier: MIT
// Private to pipeline: the checks every stack-from-file-names call makes first.
#pragma once

#include <span>
#include <string>

#include "hdr/core/error.h"

namespace hdr::pipeline::detail {

/// One exposure value per image and at least two images; errors name the lone image.
inline Result<void> check_stack_files(std::span<const std::string> images,
                                      std::span<const double> exposures) {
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
    return {};
}

}  // namespace hdr::pipeline::detail
