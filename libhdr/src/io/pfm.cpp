// SPDX-License-Identifier: MIT
#include "hdr/io/pfm.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "hdr/io/atomic_file.h"

namespace hdr::io {
namespace {

// Written by hand: OpenCV's PFM codec hides the byte-order and error details we report, and the
// format is a three-token text header followed by raw floats.

/// Largest width or height we accept; the real bound is the file-size check below.
constexpr long kMaxDimension = 1 << 24;

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

/// Reads one whitespace-delimited token starting at `*pos`, skipping leading whitespace.
std::string_view next_token(std::string_view bytes, size_t* pos) {
    size_t p = *pos;
    while (p < bytes.size() && is_space(bytes[p])) {
        ++p;
    }
    size_t start = p;
    // Header tokens are short; a long run of non-space bytes is binary garbage, not a header.
    while (p < bytes.size() && !is_space(bytes[p]) && p - start < 64) {
        ++p;
    }
    *pos = p;
    return bytes.substr(start, p - start);
}

bool parse_dimension(std::string_view tok, long* out) {
    if (tok.empty() || tok.size() > 12) {
        return false;
    }
    long v = 0;
    for (char c : tok) {
        if (c < '0' || c > '9') {
            return false;
        }
        v = v * 10 + (c - '0');
    }
    *out = v;
    return true;
}

uint32_t byte_swap(uint32_t v) {
    return ((v & 0xffu) << 24) | ((v & 0xff00u) << 8) | ((v >> 8) & 0xff00u) | (v >> 24);
}

}  // namespace

Result<Image> read_pfm(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string file, read_file(path));
    const std::string_view bytes = file;
    if (bytes.empty()) {
        return make_error(ErrorCode::kCorruptData, path, "empty file");
    }
    size_t pos = 0;
    const std::string_view magic = next_token(bytes, &pos);
    int channels = 0;
    if (magic == "PF") {
        channels = 3;
    } else if (magic == "Pf") {
        channels = 1;
    } else {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "not a PFM file (expected 'PF' or 'Pf' on the first line)");
    }
    long width = 0;
    long height = 0;
    if (!parse_dimension(next_token(bytes, &pos), &width) ||
        !parse_dimension(next_token(bytes, &pos), &height)) {
        return make_error(ErrorCode::kCorruptData, path, "bad width/height line in PFM header");
    }
    if (width <= 0 || height <= 0 || width > kMaxDimension || height > kMaxDimension) {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "bad PFM size " + std::to_string(width) + "x" + std::to_string(height));
    }
    const std::string scale_tok(next_token(bytes, &pos));
    char* end = nullptr;
    const double scale = std::strtod(scale_tok.c_str(), &end);
    if (scale_tok.empty() || end != scale_tok.c_str() + scale_tok.size() || !std::isfinite(scale) ||
        scale == 0.0) {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "bad PFM scale '" + scale_tok + "' (expected a non-zero number)");
    }
    // Exactly one whitespace byte separates the scale from the raster.
    if (pos >= bytes.size() || !is_space(bytes[pos])) {
        return make_error(ErrorCode::kCorruptData, path, "PFM header ends without raster data");
    }
    const bool little_endian = scale_tok[0] == '-';

    // Check the size the header claims against the bytes present before allocating anything.
    const uint64_t need = static_cast<uint64_t>(width) * static_cast<uint64_t>(height) *
                          static_cast<uint64_t>(channels) * 4u;
    // A CRLF after the scale (Windows writers) is two bytes of header, not one; take it so only
    // when the raster then fills the rest of the file exactly, as '\n' may be a raster byte.
    if (bytes[pos] == '\r' && pos + 1 < bytes.size() && bytes[pos + 1] == '\n' &&
        bytes.size() - (pos + 2) == need) {
        ++pos;
    }
    ++pos;
    const uint64_t have = bytes.size() - pos;
    if (have < need) {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "truncated: " + std::to_string(width) + "x" + std::to_string(height) +
                              " PFM needs " + std::to_string(need) + " bytes of raster, file has " +
                              std::to_string(have));
    }

    Image image(static_cast<int>(width), static_cast<int>(height), channels);
    const bool swap = little_endian != (std::endian::native == std::endian::little);
    const size_t row_floats = static_cast<size_t>(width) * channels;
    const char* src = bytes.data() + pos;
    // PFM stores rows bottom to top; Image is top row first.
    for (long file_row = 0; file_row < height; ++file_row) {
        float* dst = image.row(static_cast<int>(height - 1 - file_row));
        std::memcpy(dst, src + file_row * row_floats * 4, row_floats * 4);
        if (swap) {
            for (size_t i = 0; i < row_floats; ++i) {
                dst[i] = std::bit_cast<float>(byte_swap(std::bit_cast<uint32_t>(dst[i])));
            }
        }
    }
    return image;
}

Result<void> write_pfm(const std::string& path, const Image& image) {
    if (image.channels() != 1 && image.channels() != 3) {
        return make_error(
            ErrorCode::kUnsupported,
            path,
            "PFM holds 1 or 3 channels, image has " + std::to_string(image.channels()));
    }
    if (image.empty()) {
        return make_error(ErrorCode::kInvalidArgument, path, "cannot write an empty image");
    }
    // Little-endian (negative scale): the byte order of every machine we build for.
    std::string header = std::string(image.channels() == 3 ? "PF" : "Pf") + "\n" +
                         std::to_string(image.width()) + " " + std::to_string(image.height()) +
                         "\n-1.0\n";
    const size_t row_floats = static_cast<size_t>(image.width()) * image.channels();
    std::string bytes;
    bytes.reserve(header.size() + row_floats * image.height() * 4);
    bytes += header;
    for (int y = image.height() - 1; y >= 0; --y) {
        const float* row = image.row(y);
        if constexpr (std::endian::native == std::endian::little) {
            bytes.append(reinterpret_cast<const char*>(row), row_floats * 4);
        } else {
            for (size_t i = 0; i < row_floats; ++i) {
                const uint32_t v = byte_swap(std::bit_cast<uint32_t>(row[i]));
                bytes.append(reinterpret_cast<const char*>(&v), 4);
            }
        }
    }
    return write_file_atomically(path, bytes);
}

}  // namespace hdr::io
