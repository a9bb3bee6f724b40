// SPDX-License-Identifier: MIT
#pragma once

/// 8- and 16-bit PNG, JPEG and TIFF: read through OpenCV's codecs (JPEG through libjpeg directly,
/// with OpenCV's decoder settings and so its pixels, straight into the 16-bit frame; damaged or
/// unusual JPEGs through OpenCV: io/ldr_read.cpp says why), written without them (PNG by
/// io::write_png_rows, JPEG through libjpeg and TIFF through libtiff, with OpenCV's default
/// settings), so that a program that only writes these files does not load OpenCV's imgcodecs.
/// Always RGB inside libhdr.
///
/// Use this for: camera frames and display images. Values are code values, never linearised
/// here (response recovery does that). Not for: float TIFF or any HDR data (use EXR/PFM/RGBE).

#include <cstdint>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"

namespace hdr::io {

/// Raw integer code values, interleaved RGB (or grey), as stored in the file.
using LdrImage = hdr::CodeImage;

/// Reads an 8/16-bit image keeping its code values (for camera response recovery). Colour files
/// come back RGB (alpha dropped), grey files as 1 channel (grey+alpha: the grey). Errors name
/// the file: kIoError (cannot read), kCorruptData (empty or undecodable), kUnsupported (float or
/// signed samples, e.g. a 32-bit float TIFF).
Result<LdrImage> read_ldr(const std::string& path);

/// Reads an 8/16-bit image as float code value / (2^bits − 1).
Result<Image> read_ldr_float(const std::string& path);

/// Writes values in [0, 1] as 8 or 16 bits, atomically; format by extension (.png, .jpg/.jpeg,
/// .tif/.tiff). Values are clamped to [0, 1] (NaN to 0) and rounded to the nearest code value.
/// 1, 3 or 4 channels (JPEG: 1 or 3, 8 bits only: else kUnsupported); bits other than 8/16 or
/// jpeg_quality outside 1..100 are kInvalidArgument.
Result<void> write_ldr(const std::string& path, const Image& image, int bits, int jpeg_quality);

/// The same, consuming `image` (e.g. a tone-mapped frame that is not needed afterwards; it is
/// freed once written). Same file, same errors: the writers quantise a few rows at a time, so
/// neither form needs a frame-sized buffer of codes.
Result<void> write_ldr(const std::string& path, Image&& image, int bits, int jpeg_quality);

/// Writes code values as stored, atomically (1 or 3 channels; a value that does not fit in
/// `image.bits` is kInvalidData). Precondition: data.size() == width * height * channels.
Result<void> write_ldr(const std::string& path, const LdrImage& image, int jpeg_quality = 95);

}  // namespace hdr::io
