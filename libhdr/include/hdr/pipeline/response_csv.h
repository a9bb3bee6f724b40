// SPDX-License-Identifier: MIT
#pragma once

/// A camera response (hdr/response/response_curve.h) as a CSV file: a `z,r,g,b` header, then
/// one row per code value z = 0 … levels − 1 with g_R(z), g_G(z), g_B(z) (ln f⁻¹, 10
/// significant digits).
///
/// Use this for: saving a calibration (`hdr-merge --response-out`) and reusing it
/// (`--response-in`, or pipeline::merge_stack's response_file). Not for: the curve in memory
/// (ResponseCurve), or a plot of it (hdr/plot/response_plot.h).

#include <string>

#include "hdr/core/error.h"
#include "hdr/response/response_curve.h"

namespace hdr::pipeline {

/// Reads a response CSV. Errors name the file: kIoError when it cannot be read; kCorruptData
/// (with the line) for a bad header, rows that are not 4 finite comma-separated numbers or
/// whose z is out of order, trailing characters, an empty file, or a row count other than
/// 256 (8-bit), 1024, 4096 or 65536 (16-bit).
Result<response::ResponseCurve> read_response_csv(const std::string& path);

/// Writes a response CSV atomically (no partial file on failure). Errors name the file:
/// kInvalidData for a curve that fails validate(), kIoError when it cannot be written.
Result<void> write_response_csv(const std::string& path, const response::ResponseCurve& curve);

}  // namespace hdr::pipeline
