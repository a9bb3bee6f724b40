// SPDX-License-Identifier: MIT
#pragma once

/// Radiance pictures read a band of rows at a time, without holding the picture (issue #20's
/// memory item: tone-map on a 12-megapixel file needs a few scanlines, as pcond does).
///
/// Use this for: one or more sequential passes over a large `.hdr`/`.pic` file with bounded
/// memory (about 16 bytes per pixel of one scanline plus a 1 MB read buffer), e.g.
/// tonemap::tonemap_ward_rows. Not for: random access or pictures whose scanlines are not rows
/// stored top first (use read_rgbe, which handles all eight orientations).
///
/// Pixels are exactly those of read_rgbe (the same header parser, scanline validation and
/// decode: Ward's +0.5, EXPOSURE divided out, XYZE converted), and so is the metadata. Rows
/// come top first; `-Y N -X M` files (rows stored right to left) are mirrored as read_rgbe
/// does. Errors: read_rgbe's, named by file and scanline, found when the scanline is read
/// (read_rgbe validates the whole file first; a caller that must not act on a corrupt file
/// makes one full pass before acting, as tonemap_ward_rows does), and kUnsupported for
/// column-major (`+X`/`-X` first) or bottom-first (`+Y`) files.
///
/// Thread-safety: one reader per thread; distinct readers are independent.

#include <memory>
#include <span>
#include <string>

#include "hdr/core/error.h"
#include "hdr/core/metadata.h"

namespace hdr::io {

class RgbeRowReader {
public:
    /// Opens `path` and parses its header (nothing of the pixel data is read yet).
    static Result<RgbeRowReader> open(const std::string& path);

    RgbeRowReader(RgbeRowReader&&) noexcept;
    RgbeRowReader& operator=(RgbeRowReader&&) noexcept;
    ~RgbeRowReader();

    int width() const;
    int height() const;
    /// The header's metadata, as read_rgbe sets it (VIEW, EXPOSURE, PRIMARIES, ...).
    const Metadata& metadata() const;
    /// The row the next read_rows starts at (0 after open and rewind).
    int next_row() const;

    /// Decodes the next `rows.size() / (3 width)` rows into `rows` (interleaved RGB floats).
    /// Precondition: rows.size() is a multiple of 3 width and does not run past the last row.
    Result<void> read_rows(std::span<float> rows);

    /// Back to row 0 (seeks to the start of the pixel data), for another pass.
    Result<void> rewind();

private:
    struct Impl;
    explicit RgbeRowReader(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace hdr::io
