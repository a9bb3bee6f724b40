// SPDX-License-Identifier: MIT
#pragma once

// Private pieces of the RGBE codec shared by its reader (rgbe_read.cpp) and writer
// (rgbe_write.cpp), and exposed to tests (tests/io/rgbe_test.cpp): the per-pixel
// encode/decode, the resolution line, and the header-value parsers and formatters.

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "hdr/core/cie.h"

namespace hdr::io::rgbe_detail {

// Radiance's limits for new-style RLE scanlines (color.c MINELEN / MAXELEN).
inline constexpr int kMinRleWidth = 8;
inline constexpr int kMaxRleWidth = 0x7fff;

/// The range the reader accepts for the products of EXPOSURE, COLORCORR and PIXASPECT lines
/// (outside it a file cannot be meant), and so the range the writer writes.
inline bool plausible_header_product(double v) {
    return v >= 1e-30 && v <= 1e30;
}

/// 2^(E - 136) for E = 1..255 and 0 for E = 0: one mantissa step, so that a channel decodes
/// as (M + 0.5) * table[E] with no branch for black. Every entry is an exact power of two (the
/// smallest are float subnormals, still exact).
const std::array<float, 256>& decode_scale_table();

/// Ward's decode (Radiance colr_color): (M + 0.5) / 256 * 2^(E - 128), E = 0 is black.
/// The +0.5 puts the value in the middle of the truncation bin the encoder chose, which halves
/// the worst-case round-trip error (OpenCV, stb and OIIO omit it and sit at the bin's bottom).
inline void decode_pixel(const uint8_t* rgbe, float* out) {
    if (rgbe[3] == 0) {
        out[0] = out[1] = out[2] = 0.0f;
        return;
    }
    const float s = static_cast<float>(std::ldexp(1.0, rgbe[3] - 136));
    out[0] = (rgbe[0] + 0.5f) * s;
    out[1] = (rgbe[1] + 0.5f) * s;
    out[2] = (rgbe[2] + 0.5f) * s;
}

// Slow path of encode_pixel for tiny values (and zero), in double.
inline void encode_pixel_small(float r, float g, float b, float m, uint8_t* out) {
    int e = 0;
    const double f = std::frexp(static_cast<double>(m), &e);
    if (!(m > 0.0f) || e + 128 < 1) {
        out[0] = out[1] = out[2] = out[3] = 0;
        return;
    }
    const double scale = f * 256.0 / m;
    out[0] = static_cast<uint8_t>(r * scale);
    out[1] = static_cast<uint8_t>(g * scale);
    out[2] = static_cast<uint8_t>(b * scale);
    out[3] = static_cast<uint8_t>(e + 128);
}

/// Radiance's setcolr: with m = max(r, g, b) = f * 2^e, f in [0.5, 1), E = e + 128 and each
/// mantissa is channel * 256 / 2^e truncated, so the largest lies in 128..255.
/// Negative and NaN channels become 0, values >= 2^127 are clamped to the largest
/// representable one, and m < 2^-128 (E would be < 1) gives black.
/// Done on the float's bits: 256 / 2^e is a power of two, so the scaling is exact and the
/// result equals the frexp formulation.
inline void encode_pixel(float r, float g, float b, uint8_t* out) {
    // Largest float below 2^127: clamping there keeps E <= 255 (and maps +inf there too).
    constexpr float kMax = std::bit_cast<float>(uint32_t{0x7effffff});
    r = r > 0.0f ? std::min(r, kMax) : 0.0f;  // NaN fails the comparison and becomes 0
    g = g > 0.0f ? std::min(g, kMax) : 0.0f;
    b = b > 0.0f ? std::min(b, kMax) : 0.0f;
    const float m = std::max(r, std::max(g, b));
    const uint32_t biased = std::bit_cast<uint32_t>(m) >> 23;  // float exponent + 127
    if (biased < 8) {
        encode_pixel_small(r, g, b, m, out);
        return;
    }
    // m = 1.x * 2^(biased - 127) = 0.1x * 2^(biased - 126): e = biased - 126, E = biased + 2,
    // scale = 2^(8 - e) = 2^(134 - biased), a normal float for biased in [8, 253].
    const float scale = std::bit_cast<float>((261u - biased) << 23);
    out[0] = static_cast<uint8_t>(static_cast<int>(r * scale));
    out[1] = static_cast<uint8_t>(static_cast<int>(g * scale));
    out[2] = static_cast<uint8_t>(static_cast<int>(b * scale));
    out[3] = static_cast<uint8_t>(biased + 2);
}

/// A parsed resolution line. The displayed image is `width` (the X size) by `height` (the Y
/// size). `y_major`: the line starts with Y, so scanlines are rows; otherwise they are columns.
/// `x_decreasing` / `y_decreasing`: the sign before X / Y is '-'. Radiance's Y axis points
/// up, so "-Y" means the first scanline is the top row.
struct Resolution {
    int width = 0;
    int height = 0;
    bool y_major = true;
    bool x_decreasing = false;
    bool y_decreasing = true;

    int scanline_count() const { return y_major ? height : width; }

    int scanline_length() const { return y_major ? width : height; }
};

/// Parses "[+-][XY] N [+-][YX] M" (whitespace-separated, trailing whitespace allowed); the two
/// axes must differ and both sizes be in 1..2^31-1. On failure returns nullopt and sets
/// `why`.
std::optional<Resolution> parse_resolution(std::string_view line, std::string* why);

/// Maps scanline `s`, pixel `p` of a file with resolution `res` to the displayed (x, y), y = 0
/// the top row, as Radiance's pix2loc does (image y up, flipped here to y down).
inline void scanline_to_display(const Resolution& res, int s, int p, int* x, int* y) {
    int ix = res.y_major ? p : s;
    int iy = res.y_major ? s : p;  // scanline or pixel index along Y, in file order
    *x = res.x_decreasing ? res.width - 1 - ix : ix;
    // File order along Y: increasing Y (upward) for '+', so the displayed row flips.
    *y = res.y_decreasing ? iy : res.height - 1 - iy;
}

inline bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/// `s` without leading and trailing spaces, tabs, CRs and LFs.
inline std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) {
        s.remove_prefix(1);
    }
    while (!s.empty() && is_space(s.back())) {
        s.remove_suffix(1);
    }
    return s;
}

/// Matches "KEY = value" (spaces or tabs allowed around '='); returns the value with leading
/// and trailing whitespace removed, or nullopt if the line is not that key.
std::optional<std::string_view> match_key(std::string_view line, std::string_view key);

/// Parses exactly `n` whitespace-separated finite doubles from `s`; nothing else may follow.
inline bool parse_doubles(std::string_view s, double* out, int n) {
    // strtod needs a terminated string; header values are short.
    std::string buf(s);
    const char* p = buf.c_str();
    for (int i = 0; i < n; ++i) {
        char* end = nullptr;
        errno = 0;
        out[i] = std::strtod(p, &end);
        if (end == p || errno == ERANGE || !std::isfinite(out[i])) {
            return false;
        }
        p = end;
    }
    return trim(std::string_view(p)).empty();
}

/// Shortest decimal text that parses back to the same double.
inline std::string format_double(double v) {
    char buf[64];
    auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
    return ec == std::errc() ? std::string(buf, ptr) : std::to_string(v);
}

/// The eight chromaticities of a PRIMARIES= value, space-separated (format_double each).
inline std::string primaries_text(const double* p) {
    std::string s;
    for (int i = 0; i < 8; ++i) {
        if (i > 0) {
            s += ' ';
        }
        s += format_double(p[i]);
    }
    return s;
}

/// Checks a chromaticity set "xr yr xg yg xb yb xw yw" (finite, a proper triangle, white inside
/// the unit square and with y > 0) and computes the XYZ -> RGB matrix that ra_xyze -r uses for
/// it: the inverse of the primaries matrix (RGB (1,1,1) -> white with Y = 1), preceded by a
/// von Kries adaptation from the equal-energy white of XYZ to the primaries' white in the
/// "sharp" cone space (Radiance spec_rgb.c compxyz2rgbWBmat). Row-major. False if degenerate.
bool xyz_to_rgb_matrix(const double primaries[8], double out[9]);

/// Radiance's standard primaries (color.h STDPRIMS): (0.640, 0.330), (0.290, 0.600),
/// (0.150, 0.060), white (1/3, 1/3).
inline constexpr double kStdPrimaries[8] = {
    0.640, 0.330, 0.290, 0.600, 0.150, 0.060, 1.0 / 3.0, 1.0 / 3.0};

}  // namespace hdr::io::rgbe_detail
