// SPDX-License-Identifier: MIT
#pragma once

/// Radiance RGBE / XYZE (`.hdr`, `.pic`): the whole format, read and write.
///
/// Use this for: Radiance picture files. Decoding follows Ward's convention (Radiance's
/// `colr_color`): channel = (M + 0.5) / 256 * 2^(E - 128), E = 0 is black. EXPOSURE= is divided
/// out, so pixels hold the original radiance; the product goes to metadata kMetaExposure.
/// XYZE files are converted to RGB radiance (file PRIMARIES, else Radiance's standard ones).
/// Not for: other formats (see image_io.h, which dispatches here by extension).
///
/// Format reference: G. Ward, "Real Pixels", Graphics Gems II (1991) 80-83, and the Radiance
/// file-format notes (radsite.lbl.gov/radiance/refer/filefmts.pdf, "Picture File Format").
///
/// What the reader accepts:
/// - Header: an optional `#?PROGRAM` line (any program type), LF or CRLF line ends, lines of
///   any length and any number of lines, ended by an empty line. `FORMAT=` (spaces allowed
///   around `=` and the value) must be `32-bit_rle_rgbe` or `32-bit_rle_xyze`; absent means
///   RGBE. Known lines go to metadata (hdr/core/metadata.h): EXPOSURE= (cumulative product,
///   divided out of the pixels, product in kMetaExposure), COLORCORR= (cumulative per-channel
///   product in kMetaColorCorr; NOT applied to the pixels), PRIMARIES= (last one, in
///   kMetaPrimaries; a degenerate one such as Photoshop's all-zero line is kept verbatim as a
///   kMetaHeaderLine instead), PIXASPECT= (cumulative product, kMetaPixAspect), VIEW= (options
///   of every VIEW= line, space-joined, kMetaView; Radiance applies them in order), SOFTWARE=
///   (the last one, kMetaSoftware; earlier ones become header lines). Every other line (history
///   lines, comments, GAMMA=, ...) is kept verbatim as a kMetaHeaderLine entry, in order.
/// - Resolution line: all eight orientations (`-Y N +X M` ... `-X M -Y N`). The image is
///   returned as Radiance displays it: width = the X size, height = the Y size, top row
///   first; `+X M -Y N` and the other X-first forms store columns as scanlines.
/// - Scanlines: new-style RLE (widths 8..32767), flat, and old-style RLE (`1 1 1 n` repeats
///   the previous pixel n times; each consecutive marker shifts its count 8 bits more), told
///   apart per scanline as Radiance's reader does, so files that mix them read.
/// - XYZE: converted to RGB radiance like `ra_xyze -r -p <primaries>` with the file's
///   PRIMARIES (else Radiance's standard ones), including its gamut clip, and divided by the
///   luminous efficacy 179 lm/W (see rgbe_read.cpp). kMetaPrimaries then names the RGB primaries.
///
/// Failure modes (never a crash, never an allocation on the header's word): kIoError (cannot
/// open/read), kCorruptData (empty file, not a Radiance file, missing header end, bad
/// resolution, resolution impossible for the file size, truncated data, RLE run overrunning a
/// scanline, scanline length disagreeing with the width, zero-length run, bad header value),
/// kUnsupported (unknown FORMAT, image larger than RgbeReadOptions::max_pixels). Messages name
/// the file and the fault, e.g. "in.hdr: scanline 12: RLE run overruns the scanline".
///
/// Thread-safety: all functions are reentrant; they use oneTBB internally for the
/// per-scanline work (RLE and float conversion in parallel over rows).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "hdr/core/error.h"
#include "hdr/core/image.h"

namespace hdr::io {

struct RgbeReadOptions {
    /// Largest image accepted, in pixels. Flat and new-style RLE data must be present in the
    /// file for every pixel before anything is allocated, but old-style RLE can legally encode
    /// a huge image in a few bytes, so this bounds the allocation (12 bytes per pixel).
    /// Default 2^28 (268 Mpx, 3.2 GB of floats).
    size_t max_pixels = size_t{1} << 28;
};

/// Decodes an RGBE file held in memory into a 3-channel RGB image (see the file comment).
/// `name` is used in error messages only.
Result<Image> decode_rgbe(std::span<const uint8_t> bytes,
                          const std::string& name,
                          const RgbeReadOptions& options = {});

/// Reads a Radiance file from disk: the whole file mapped at once (mmap), or read in one go
/// where it cannot be mapped (a pipe, an empty file), then decode_rgbe.
Result<Image> read_rgbe(const std::string& path, const RgbeReadOptions& options = {});

/// Encodes a 3-channel image (RGB radiance) as RGBE with new-style RLE where the width allows
/// (8..32767), flat otherwise, resolution line `-Y H +X W` (top row first).
/// Pixels are encoded like Radiance's `setcolr` (the largest channel's mantissa lies in
/// 128..255, truncated), so a value read back lies within half a mantissa step of the one
/// written: |decoded - v| <= 2^(E-137). Negative and NaN channels are written as 0 and values
/// >= 2^127 ≈ 1.7e38 (+inf included) are clamped to the largest RGBE value, as RGBE cannot
/// hold them, so no pixel reads back infinite; a pixel whose largest channel is below
/// 2^-128 ≈ 2.9e-39 is written black. io::write_image counts each case (WriteReport).
/// Header: `#?RADIANCE`, the kMetaHeaderLine entries in order, `SOFTWARE=libhdr <version>`
/// (a different kMetaSoftware from the source file is kept before it as a history line),
/// EXPOSURE= (from kMetaExposure; the pixels are multiplied by it before encoding, so that
/// read -> write -> read gives the same pixel values and the same exposure), COLORCORR=,
/// PRIMARIES=, PIXASPECT=, VIEW= from their keys, and `FORMAT=32-bit_rle_rgbe`.
/// Errors: kInvalidArgument for an image that is not 3 channels or is empty; kInvalidData for
/// metadata that cannot go into a Radiance header (a header line holding a newline, a kept key
/// whose value does not parse, e.g. exposure "abc" or <= 0).
Result<std::string> encode_rgbe(const Image& image);

/// Writes a Radiance file atomically (io::write_atomically): on failure no file is left and an
/// existing target is untouched.
Result<void> write_rgbe(const std::string& path, const Image& image);

}  // namespace hdr::io
