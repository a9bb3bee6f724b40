// SPDX-License-Identifier: MIT
// read_image, apart from the rest of image_io.cpp because it alone reaches the LDR decoders
// (ldr_read.cpp, OpenCV imgcodecs): tone-map reads with read_radiance_image and so starts
// without loading imgcodecs and the shared libraries behind it (issue #19).
#include <string>

#include "hdr/io/image_io.h"
#include "hdr/io/ldr.h"

#include "io/image_read_impl.h"

namespace hdr::io {

Result<Image> read_image(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const FileFormat format, detail::check_image_file(path));
    if (format == FileFormat::kPng || format == FileFormat::kJpeg || format == FileFormat::kTiff) {
        return read_ldr_float(path);
    }
    return detail::read_radiance_format(path, format);
}

}  // namespace hdr::io
