// SPDX-License-Identifier: MIT
#pragma once

/// Portable Float Map (`PF` colour, `Pf` grey), rows stored bottom to top as the format says;
/// byte order from the sign of the scale line (negative: little-endian, positive: big-endian).
///
/// Use this for: exchanging raw float images with tools that speak PFM (HDR image suites,
/// OpenCV, netpbm). Not for: metadata, which PFM cannot hold.

#include <string>

#include "hdr/core/error.h"
#include "hdr/core/image.h"

namespace hdr::io {

/// Reads a PFM file, top row first. The absolute value of the scale is NOT applied: pixels are
/// returned as stored (writers disagree on its meaning; most write 1.0). Errors (named file):
/// kIoError (cannot read), kCorruptData for an empty file, a bad magic/size/scale line, or a
/// raster shorter than the header claims (checked against the file size before allocating).
/// Trailing bytes after the raster are ignored.
Result<Image> read_pfm(const std::string& path);

/// Writes 1- or 3-channel images (little-endian, scale -1.0), atomically; other channel
/// counts are kUnsupported. Lossless: every float, subnormals, ±FLT_MAX, NaN and infinities
/// included, is stored bit for bit (nothing to clamp; see io::WriteReport).
Result<void> write_pfm(const std::string& path, const Image& image);

}  // namespace hdr::io
