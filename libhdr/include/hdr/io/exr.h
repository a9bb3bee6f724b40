// SPDX-License-Identifier: MIT
#pragma once

/// OpenEXR through the OpenEXR library (the only module that includes it).
///
/// Use this for: reading and writing `.exr` files with control over pixel type and
/// compression. Not for: deep, multi-part or multi-layer images (the first part's RGB(A)/Y
/// channels are read; other layers are ignored).
///
/// Metadata mapping: chromaticities <-> kMetaPrimaries ("xr yr xg yg xb yb xw yw");
/// pixelAspectRatio (pixel width/height) <-> kMetaPixAspect (height/width, as Radiance);
/// each line of the `comments` attribute <-> one kMetaHeaderLine; every other string attribute
/// (e.g. `owner`) <-> a metadata entry of the same name. The writer adds `software` when the
/// metadata has none. Other attribute types are not carried.

#include <string>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/io/image_io.h"

namespace hdr::io {

/// Reads RGB, RGBA or Y channels stored as half, float or uint (uint converts to float
/// exactly up to 2^24), scanline or tiled (level 0); luminance/chroma (Y, RY, BY) files are
/// converted to RGB(A). Channel choice: R,G,B(,A) if present, else Y (alpha dropped), else a
/// lone channel of any name as grey; otherwise kUnsupported listing the channels. The image is
/// the data window (its offset does not shift pixels). Errors name the file: kIoError (missing,
/// a directory, unreadable), kCorruptData (empty, not EXR, truncated, implausible size, any
/// OpenEXR decoding failure).
Result<Image> read_exr(const std::string& path);

/// Writes 1, 3 or 4 channels (Y, RGB, RGBA) as half (rounded to nearest even) or 32-bit float
/// with `options.exr_compression`, atomically. The pixel type follows `options.half`: unset
/// chooses half only when no value would be lost (no finite value becomes infinite or zero,
/// see WriteOptions::half), else float; forced half clamps instead of overflowing. Either way
/// `report`, when given, says what was written and what was changed (WriteReport).
/// Data window = display window = the image. Metadata that cannot become its attribute
/// (kMetaPrimaries not 8 numbers, kMetaPixAspect not a positive number) is kInvalidData, and
/// nothing is written.
Result<void> write_exr(const std::string& path,
                       const Image& image,
                       const WriteOptions& options,
                       WriteReport* report = nullptr);

}  // namespace hdr::io
