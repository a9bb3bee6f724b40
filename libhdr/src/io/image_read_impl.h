// SPDX-License-Identifier: MIT
#pragma once

// The checks read_image and read_radiance_image share (image_io.cpp), so that read_image can
// live in its own file (image_read.cpp): it alone calls the LDR decoders (OpenCV imgcodecs),
// and a program that reads radiance maps only does not link them.

#include <string>

#include "hdr/core/error.h"
#include "hdr/io/image_io.h"

namespace hdr::io::detail {

/// The format `path` names, after checking that the file opens, is not empty and that its first
/// bytes do not belong to another format (read_image's errors).
Result<FileFormat> check_image_file(const std::string& path);

/// read_rgbe, read_exr or read_pfm for `format`; kUnsupported for an LDR format.
Result<Image> read_radiance_format(const std::string& path, FileFormat format);

}  // namespace hdr::io::detail
