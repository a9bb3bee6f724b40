// SPDX-License-Identifier: MIT
#pragma once

/// PNG written a band of rows at a time, without holding the picture (issue #20's memory item).
///
/// Use this for: display images produced in bands (tonemap::tonemap_ward_rows). Not for:
/// images already in memory (io::write_image writes the same bytes) or other formats.
///
/// io::write_image writes its PNG files through this writer too, so the bytes are the same for
/// the same values (tested): 8 or 16 bits, grey, RGB or RGBA, each value clamped to [0, 1] (NaN
/// to 0) and rounded to the nearest code, OpenCV's default settings (SUB filter, zlib level 1,
/// RLE strategy), a cICP chunk right after IHDR when the metadata has kMetaCicp. The image data
/// is compressed in segments of rows on the TBB pool (the caller's arena), joined into one
/// valid zlib stream (png_rows.cpp says how); the split depends on the width and
/// `segment_rows` only, so the file is the same whatever the thread count and however the rows
/// are handed in. Written atomically (io::write_atomically): a failure anywhere, in zlib or in
/// the caller's `produce`, leaves no file and an existing target untouched.
///
/// Thread-safety: one writer per file, called from one thread at a time; distinct writers are
/// independent.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "hdr/core/error.h"
#include "hdr/core/metadata.h"

namespace hdr::io {

struct PngRowsInfo {
    int width = 0;
    int height = 0;
    int channels = 3;  ///< 1 (grey), 3 (RGB) or 4 (RGBA)
    int bits = 8;      ///< 8 or 16
    /// Rows per independently compressed segment; 0: as many as make about 128 KiB of row
    /// bytes (the default: a 10 MP RGB picture is about 230 segments).
    int segment_rows = 0;
};

/// The writer handed to write_png_rows's `produce`.
class PngRowWriter {
public:
    PngRowWriter(const PngRowWriter&) = delete;
    PngRowWriter& operator=(const PngRowWriter&) = delete;
    ~PngRowWriter();

    /// Writes the signature, IHDR and (from `metadata`'s kMetaCicp) cICP. Once, before any row.
    Result<void> begin(const Metadata& metadata);
    /// Writes the next rows.size() / (width channels) rows of values in [0, 1].
    /// Precondition: a whole number of rows, not past the last one, after begin.
    Result<void> write_rows(std::span<const float> rows);
    /// The same for code values as stored (each below 2^bits; the caller checks).
    Result<void> write_code_rows(std::span<const uint16_t> rows);

    int rows_written() const { return rows_; }

private:
    friend Result<void> write_png_rows(const std::string&,
                                       const PngRowsInfo&,
                                       const std::function<Result<void>(PngRowWriter&)>&);
    struct Impl;
    PngRowWriter(std::unique_ptr<Impl> impl, const PngRowsInfo& info);
    Result<void> finish();
    template <typename T>
    Result<void> write_any(std::span<const T> rows);

    std::unique_ptr<Impl> impl_;
    PngRowsInfo info_;
    int rows_ = 0;
    bool begun_ = false;
};

/// Creates `path` (atomically), calls `produce` with a writer, which must call begin and then
/// write every row, and completes the file. Errors: kInvalidArgument for a bad `info`, kIoError
/// for the file, `produce`'s own error, kInternal if it did not write every row.
Result<void> write_png_rows(const std::string& path,
                            const PngRowsInfo& info,
                            const std::function<Result<void>(PngRowWriter&)>& produce);

}  // namespace hdr::io
