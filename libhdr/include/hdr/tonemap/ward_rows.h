// SPDX-License-Identifier: MIT
#pragma once

/// Ward's histogram adjustment (ward_histogram.h) over a picture read in bands of rows, with
/// memory bounded by a few bands instead of the picture (issue #20: tone-map on a 12 MP file
/// took 226 MB, pcond 5 MB).
///
/// Use this for: large files, file to file (tone-map reads RGBE with io::RgbeRowReader and
/// writes PNG with io::write_png_rows). Not for: images already in memory (tonemap_ward).
///
/// Passes, as pcond makes them: (1) every row once, for the foveal image, the point samples
/// and the bad-pixel count (again if the picture holds +inf, which is clamped to its largest
/// finite value); (2) with acuity only, the rows again for the pyramid's level 2 (4x4 box
/// averages, 1/16 of the picture: the one picture-sized buffer, 1/12 of the in-memory path's);
/// (3) the rows again, mapped in bands of `WardRowsOptions::band_rows` and handed to the sink in
/// order, the reading, mapping and writing of successive bands overlapping (a TBB pipeline).
/// The statistics, the curve and every output value are those of tonemap_ward on the same
/// picture, bit for bit (tests/tonemap/ward_rows_test.cpp): the same sums in the same order.
/// Memory: a few bands of rows plus the foveal grid, the point samples and (acuity) level 2.

#include <functional>
#include <span>

#include "hdr/core/error.h"
#include "hdr/core/metadata.h"
#include "hdr/core/progress.h"
#include "hdr/tonemap/ward_histogram.h"

namespace hdr::tonemap {

/// A picture read in bands: its size and metadata (VIEW is used as by tonemap_ward) and a
/// reader. `read(y, rows)` fills `rows` with the rows [y, y + n) (n = rows.size() / (width
/// channels), interleaved); each pass asks for consecutive rows from y = 0 to the last.
struct RowSource {
    int width = 0;
    int height = 0;
    int channels = 3;  ///< 1, 3 or 4 (RGB(A) radiance, Rec.709; alpha is dropped)
    Metadata metadata;
    std::function<Result<void>(int y, std::span<float> rows)> read;
};

/// Where the display rows go: `begin(encoding)` once, before any row, with the metadata
/// tonemap_ward puts on its image (display primaries, cICP); then `write(y, rows)` for
/// consecutive bands from y = 0, each rows.size() / (width channels) rows of encoded display
/// values in [0, 1] (3 channels, 1 for grey input). Nothing is written before the whole
/// picture has been read once, so a corrupt file fails before `begin`.
struct RowSink {
    std::function<Result<void>(const Metadata& encoding)> begin;
    std::function<Result<void>(int y, std::span<const float> rows)> write;
};

struct WardRowsOptions {
    int band_rows = 16;       ///< rows per band handed to the sink, >= 1
    int bands_in_flight = 4;  ///< bands being read, mapped or written at once, >= 1

    Result<void> validate() const;
};

/// tonemap_ward over `source`, into `sink`; returns the report tonemap_ward would give.
/// Errors: those of tonemap_ward, the source's and the sink's (returned as they are, the
/// first one met; the pipeline stops there). `progress` is called from one thread at a time,
/// not always the caller's.
Result<WardReport> tonemap_ward_rows(const RowSource& source,
                                     const RowSink& sink,
                                     const WardParams& params,
                                     const WardRowsOptions& options = {},
                                     const ProgressFn& progress = {});

}  // namespace hdr::tonemap
