// SPDX-License-Identifier: MIT
#pragma once

/// Reading and writing images by file extension.
///
/// Use this for: loading any supported file into an `hdr::Image` and writing one back.
/// Formats: Radiance `.hdr`/`.pic` (RGBE and XYZE), OpenEXR `.exr`, `.pfm`, and 8/16-bit
/// `.png`, `.jpg`/`.jpeg`, `.tif`/`.tiff` (LDR files decode to float in [0, 1]; see
/// `read_ldr` for the raw code values). Not for: algorithms, which take images, not paths.
///
/// Every writer writes to a temporary file beside the target and renames it into place, so a
/// failed write never leaves a partial file and never clobbers the target.

#include <optional>
#include <string>
#include <string_view>

#include "hdr/core/error.h"
#include "hdr/core/image.h"

namespace hdr::io {

enum class FileFormat { kRgbe, kExr, kPfm, kPng, kJpeg, kTiff };

/// A human-readable name: "Radiance RGBE", "OpenEXR", "PFM", "PNG", "JPEG", "TIFF".
const char* to_string(FileFormat format);

/// The format implied by a path's extension (case-insensitive): .hdr .pic .rgbe (RGBE), .exr,
/// .pfm, .png, .jpg .jpeg, .tif .tiff; otherwise kUnsupported listing the known extensions.
Result<FileFormat> format_from_extension(const std::string& path);

/// The format whose signature starts `head` (the first bytes of a file; 8 are enough): PNG,
/// JPEG, TIFF (II/MM), OpenEXR (76 2f 31 01), PFM ("PF"/"Pf" + whitespace) or RGBE ("#?").
/// nullopt when none matches (RGBE files may lack the "#?" line, so that is not proof).
std::optional<FileFormat> format_from_content(std::string_view head);

enum class ExrCompression { kNone, kRle, kZips, kZip, kPiz, kPxr24, kB44, kB44a, kDwaa, kDwab };

/// Parses "none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab";
/// an unknown name is an error listing the valid ones. Case-insensitive.
Result<ExrCompression> parse_exr_compression(const std::string& name);

/// The lower-case name parse_exr_compression accepts, e.g. "piz".
const char* to_string(ExrCompression compression);

struct WriteOptions {
    /// EXR: store half floats (else float32).
    bool half = true;
    ExrCompression exr_compression = ExrCompression::kZip;
    /// LDR formats: 8 or 16 bits per channel (JPEG is 8 only).
    int bits = 8;
    /// JPEG quality, 1..100.
    int jpeg_quality = 95;

    /// kInvalidArgument when bits is not 8 or 16 or jpeg_quality is outside 1..100.
    Result<void> validate() const;
};

/// Reads any supported image. LDR inputs are returned as float code value / (2^bits − 1),
/// without linearisation. Errors name the file and the fault: kUnsupported for an unknown
/// extension, kIoError for a missing file or a directory, kCorruptData for an empty file, for
/// content that belongs to another format (a PNG renamed `.hdr`: "content looks like PNG, not
/// Radiance RGBE") and for anything the format's reader rejects.
Result<Image> read_image(const std::string& path);

/// Writes `image` in the format given by the extension of `path`, atomically.
/// LDR formats take values in [0, 1] (clamped, NaN to 0, rounded to the nearest code value).
/// Channels: EXR, PNG and TIFF hold 1, 3 or 4 (Y, RGB, RGBA); PFM and JPEG hold 1 or 3 and
/// RGBE holds 3, so for those an alpha channel is dropped (and RGBE replicates grey to RGB).
/// Other channel counts are kUnsupported; bad `options` are kInvalidArgument.
Result<void> write_image(const std::string& path,
                         const Image& image,
                         const WriteOptions& options = {});

/// The same, consuming `image`: PNG, JPEG and TIFF quantise into its own buffer (see
/// io::write_ldr(Image&&)) instead of a fresh frame-sized one. Same files, same errors.
Result<void> write_image(const std::string& path, Image&& image, const WriteOptions& options = {});

}  // namespace hdr::io
