// SPDX-License-Identifier: MIT
#include "hdr/pipeline/response_csv.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "hdr/io/atomic_file.h"

namespace hdr::pipeline {
namespace {

/// One data row "z,r,g,b" into `vals`; the error says what is wrong (the caller adds where).
Result<void> parse_row(const std::string& line, double (&vals)[4]) {
    const char* p = line.c_str();
    for (int k = 0; k < 4; ++k) {
        char* end = nullptr;
        vals[k] = std::strtod(p, &end);
        if (end == p || !std::isfinite(vals[k])) {
            return make_error(ErrorCode::kCorruptData, "", "expected 4 finite numbers");
        }
        p = end;
        if (k < 3) {
            if (*p != ',') {
                return make_error(ErrorCode::kCorruptData, "", "expected 4 comma-separated values");
            }
            ++p;
        }
    }
    if (*p != '\0') {
        return make_error(ErrorCode::kCorruptData, "", "trailing characters");
    }
    return {};
}

}  // namespace

Result<response::ResponseCurve> read_response_csv(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string bytes, io::read_file(path));
    std::istringstream in(bytes);
    std::string line;
    int line_no = 0;
    response::ResponseCurve curve;
    curve.levels = 0;
    bool header_seen = false;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') {
            line.pop_back();
        }
        if (line.empty()) {
            continue;
        }
        if (!header_seen) {
            if (line != "z,r,g,b") {
                return make_error(ErrorCode::kCorruptData,
                                  path,
                                  "line 1: expected header 'z,r,g,b', got '" + line + "'");
            }
            header_seen = true;
            continue;
        }
        const std::string where = path + ": line " + std::to_string(line_no);
        double vals[4];
        if (Result<void> row = parse_row(line, vals); !row.ok()) {
            return row.error().with_context(where);
        }
        if (vals[0] != curve.levels) {
            return make_error(
                ErrorCode::kCorruptData, where, "expected z = " + std::to_string(curve.levels));
        }
        for (int c = 0; c < 3; ++c) {
            curve.g[static_cast<size_t>(c)].push_back(vals[c + 1]);
        }
        ++curve.levels;
    }
    if (!header_seen) {
        return make_error(ErrorCode::kCorruptData, path, "empty response file");
    }
    if (curve.levels != 256 && curve.levels != 1024 && curve.levels != 4096 &&
        curve.levels != 65536) {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "has " + std::to_string(curve.levels) +
                              " rows; expected 256 (8-bit), 1024, 4096 or 65536 (16-bit)");
    }
    return curve;
}

Result<void> write_response_csv(const std::string& path, const response::ResponseCurve& curve) {
    if (Result<void> v = curve.validate(); !v.ok()) {
        return v.error().with_context(path);
    }
    std::ostringstream out;
    out.precision(10);
    out << "z,r,g,b\n";
    for (int z = 0; z < curve.levels; ++z) {
        const auto i = static_cast<size_t>(z);
        out << z << "," << curve.g[0][i] << "," << curve.g[1][i] << "," << curve.g[2][i] << "\n";
    }
    return io::write_file_atomically(path, out.str());
}

}  // namespace hdr::pipeline
