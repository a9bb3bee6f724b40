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
#include <vector>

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
    /// EXR pixel type. nullopt (the default): half when every value survives it (finite values
    /// below 65520 in magnitude, which round to at most half's largest, 65504, and no nonzero
    /// value at or below 2^-25, which would round to 0), else 32-bit float, so that no finite
    /// value becomes infinite or zero; the choice is in WriteReport. true: half always, with
    /// magnitudes >= 65520 clamped to ±65504 and those <= 2^-25 flushed to ±0 (counted in
    /// WriteReport, never turned into infinity). false: 32-bit float.
    std::optional<bool> half;
    ExrCompression exr_compression = ExrCompression::kZip;
    /// LDR formats: 8 or 16 bits per channel (JPEG is 8 only).
    int bits = 8;
    /// JPEG quality, 1..100.
    int jpeg_quality = 95;

    /// kInvalidArgument when bits is not 8 or 16 or jpeg_quality is outside 1..100.
    Result<void> validate() const;
};

/// What a writer did with values its format cannot hold, for the caller to pass on (libhdr
/// never prints). Counts are of channel values, not pixels (RGBE: of pixels, as its exponent is
/// shared). What each format does, and so what is counted:
/// - EXR float, PFM: nothing is lost; NaN and infinities are stored as they are.
/// - EXR half: see WriteOptions::half (`clamped`, `flushed`; NaN/inf stored as they are).
/// - RGBE: a pixel whose largest channel (times EXPOSURE) is >= 2^127 ≈ 1.7e38 has it clamped
///   to the largest RGBE value (`clamped`, +inf included), one below 2^-128 ≈ 2.9e-39 is black
///   (`flushed`); negative and NaN channels are 0 (`negative`, `nonfinite`).
/// - PNG/JPEG/TIFF (8/16-bit): values are clamped to [0, 1] (`clamped`: above 1, +inf
///   included; `negative`: below 0; NaN is 0, in `nonfinite`) and rounded to the nearest code.
struct WriteReport {
    FileFormat format = FileFormat::kExr;
    bool exr_half = false;  ///< EXR: the pixel type written was half (else 32-bit float)
    double max_finite = 0;  ///< largest finite |value| of the image (0 when none)
    size_t clamped = 0;     ///< values (RGBE: pixels) beyond the format's largest, clamped
    size_t flushed = 0;     ///< nonzero values (RGBE: pixels) below the format's smallest, to 0
    size_t negative = 0;    ///< negative values written as 0 (formats without a sign)
    size_t nonfinite = 0;   ///< NaN and ±inf values in the image
    /// One sentence per thing the caller should hear about ("values up to 645120 exceed
    /// half's largest, 65504: written as 32-bit float"); empty when nothing was changed.
    std::vector<std::string> notes;
};

/// Reads any supported image. LDR inputs are returned as float code value / (2^bits − 1),
/// without linearisation. Errors name the file and the fault: kUnsupported for an unknown
/// extension, kIoError for a missing file or a directory, kCorruptData for an empty file, for
/// content that belongs to another format (a PNG renamed `.hdr`: "content looks like PNG, not
/// Radiance RGBE") and for anything the format's reader rejects.
Result<Image> read_image(const std::string& path);

/// Reads a radiance map (.hdr/.pic, .exr, .pfm) as read_image does, with the same errors; an LDR
/// file is kUnsupported ("a PNG file is not a radiance map"). For programs that take radiance
/// maps only: it does not reach the LDR decoders, so a program that uses it and not read_image
/// does not link OpenCV's imgcodecs and the shared libraries behind it (tone-map's start-up:
/// docs/measurements.md #19).
Result<Image> read_radiance_image(const std::string& path);

/// Writes `image` in the format given by the extension of `path`, atomically.
/// LDR formats take values in [0, 1] (clamped, NaN to 0, rounded to the nearest code value).
/// Channels: EXR, PNG and TIFF hold 1, 3 or 4 (Y, RGB, RGBA); PFM and JPEG hold 1 or 3 and
/// RGBE holds 3, so for those an alpha channel is dropped (and RGBE replicates grey to RGB).
/// Other channel counts are kUnsupported; bad `options` are kInvalidArgument. No writer turns
/// a finite value into infinity or NaN; what each does at its format's limits is listed under
/// WriteReport, filled in when `report` is given (one extra pass over the pixels; EXR with
/// `options.half` unset makes that pass anyway).
Result<void> write_image(const std::string& path,
                         const Image& image,
                         const WriteOptions& options = {},
                         WriteReport* report = nullptr);

/// The same, consuming `image`: PNG, JPEG and TIFF quantise into its own buffer (see
/// io::write_ldr(Image&&)) instead of a fresh frame-sized one. Same files, same errors.
Result<void> write_image(const std::string& path,
                         Image&& image,
                         const WriteOptions& options = {},
                         WriteReport* report = nullptr);

}  // namespace hdr::io
