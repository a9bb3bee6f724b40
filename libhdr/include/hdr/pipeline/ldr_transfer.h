// SPDX-License-Identifier: MIT
#pragma once

/// Linear light in and out of 8/16-bit files: LDR code values decoded through a display
/// transfer function on reading, encoded through it on writing.
///
/// Use this for: converting between LDR files (PNG, JPEG, TIFF), whose code values are
/// display-encoded (sRGB unless told otherwise), and linear images or HDR files (`hdr-convert`).
/// Not for: camera frames before response recovery (read them with io::read_ldr: their codes
/// are the camera's, not sRGB), or tone mapping (hdr/tonemap: an operator chooses the scale).

#include <string>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/io/image_io.h"
#include "hdr/tonemap/display.h"

namespace hdr::pipeline {

/// Whether `format` stores integer code values (PNG, JPEG, TIFF) rather than linear radiance.
bool is_ldr_format(io::FileFormat format);

/// Decodes the values of an image read from an LDR file (io::read_image: code / (2^bits − 1))
/// to linear light by tonemap::decode_display with `display` (sRGB by default: the IEC
/// 61966-2-1 inverse, exact; kLinear returns them as they are). Colour channels only: a fourth
/// (alpha) channel is kept. kInvalidArgument for invalid `display`.
Result<Image> decode_ldr_values(Image image, const tonemap::DisplayParams& display);

/// Writes linear `image` to `path`: to an LDR format through tonemap::encode_display with
/// `display` (values clamped to [0, 1] first, as write_image does; alpha is not encoded); to
/// an HDR format as it is. Errors are io::write_image's, and kInvalidArgument for invalid
/// `display`. `report` is io::write_image's (the encoded values' limits when encoded).
Result<void> write_image_encoded(const std::string& path,
                                 const Image& image,
                                 const io::WriteOptions& options,
                                 const tonemap::DisplayParams& display,
                                 io::WriteReport* report = nullptr);

}  // namespace hdr::pipeline
