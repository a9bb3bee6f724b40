// SPDX-License-Identifier: MIT
#pragma once

// One frame of a stack in the storage its codes need (ldr_read.cpp), for read_stack_frames
// (stack_images.cpp).

#include <string>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"

namespace hdr::io::detail {

/// read_ldr's frame, 8-bit JPEG codes decoded straight into bytes (CodeFrame::bytes) by the
/// direct decode; anything else (PNG, TIFF, a JPEG the direct decode leaves to imdecode) as
/// read_ldr gives it, in CodeFrame::wide. The same codes and errors as read_ldr.
Result<CodeFrame> read_ldr_frame(const std::string& path);

}  // namespace hdr::io::detail
