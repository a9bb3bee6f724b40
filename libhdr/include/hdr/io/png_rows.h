// SPDX-License-Identifier: MIT
#pragma once

/// PNG written a band of rows at a time, without holding the picture (issue #20's memory item).
///
/// Use this for: display images produced in bands (tonemap::tonemap_ward_rows). Not for:
/// images already in memory (io::write_image writes the same bytes) or other formats.
///
/// The file is byte for byte what io::write_image writes for the same values (tested): 8 or
/// 16 bits, grey or RGB, each value clamped to [0, 1] (NaN to 0) and rounded to the nearest
/// code, libpng with OpenCV's default settings (SUB filter, zlib level 1, RLE strategy), a
/// cICP chunk right after IHDR when the metadata has kMetaCicp. Written atomically
/// (io::write_atomically): a failure anywhere, in libpng or in the caller's `produce`, leaves no
/// file and an existing target untouched.
///
/// Thread-safety: one writer per file; distinct writers are independent.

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
    int channels = 3;  ///< 1 (grey) or 3 (RGB)
    int bits = 8;      ///< 8 or 16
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

    int rows_written() const { return rows_; }

private:
    friend Result<void> write_png_rows(const std::string&,
                                       const PngRowsInfo&,
                                       const std::function<Result<void>(PngRowWriter&)>&);
    struct Impl;
    PngRowWriter(std::unique_ptr<Impl> impl, const PngRowsInfo& info);
    Result<void> finish();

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
