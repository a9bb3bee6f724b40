// SPDX-License-Identifier: MIT
// The Radiance RGBE / XYZE reader (hdr/io/rgbe.h): the header (program type, variable lines,
// resolution string), the scanlines (new-style RLE, old-style RLE, flat) and reading a file
// through mmap. The writer is rgbe_write.cpp; what both use is in rgbe_impl.h.
#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include "hdr/core/metadata.h"
#include "hdr/io/rgbe.h"
#include "hdr/io/rgbe_rows.h"

#include "io/rgbe_impl.h"
#include "io/sniff_impl.h"

// Why hand-written: OpenCV's and stb's readers drop the +0.5, old-style RLE, XYZE, the
// orientations and the header keys, and are slower (see bench/bench_rgbe.cpp);
// OpenImageIO is not a dependency. The behaviour follows Radiance's own reader (color.c
// freadcolrs / oldreadcolrs, header.c, resolu.c), re-implemented from its documented logic.

namespace hdr::io {

namespace rgbe_detail {

const std::array<float, 256>& decode_scale_table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int e = 1; e < 256; ++e) {
            t[e] = static_cast<float>(std::ldexp(1.0, e - 136));
        }
        return t;
    }();
    return table;
}

namespace {

// Reads a signed integer token; false if `s` does not start with one.
bool take_int(std::string_view& s, int64_t* v) {
    while (!s.empty() && is_space(s.front())) {
        s.remove_prefix(1);
    }
    const char* b = s.data();
    const char* e = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(b, e, *v);
    if (ec != std::errc() || ptr == b) {
        // Overflow still consumed digits: report it as absurd rather than malformed.
        if (ec == std::errc::result_out_of_range) {
            *v = INT64_MAX;
            s.remove_prefix(static_cast<size_t>(ptr - b));
            return true;
        }
        return false;
    }
    s.remove_prefix(static_cast<size_t>(ptr - b));
    return true;
}

// Reads "[+-][XY]"; false if `s` does not start with one.
bool take_axis(std::string_view& s, char* sign, char* axis) {
    while (!s.empty() && is_space(s.front())) {
        s.remove_prefix(1);
    }
    if (s.size() < 2 || (s[0] != '+' && s[0] != '-') || (s[1] != 'X' && s[1] != 'Y')) {
        return false;
    }
    *sign = s[0];
    *axis = s[1];
    s.remove_prefix(2);
    return true;
}

}  // namespace

std::optional<Resolution> parse_resolution(std::string_view line, std::string* why) {
    std::string_view s = line;
    char sign1 = 0, axis1 = 0, sign2 = 0, axis2 = 0;
    int64_t n1 = 0, n2 = 0;
    if (!take_axis(s, &sign1, &axis1) || !take_int(s, &n1) || !take_axis(s, &sign2, &axis2) ||
        !take_int(s, &n2) || !trim(s).empty() || axis1 == axis2) {
        *why = "bad resolution line '" + std::string(trim(line).substr(0, 80)) +
               "' (expected e.g. '-Y 480 +X 640')";
        return std::nullopt;
    }
    for (int64_t n : {n1, n2}) {
        if (n <= 0) {
            *why = "bad resolution: size " + std::to_string(n) + " is not positive";
            return std::nullopt;
        }
        if (n > INT32_MAX) {
            *why = "absurd resolution: size exceeds 2^31-1";
            return std::nullopt;
        }
    }
    Resolution r;
    r.y_major = axis1 == 'Y';
    const char x_sign = r.y_major ? sign2 : sign1;
    const char y_sign = r.y_major ? sign1 : sign2;
    r.x_decreasing = x_sign == '-';
    r.y_decreasing = y_sign == '-';
    r.width = static_cast<int>(r.y_major ? n2 : n1);
    r.height = static_cast<int>(r.y_major ? n1 : n2);
    return r;
}

std::optional<std::string_view> match_key(std::string_view line, std::string_view key) {
    if (line.substr(0, key.size()) != key) {
        return std::nullopt;
    }
    std::string_view rest = line.substr(key.size());
    while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) {
        rest.remove_prefix(1);
    }
    if (rest.empty() || rest.front() != '=') {
        return std::nullopt;
    }
    return trim(rest.substr(1));
}

bool xyz_to_rgb_matrix(const double pr[8], double out[9]) {
    for (int i = 0; i < 8; ++i) {
        if (!std::isfinite(pr[i])) {
            return false;
        }
    }
    const double xw = pr[6], yw = pr[7];
    if (!(xw > 1e-4 && xw < 1 - 1e-4 && yw > 1e-4 && yw < 1 - 1e-4)) {
        return false;
    }
    // Columns: XYZ of each primary at unit y; scaled so that RGB (1,1,1) gives the white
    // (xw/yw, 1, zw/yw). This is the standard construction (e.g. SMPTE RP 177).
    Eigen::Matrix3d p;
    for (int c = 0; c < 3; ++c) {
        const double x = pr[2 * c], y = pr[2 * c + 1];
        p(0, c) = x;
        p(1, c) = y;
        p(2, c) = 1.0 - x - y;
    }
    if (std::abs(p.determinant()) < 1e-6) {
        return false;
    }
    const Eigen::Vector3d white(xw / yw, 1.0, (1.0 - xw - yw) / yw);
    const Eigen::Vector3d s = p.partialPivLu().solve(white);
    if (!(s.array() > 1e-9).all()) {
        return false;  // white outside the triangle: no positive mix makes it
    }
    const Eigen::Matrix3d rgb_to_xyz = p * s.asDiagonal();
    Eigen::Matrix3d m = rgb_to_xyz.inverse();
    // White balance from XYZ's equal-energy white to the primaries' white, as Radiance's
    // compxyz2rgbWBmat does: a von Kries scaling in the "sharp" cone space (Susstrunk, Holm &
    // Finlayson 2001), with the matrix and its inverse as tabulated in Radiance's spec_rgb.c.
    if (std::abs(xw - 1.0 / 3.0) > 1e-4 || std::abs(yw - 1.0 / 3.0) > 1e-4) {
        Eigen::Matrix3d vk;
        vk << 1.2694, -0.0988, -0.1706, -0.8364, 1.8006, 0.0357, 0.0297, -0.0315, 1.0018;
        Eigen::Matrix3d ivk;
        ivk << 0.8156, 0.0472, 0.1372, 0.3791, 0.5769, 0.0440, -0.0123, 0.0167, 0.9955;
        const Eigen::Vector3d src = vk * Eigen::Vector3d(1.0, 1.0, 1.0);  // E white, Y = 1
        const Eigen::Vector3d dst = vk * white;
        if (!(src.array().abs() > 1e-4).all()) {
            return false;
        }
        const Eigen::Matrix3d wb = ivk * dst.cwiseQuotient(src).asDiagonal() * vk;
        m = m * wb;
    }
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            out[3 * r + c] = m(r, c);
        }
    }
    return std::isfinite(m.sum());
}

}  // namespace rgbe_detail

namespace {

using rgbe_detail::kMaxRleWidth;
using rgbe_detail::kMinRleWidth;
using rgbe_detail::Resolution;

constexpr std::string_view kFormatRgbe = "32-bit_rle_rgbe";
constexpr std::string_view kFormatXyze = "32-bit_rle_xyze";

// ---------------------------------------------------------------------------------------------
// Header: the program type line, the variable lines up to an empty line, the resolution string.

struct Header {
    bool xyze = false;
    bool has_exposure = false;
    double exposure = 1.0;
    bool has_colorcorr = false;
    double colorcorr[3] = {1.0, 1.0, 1.0};
    bool has_primaries = false;
    double primaries[8] = {};
    bool has_pixaspect = false;
    double pixaspect = 1.0;
    std::string view;
    std::string software;
    bool has_software = false;
    std::vector<std::string> lines;  // kMetaHeaderLine entries, in order
    Resolution res;
    size_t data_offset = 0;
};

std::string byte_hex(uint8_t b) {
    char buf[8];
    std::snprintf(buf, sizeof(buf), "0x%02x", b);
    return buf;
}

// "a PNG file", "an OpenEXR file", ... for the "not a Radiance picture" message.
std::string a_file_of(FileFormat f) {
    switch (f) {
        case FileFormat::kPng:
            return "a PNG file";
        case FileFormat::kJpeg:
            return "a JPEG file";
        case FileFormat::kTiff:
            return "a TIFF file";
        case FileFormat::kExr:
            return "an OpenEXR file";
        case FileFormat::kPfm:
            return "a PFM file";
        case FileFormat::kRgbe:
            break;
    }
    return "a Radiance picture";
}

// The first bytes: another format's signature (io/sniff_impl.h), or binary data where a text
// header must start, is "not a Radiance picture", named as precisely as we can.
Result<void> check_signature(std::span<const uint8_t> bytes, const std::string& name) {
    if (bytes.empty()) {
        return make_error(ErrorCode::kCorruptData, name, "empty file");
    }
    const std::optional<FileFormat> sniffed = detail::sniff_format(
        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    if (sniffed && *sniffed != FileFormat::kRgbe) {
        return make_error(
            ErrorCode::kCorruptData, name, "not a Radiance picture: " + a_file_of(*sniffed));
    }
    const uint8_t first = bytes[0];
    const bool text =
        (first >= 0x20 && first < 0x7f) || first == '\n' || first == '\r' || first == '\t';
    if (!text) {
        return make_error(
            ErrorCode::kCorruptData,
            name,
            "not a Radiance picture: binary data (first byte " + byte_hex(first) + ")");
    }
    return {};
}

// Walks the header one LF-terminated line at a time.
struct HeaderLines {
    const char* base;
    size_t size;
    size_t pos = 0;
    int line_no = 0;  // of the line last returned

    // The next line without its LF (and trailing CRs), or nullopt when no LF follows (pos
    // unchanged).
    std::optional<std::string_view> next() {
        const size_t end = end_of_line();
        if (end == size) {
            return std::nullopt;
        }
        std::string_view line(base + pos, end - pos);
        pos = end + 1;
        ++line_no;
        // CRLF, or CRs a Windows tool doubled: a CR at the end is never content, and the
        // writer could not give it back (found by tests/fuzz/rgbe_fuzz). CRs inside a line are
        // kept, as Radiance keeps them.
        while (!line.empty() && line.back() == '\r') {
            line.remove_suffix(1);
        }
        return line;
    }

    // Offset of the LF ending the line at pos, or size if there is none.
    size_t end_of_line() const {
        const void* nl = pos < size ? std::memchr(base + pos, '\n', size - pos) : nullptr;
        return nl == nullptr ? size : static_cast<size_t>(static_cast<const char*>(nl) - base);
    }
};

// Parses exactly `n` numbers > 0 from the value of `key` (the fault names both).
Result<void> parse_positive(std::string_view key, std::string_view value, double* v, int n) {
    if (rgbe_detail::parse_doubles(value, v, n) &&
        std::all_of(v, v + n, [](double x) { return x > 0; })) {
        return {};
    }
    return make_error(ErrorCode::kCorruptData,
                      "",
                      "bad " + std::string(key) + " value '" + std::string(value.substr(0, 80)) +
                          "' (need " + (n == 1 ? "a number" : "three numbers") + " > 0)");
}

// One handler per variable the reader interprets: the whole line, its value after '=', and
// the header to update. Radiance multiplies repeated EXPOSURE, COLORCORR and PIXASPECT lines.
using VariableParser = Result<void> (*)(std::string_view line, std::string_view value, Header*);

Result<void> parse_format(std::string_view, std::string_view value, Header* h) {
    // A value is one word; Radiance ignores what follows it.
    const std::string_view fmt =
        value.substr(0, std::min(value.find_first_of(" \t"), value.size()));
    if (fmt == kFormatRgbe || fmt == kFormatXyze) {
        h->xyze = fmt == kFormatXyze;
        return {};
    }
    return make_error(ErrorCode::kUnsupported,
                      "",
                      "unknown FORMAT '" + std::string(fmt.substr(0, 80)) + "' (expected " +
                          std::string(kFormatRgbe) + " or " + std::string(kFormatXyze) + ")");
}

Result<void> parse_exposure(std::string_view, std::string_view value, Header* h) {
    double v = 0;
    HDR_RETURN_IF_ERROR(parse_positive("EXPOSURE", value, &v, 1));
    h->exposure *= v;
    h->has_exposure = true;
    return {};
}

Result<void> parse_colorcorr(std::string_view, std::string_view value, Header* h) {
    double v[3];
    HDR_RETURN_IF_ERROR(parse_positive("COLORCORR", value, v, 3));
    for (int i = 0; i < 3; ++i) {
        h->colorcorr[i] *= v[i];
    }
    h->has_colorcorr = true;
    return {};
}

Result<void> parse_primaries(std::string_view line, std::string_view value, Header* h) {
    double v[8], m[9];
    if (rgbe_detail::parse_doubles(value, v, 8) && rgbe_detail::xyz_to_rgb_matrix(v, m)) {
        std::copy(v, v + 8, h->primaries);
        h->has_primaries = true;
    } else {
        // Degenerate (Photoshop writes all zeros): keep the line, do not use it.
        h->lines.emplace_back(line);
    }
    return {};
}

Result<void> parse_pixaspect(std::string_view, std::string_view value, Header* h) {
    double v = 0;
    HDR_RETURN_IF_ERROR(parse_positive("PIXASPECT", value, &v, 1));
    h->pixaspect *= v;
    h->has_pixaspect = true;
    return {};
}

Result<void> parse_view(std::string_view, std::string_view value, Header* h) {
    if (!value.empty()) {
        if (!h->view.empty()) {
            h->view += ' ';
        }
        h->view += value;
    }
    return {};
}

Result<void> parse_software(std::string_view, std::string_view value, Header* h) {
    if (h->has_software) {
        h->lines.push_back("SOFTWARE=" + h->software);
    }
    h->software = std::string(value);
    h->has_software = true;
    return {};
}

constexpr std::pair<std::string_view, VariableParser> kVariables[] = {
    {"FORMAT", parse_format},
    {"EXPOSURE", parse_exposure},
    {"COLORCORR", parse_colorcorr},
    {"PRIMARIES", parse_primaries},
    {"PIXASPECT", parse_pixaspect},
    {"VIEW", parse_view},
    {"SOFTWARE", parse_software},
};

// One variable line: a variable the reader interprets goes to its parser, any other line
// (history, comments, GAMMA=, ...) is kept verbatim.
Result<void> parse_variable(std::string_view line, Header* h) {
    for (const auto& [key, parse] : kVariables) {
        if (std::optional<std::string_view> value = rgbe_detail::match_key(line, key)) {
            return parse(line, *value, h);
        }
    }
    h->lines.emplace_back(line);
    return {};
}

// Reads the lines up to the empty one that ends the header; returns whether it was found.
Result<bool> parse_variables(HeaderLines* lines, const std::string& name, Header* h) {
    while (std::optional<std::string_view> line = lines->next()) {
        if (line->empty()) {
            return true;
        }
        if (lines->line_no == 1 && line->substr(0, 2) == "#?") {
            continue;  // program type (RADIANCE, RGBE, ...): any is fine
        }
        if (Result<void> r = parse_variable(*line, h); !r.ok()) {
            return make_error(
                r.error().code,
                name,
                "header line " + std::to_string(lines->line_no) + ": " + r.error().message);
        }
    }
    return false;
}

// Products of many lines can leave the float range; such a file cannot be meant. An XYZE
// file's exposure is returned as 179 times its own (pixel_transform), so that product must be
// in the range too, or the picture read could not be written back as a file we read
// (rgbe_fuzz: EXPOSURE 1e29 in an XYZE file).
Result<void> check_products(const Header& h, const std::string& name) {
    using rgbe_detail::plausible_header_product;
    if (!plausible_header_product(h.exposure) || !plausible_header_product(h.pixaspect) ||
        !plausible_header_product(h.colorcorr[0]) || !plausible_header_product(h.colorcorr[1]) ||
        !plausible_header_product(h.colorcorr[2]) ||
        (h.xyze && !plausible_header_product(h.exposure * hdr::kWhiteEfficacy))) {
        return make_error(ErrorCode::kCorruptData,
                          name,
                          "implausible EXPOSURE, COLORCORR or PIXASPECT product (outside "
                          "1e-30 .. 1e30" +
                              std::string(h.xyze ? ", for XYZE 179 times EXPOSURE too" : "") + ")");
    }
    return {};
}

// The resolution string after the header's empty line; the pixel data starts after its LF.
Result<void> parse_resolution_line(const HeaderLines& lines, const std::string& name, Header* h) {
    const size_t end = lines.end_of_line();
    if (end == lines.size) {
        return make_error(ErrorCode::kCorruptData,
                          name,
                          lines.pos == lines.size ? "truncated: no resolution line after the header"
                                                  : "truncated: unterminated resolution line");
    }
    std::string why;
    auto res = rgbe_detail::parse_resolution(
        std::string_view(lines.base + lines.pos, end - lines.pos), &why);
    if (!res) {
        return make_error(ErrorCode::kCorruptData, name, why);
    }
    h->res = *res;
    h->data_offset = end + 1;
    return {};
}

// The header in the format's order: the first bytes, the variable lines (after an optional
// "#?PROGRAM" line) up to an empty line, then the resolution string.
Result<Header> parse_header(std::span<const uint8_t> bytes, const std::string& name) {
    HDR_RETURN_IF_ERROR(check_signature(bytes, name));
    HeaderLines lines{reinterpret_cast<const char*>(bytes.data()), bytes.size()};
    Header h;
    HDR_ASSIGN_OR_RETURN(const bool ended, parse_variables(&lines, name, &h));
    HDR_RETURN_IF_ERROR(check_products(h, name));
    if (!ended) {
        return make_error(ErrorCode::kCorruptData,
                          name,
                          "missing header end (no empty line after " +
                              std::to_string(lines.line_no) + " header lines)");
    }
    HDR_RETURN_IF_ERROR(parse_resolution_line(lines, name, &h));
    return h;
}

// ---------------------------------------------------------------------------------------------
// Scanlines. Pass 1 (sequential, no allocation per pixel) walks every scanline exactly as
// Radiance's reader would, validating it and recording where it starts; only then is the image
// allocated, and pass 2 decodes the scanlines in parallel.

enum class ScanKind : uint8_t { kNewRle, kOld };

// Radiance's choice per scanline (freadcolrs): a width in 8..32767 whose first bytes are
// 2, 2, hi, lo with hi < 128 is new-style RLE; anything else (including a first pixel that
// starts with 2 but is not such a marker) is read as flat/old-style data.
bool starts_new_rle(const uint8_t* p, const uint8_t* end, int len) {
    return len >= kMinRleWidth && len <= kMaxRleWidth && end - p >= 4 && p[0] == 2 && p[1] == 2 &&
           (p[2] & 0x80) == 0;
}

// Validates a new-style RLE scanline (starts_new_rle) at p: the 4-byte marker stating the
// length, then per channel runs (128 + n, value) and literals (n, n bytes). On success sets
// *next past it. Returns an empty string or the fault.
std::string scan_new_rle(const uint8_t* p, const uint8_t* end, int len, const uint8_t** next) {
    const int stated = (p[2] << 8) | p[3];
    if (stated != len) {
        return "RLE scanline length " + std::to_string(stated) + " disagrees with the " +
               "scanline length " + std::to_string(len);
    }
    p += 4;
    for (int c = 0; c < 4; ++c) {
        int j = 0;
        while (j < len) {
            if (p >= end) {
                return "truncated (file ends inside the scanline)";
            }
            const int code = *p++;
            if (code > 128) {
                const int n = code & 127;
                if (n > len - j) {
                    return "RLE run overruns the scanline";
                }
                if (p >= end) {
                    return "truncated (file ends inside the scanline)";
                }
                ++p;
                j += n;
            } else {
                if (code == 0) {
                    return "zero-length RLE run";
                }
                if (code > len - j) {
                    return "RLE run overruns the scanline";
                }
                if (end - p < code) {
                    return "truncated (file ends inside the scanline)";
                }
                p += code;
                j += code;
            }
        }
    }
    *next = p;
    return {};
}

// Validates a flat or old-style RLE scanline at p: 4-byte pixels; (1, 1, 1, n) repeats the
// previous pixel n << shift times, shift growing by 8 with each consecutive marker
// (oldreadcolrs). On success sets *next past it. Returns an empty string or the fault.
std::string scan_old(const uint8_t* p, const uint8_t* end, int len, const uint8_t** next) {
    int64_t j = 0;
    int shift = 0;
    while (j < len) {
        if (end - p < 4) {
            return "truncated (file ends inside the scanline)";
        }
        if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
            if (j == 0) {
                return "old-style RLE repeat marker before any pixel";
            }
            if (p[3] != 0) {
                if (shift >= 32) {
                    return "old-style RLE run overruns the scanline";
                }
                const int64_t count = int64_t{p[3]} << shift;
                if (count > len - j) {
                    return "old-style RLE run overruns the scanline";
                }
                j += count;
            }
            shift += 8;
        } else {
            ++j;
            shift = 0;
        }
        p += 4;
    }
    *next = p;
    return {};
}

// Decodes a validated new-style RLE scanline into four planes of `len` bytes (R, G, B, E).
// Runs are memset, literals memcpy: no per-byte branch.
bool decode_new_rle(const uint8_t* p, const uint8_t* end, int len, uint8_t* planes) {
    p += 4;
    for (int c = 0; c < 4; ++c) {
        uint8_t* dst = planes + static_cast<size_t>(c) * len;
        int j = 0;
        while (j < len) {
            if (p >= end) {
                return false;
            }
            const int code = *p++;
            if (code > 128) {
                const int n = code & 127;
                if (n > len - j || p >= end) {
                    return false;
                }
                std::memset(dst + j, *p++, static_cast<size_t>(n));
                j += n;
            } else {
                if (code == 0 || code > len - j || end - p < code) {
                    return false;
                }
                std::memcpy(dst + j, p, static_cast<size_t>(code));
                p += code;
                j += code;
            }
        }
    }
    return true;
}

// Decodes a validated flat/old-style scanline into interleaved RGBE (4 * len bytes).
bool decode_old(const uint8_t* p, const uint8_t* end, int len, uint8_t* out) {
    int64_t j = 0;
    int shift = 0;
    while (j < len) {
        if (end - p < 4) {
            return false;
        }
        if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
            if (j == 0) {
                return false;
            }
            if (p[3] != 0) {
                if (shift >= 32) {
                    return false;
                }
                const int64_t count = int64_t{p[3]} << shift;
                if (count > len - j) {
                    return false;
                }
                uint8_t* prev = out + 4 * (j - 1);
                for (int64_t k = 0; k < count; ++k) {
                    std::memcpy(out + 4 * (j + k), prev, 4);
                }
                j += count;
            }
            shift += 8;
        } else {
            std::memcpy(out + 4 * j, p, 4);
            ++j;
            shift = 0;
        }
        p += 4;
    }
    return true;
}

// Where each scanline starts (and, at index count, where the last one ends) and how it is coded.
struct ScanTable {
    std::vector<const uint8_t*> starts;
    std::vector<ScanKind> kinds;
};

// Pass 1: validates every scanline, in file order, and records where it starts.
Result<ScanTable> scan_scanlines(std::span<const uint8_t> bytes,
                                 const Header& h,
                                 const std::string& name) {
    const Resolution& res = h.res;
    const int nscan = res.scanline_count();
    const int len = res.scanline_length();
    const uint8_t* data = bytes.data() + h.data_offset;
    const uint8_t* end = bytes.data() + bytes.size();
    const size_t avail = static_cast<size_t>(end - data);
    // Every scanline holds at least one 4-byte unit (a pixel or an RLE marker): reject an
    // absurd resolution before allocating even the scanline table.
    if (static_cast<uint64_t>(nscan) * 4 > avail) {
        return make_error(ErrorCode::kCorruptData,
                          name,
                          "truncated: resolution " + std::to_string(res.width) + "x" +
                              std::to_string(res.height) + " needs at least " +
                              std::to_string(static_cast<uint64_t>(nscan) * 4) +
                              " bytes of pixel data, the file has " + std::to_string(avail));
    }
    ScanTable t;
    t.starts.resize(static_cast<size_t>(nscan) + 1);
    t.kinds.resize(static_cast<size_t>(nscan));
    const uint8_t* p = data;
    for (int s = 0; s < nscan; ++s) {
        t.starts[s] = p;
        const bool rle = starts_new_rle(p, end, len);
        t.kinds[s] = rle ? ScanKind::kNewRle : ScanKind::kOld;
        std::string fault = rle ? scan_new_rle(p, end, len, &p) : scan_old(p, end, len, &p);
        if (!fault.empty()) {
            return make_error(
                ErrorCode::kCorruptData,
                name,
                "scanline " + std::to_string(s) + " of " + std::to_string(nscan) + ": " + fault);
        }
    }
    t.starts[nscan] = p;
    return t;
}

// Where the pixels of one scanline go in the displayed image: dst + p * step floats.
struct Placement {
    float* dst;
    std::ptrdiff_t step;
};

Placement place_scanline(Image& im, const Resolution& res, int s) {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    rgbe_detail::scanline_to_display(res, s, 0, &x0, &y0);
    const int len = res.scanline_length();
    rgbe_detail::scanline_to_display(res, s, len > 1 ? 1 : 0, &x1, &y1);
    const std::ptrdiff_t step =
        len > 1 ? (static_cast<std::ptrdiff_t>(y1 - y0) * im.width() + (x1 - x0)) * 3 : 3;
    return {im.pixel(x0, y0), step};
}

// One mantissa step per exponent with EXPOSURE divided out: channel = (M + 0.5) * scale[E].
// In float while the step is a normal float (its relative error 2^-24, so the channel is the
// correctly rounded value within one float step); for the exponents where it would be a
// subnormal float (a small E with a large EXPOSURE: 2^(E - 136) / 1e6) the float step keeps
// only a few bits (rgbe_fuzz found a channel 2.3 % off, 8.35e-43 re-read as 8.16e-43 at
// EXPOSURE 1023726), so there the product is formed in double and rounded once. With
// EXPOSURE = 1 every step is an exact power of two (decode_scale_table) and the double path
// is never taken.
struct DecodeScale {
    std::array<float, 256> f{};
    std::array<double, 256> d{};
    int first_float = 0;  // exponents >= this use f

    DecodeScale() = default;

    explicit DecodeScale(double inv_exposure) {
        const auto& unit = rgbe_detail::decode_scale_table();
        for (int e = 0; e < 256; ++e) {
            d[e] = e == 0 ? 0.0 : std::ldexp(1.0, e - 136) * inv_exposure;
            f[e] = inv_exposure == 1.0 ? unit[e] : static_cast<float>(d[e]);
        }
        if (inv_exposure != 1.0) {
            first_float = 1;
            while (first_float < 256 && f[first_float] < std::numeric_limits<float>::min()) {
                ++first_float;
            }
        }
    }

    void put(uint8_t r, uint8_t g, uint8_t b, uint8_t e, float* out) const {
        if (e >= first_float) {
            const float s = f[e];
            out[0] = (static_cast<float>(r) + 0.5f) * s;
            out[1] = (static_cast<float>(g) + 0.5f) * s;
            out[2] = (static_cast<float>(b) + 0.5f) * s;
        } else {
            const double s = d[e];
            out[0] = static_cast<float>((r + 0.5) * s);
            out[1] = static_cast<float>((g + 0.5) * s);
            out[2] = static_cast<float>((b + 0.5) * s);
        }
    }
};

// Planes -> floats: channel = (M + 0.5) * scale[E] (scale already holds 1 / exposure).
void convert_planes(const uint8_t* planes, int len, const DecodeScale& scale, Placement pl) {
    const uint8_t* r = planes;
    const uint8_t* g = planes + len;
    const uint8_t* b = planes + 2 * static_cast<size_t>(len);
    const uint8_t* e = planes + 3 * static_cast<size_t>(len);
    if (pl.step == 3) {
        float* d = pl.dst;
        for (int p = 0; p < len; ++p) {
            scale.put(r[p], g[p], b[p], e[p], d + 3 * p);
        }
        return;
    }
    for (int p = 0; p < len; ++p) {
        scale.put(r[p], g[p], b[p], e[p], pl.dst + p * pl.step);
    }
}

void convert_interleaved(const uint8_t* px, int len, const DecodeScale& scale, Placement pl) {
    for (int p = 0; p < len; ++p) {
        const uint8_t* q = px + 4 * static_cast<size_t>(p);
        scale.put(q[0], q[1], q[2], q[3], pl.dst + p * pl.step);
    }
}

// XYZ -> RGB for one scanline, then Radiance's lower gamut clip (clipgamut with
// CGAMUT_LOWER, as ra_xyze applies after its transform): a colour with a negative channel is
// desaturated towards the grey of equal brightness until that channel is 0; a colour of
// negative brightness becomes black. Brightness uses Radiance's bright() weights, the Y row of
// the standard primaries' RGB -> XYZ matrix, whatever the output primaries.
void xyz_to_rgb_scanline(const double* m, const double* bright, int len, Placement pl) {
    for (int p = 0; p < len; ++p) {
        float* d = pl.dst + p * pl.step;
        const double x = d[0], y = d[1], z = d[2];
        double c[3];
        for (int i = 0; i < 3; ++i) {
            c[i] = m[3 * i] * x + m[3 * i + 1] * y + m[3 * i + 2] * z;
        }
        const double brt = bright[0] * c[0] + bright[1] * c[1] + bright[2] * c[2];
        if (brt < 0) {
            c[0] = c[1] = c[2] = 0;
        } else {
            double vv = 1.0;
            bool clip = false;
            for (int i = 0; i < 3; ++i) {
                if (c[i] < 0) {
                    vv = std::min(vv, -brt / (c[i] - brt));
                    clip = true;
                }
            }
            if (clip) {
                for (int i = 0; i < 3; ++i) {
                    c[i] = std::max(0.0, vv * c[i] + (1.0 - vv) * brt);
                }
            }
        }
        d[0] = static_cast<float>(c[0]);
        d[1] = static_cast<float>(c[1]);
        d[2] = static_cast<float>(c[2]);
    }
}

// ---------------------------------------------------------------------------------------------
// From codes to radiance: the decode table with EXPOSURE divided out, or for XYZE the matrix.

struct PixelTransform {
    DecodeScale scale;  // channel = (M + 0.5) * scale[E]
    bool xyze = false;
    double xyz_m[9] = {};   // XYZE: XYZ -> RGB with exposure and 179 lm/W divided out
    double bright[3] = {};  // XYZE: Radiance's bright() weights for the gamut clip
    const double* primaries = rgbe_detail::kStdPrimaries;  // of the returned RGB
    double meta_exposure = 1.0;                            // kMetaExposure of the result
};

Result<PixelTransform> pixel_transform(const Header& h, const std::string& name) {
    PixelTransform t;
    t.xyze = h.xyze;
    t.primaries = h.has_primaries ? h.primaries : rgbe_detail::kStdPrimaries;
    t.meta_exposure = h.exposure;
    if (!h.xyze) {
        t.scale = DecodeScale(1.0 / h.exposure);
        return t;
    }
    t.scale = DecodeScale(1.0);
    // XYZE: decoded unscaled, then one matrix does exposure, 179 lm/W and XYZ -> RGB.
    // Radiance's XYZE pixels are photometric (Y in cd/m2) while its RGB pixels are
    // radiometric (W/sr/m2, luminance = 179 * bright(rgb)); 179 lm/W is the efficacy
    // of its equal-energy white (WHTEFFICACY). `ra_xyze -r` without -o applies only the
    // matrix, so its output pixels are still luminance-scaled, and it records that by
    // writing EXPOSURE=179 into the header; with -o it divides by 179 (and the input
    // EXPOSURE) itself. Either way, reading its output with EXPOSURE divided out gives
    // M * XYZ / (179 * exposure), which is what we return; kMetaExposure becomes
    // 179 * exposure, exactly what we would read from the `ra_xyze -r` output file.
    t.meta_exposure = h.exposure * hdr::kWhiteEfficacy;
    if (!rgbe_detail::xyz_to_rgb_matrix(t.primaries, t.xyz_m)) {
        return make_error(ErrorCode::kInternal, name, "degenerate primaries");
    }
    for (double& v : t.xyz_m) {
        v /= t.meta_exposure;
    }
    double std_m[9];
    // Radiance's bright(): Y row of the standard RGB -> XYZ matrix (white E, no WB).
    rgbe_detail::xyz_to_rgb_matrix(rgbe_detail::kStdPrimaries, std_m);
    Eigen::Matrix3d sm;
    sm << std_m[0], std_m[1], std_m[2], std_m[3], std_m[4], std_m[5], std_m[6], std_m[7], std_m[8];
    const Eigen::Matrix3d to_xyz = sm.inverse();
    for (int i = 0; i < 3; ++i) {
        t.bright[i] = to_xyz(1, i);
    }
    return t;
}

// Pass 2: decodes the validated scanlines in parallel into `image`; false if a scanline does
// not decode as pass 1 validated it (which would be a bug).
bool decode_scanlines(const ScanTable& table,
                      const PixelTransform& t,
                      const Resolution& res,
                      Image& image) {
    const int nscan = res.scanline_count();
    const int len = res.scanline_length();
    std::atomic<bool> inconsistent{false};
    tbb::parallel_for(tbb::blocked_range<int>(0, nscan, 8), [&](const tbb::blocked_range<int>& r) {
        std::vector<uint8_t> buf(4 * static_cast<size_t>(len));
        for (int s = r.begin(); s != r.end(); ++s) {
            const Placement pl = place_scanline(image, res, s);
            if (table.kinds[s] == ScanKind::kNewRle) {
                if (!decode_new_rle(table.starts[s], table.starts[s + 1], len, buf.data())) {
                    inconsistent = true;
                    return;
                }
                convert_planes(buf.data(), len, t.scale, pl);
            } else {
                if (!decode_old(table.starts[s], table.starts[s + 1], len, buf.data())) {
                    inconsistent = true;
                    return;
                }
                convert_interleaved(buf.data(), len, t.scale, pl);
            }
            if (t.xyze) {
                xyz_to_rgb_scanline(t.xyz_m, t.bright, len, pl);
            }
        }
    });
    return !inconsistent;
}

// The header's variables as metadata (hdr/core/metadata.h), as rgbe.h describes.
void set_metadata(const Header& h, const PixelTransform& t, Metadata* md) {
    for (const std::string& line : h.lines) {
        md->add(kMetaHeaderLine, line);
    }
    if (h.has_software) {
        md->set(kMetaSoftware, h.software);
    }
    if (h.has_exposure || h.xyze) {
        md->set(kMetaExposure, rgbe_detail::format_double(t.meta_exposure));
    }
    if (h.has_colorcorr) {
        md->set(kMetaColorCorr,
                rgbe_detail::format_double(h.colorcorr[0]) + " " +
                    rgbe_detail::format_double(h.colorcorr[1]) + " " +
                    rgbe_detail::format_double(h.colorcorr[2]));
    }
    if (h.has_primaries || h.xyze) {
        md->set(kMetaPrimaries, rgbe_detail::primaries_text(t.primaries));
    }
    if (h.has_pixaspect) {
        md->set(kMetaPixAspect, rgbe_detail::format_double(h.pixaspect));
    }
    if (!h.view.empty()) {
        md->set(kMetaView, h.view);
    }
}

// One read() of up to `size` bytes into `dst`, retried when a signal interrupts it: the
// count read (0 at the end of the file).
Result<size_t> read_some(int fd, uint8_t* dst, size_t size, const std::string& path) {
    for (;;) {
        const ssize_t n = ::read(fd, dst, size);
        if (n >= 0) {
            return static_cast<size_t>(n);
        }
        if (errno != EINTR) {
            return make_error(
                ErrorCode::kIoError, path, std::string("read failed: ") + std::strerror(errno));
        }
    }
}

// The whole of a file that mmap cannot map (a pipe, an empty file), by read().
Result<std::vector<uint8_t>> read_all(int fd, const std::string& path) {
    std::vector<uint8_t> buf;
    uint8_t chunk[1 << 16];
    for (;;) {
        HDR_ASSIGN_OR_RETURN(const size_t n, read_some(fd, chunk, sizeof(chunk), path));
        if (n == 0) {
            return buf;
        }
        buf.insert(buf.end(), chunk, chunk + n);
    }
}

}  // namespace

Result<Image> decode_rgbe(std::span<const uint8_t> bytes,
                          const std::string& name,
                          const RgbeReadOptions& options) {
    HDR_ASSIGN_OR_RETURN(const Header h, parse_header(bytes, name));
    const Resolution& res = h.res;
    HDR_ASSIGN_OR_RETURN(const ScanTable table, scan_scanlines(bytes, h, name));
    const uint64_t pixels = static_cast<uint64_t>(res.width) * static_cast<uint64_t>(res.height);
    if (pixels > options.max_pixels) {
        return make_error(ErrorCode::kUnsupported,
                          name,
                          "image " + std::to_string(res.width) + "x" + std::to_string(res.height) +
                              " exceeds the limit of " + std::to_string(options.max_pixels) +
                              " pixels");
    }
    HDR_ASSIGN_OR_RETURN(const PixelTransform t, pixel_transform(h, name));
    Image image(res.width, res.height, 3);
    if (!decode_scanlines(table, t, res, image)) {
        return make_error(ErrorCode::kInternal, name, "RGBE decoder passes disagree");
    }
    set_metadata(h, t, &image.metadata());
    return image;
}

Result<Image> read_rgbe(const std::string& path, const RgbeReadOptions& options) {
    // The whole file in one go: mmap with MAP_POPULATE maps the page-cache pages in a single
    // call (no copy, no per-page faults, which are costly on virtual machines); fall back to
    // one read() where mmap is not possible (pipes, empty files).
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot open: ") + std::strerror(errno));
    }

    struct stat st {};

    if (::fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot stat: ") + std::strerror(err));
    }
    if (S_ISDIR(st.st_mode)) {
        ::close(fd);
        return make_error(ErrorCode::kIoError, path, "is a directory");
    }
    const size_t size = static_cast<size_t>(st.st_size);
    if (S_ISREG(st.st_mode) && size > 0) {
        void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (map != MAP_FAILED) {
            ::close(fd);
            ::madvise(map, size, MADV_SEQUENTIAL);
            auto result = decode_rgbe(
                std::span<const uint8_t>(static_cast<const uint8_t*>(map), size), path, options);
            ::munmap(map, size);
            return result;
        }
    }
    Result<std::vector<uint8_t>> bytes = read_all(fd, path);
    ::close(fd);
    HDR_ASSIGN_OR_RETURN(const std::vector<uint8_t> buf, std::move(bytes));
    return decode_rgbe(std::span<const uint8_t>(buf.data(), buf.size()), path, options);
}

// ---------------------------------------------------------------------------------------------
// RgbeRowReader (hdr/io/rgbe_rows.h): the same header parser, scanline validation and decode
// as read_rgbe, over a read() buffer instead of the whole file.

struct RgbeRowReader::Impl {
    std::string path;
    int fd = -1;
    Header header;
    PixelTransform transform;
    Metadata metadata;
    std::vector<uint8_t> buf;  // file bytes [file_pos - filled, file_pos) of which [begin, filled)
    size_t begin = 0;          // unconsumed
    size_t filled = 0;
    bool eof = false;
    int row = 0;
    std::vector<uint8_t> scan;  // one decoded scanline (planes or interleaved RGBE)

    ~Impl() {
        if (fd >= 0) {
            ::close(fd);
        }
    }

    // Reads until `need` unconsumed bytes are buffered or the file ends.
    Result<void> fill(size_t need) {
        if (filled - begin >= need || eof) {
            return {};
        }
        if (begin > 0) {
            std::memmove(buf.data(), buf.data() + begin, filled - begin);
            filled -= begin;
            begin = 0;
        }
        if (buf.size() < need) {
            buf.resize(need);
        }
        while (filled < buf.size()) {
            HDR_ASSIGN_OR_RETURN(const size_t n,
                                 read_some(fd, buf.data() + filled, buf.size() - filled, path));
            if (n == 0) {
                eof = true;
                break;
            }
            filled += n;
        }
        return {};
    }
};

namespace {

// A valid scanline of `len` pixels takes at most 2 bytes per pixel and channel (new-style RLE
// literals of one byte) plus its marker, or 4 bytes per pixel (flat, old-style RLE).
size_t max_scanline_bytes(int len) {
    return 8 * static_cast<size_t>(len) + 4 + 4 * 4;
}

constexpr size_t kRowReadBuffer = size_t{1} << 20;

}  // namespace

RgbeRowReader::RgbeRowReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RgbeRowReader::RgbeRowReader(RgbeRowReader&&) noexcept = default;
RgbeRowReader& RgbeRowReader::operator=(RgbeRowReader&&) noexcept = default;
RgbeRowReader::~RgbeRowReader() = default;

Result<RgbeRowReader> RgbeRowReader::open(const std::string& path) {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (impl->fd < 0) {
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot open: ") + std::strerror(errno));
    }

    struct stat st {};

    if (::fstat(impl->fd, &st) == 0 && S_ISDIR(st.st_mode)) {
        return make_error(ErrorCode::kIoError, path, "is a directory");
    }
    // The header has no length limit: parse growing prefixes until it parses or the file ends.
    impl->buf.resize(kRowReadBuffer);
    for (size_t want = size_t{64} << 10;; want *= 2) {
        HDR_RETURN_IF_ERROR(impl->fill(want));
        auto h = parse_header(std::span<const uint8_t>(impl->buf.data(), impl->filled), path);
        if (h.ok()) {
            impl->header = *h;
            break;
        }
        if (impl->eof) {
            return h.error();
        }
    }
    const Resolution& res = impl->header.res;
    if (!res.y_major || !res.y_decreasing) {
        return make_error(ErrorCode::kUnsupported,
                          path,
                          "scanlines are not rows stored top first (-Y N +X M or -Y N -X M): "
                          "read the whole picture instead");
    }
    HDR_ASSIGN_OR_RETURN(impl->transform, pixel_transform(impl->header, path));
    set_metadata(impl->header, impl->transform, &impl->metadata);
    impl->begin = impl->header.data_offset;
    impl->scan.resize(4 * static_cast<size_t>(res.width));
    return RgbeRowReader(std::move(impl));
}

int RgbeRowReader::width() const {
    return impl_->header.res.width;
}

int RgbeRowReader::height() const {
    return impl_->header.res.height;
}

const Metadata& RgbeRowReader::metadata() const {
    return impl_->metadata;
}

int RgbeRowReader::next_row() const {
    return impl_->row;
}

Result<void> RgbeRowReader::read_rows(std::span<float> rows) {
    Impl& m = *impl_;
    const Resolution& res = m.header.res;
    const int len = res.width;
    const size_t row_values = 3 * static_cast<size_t>(len);
    HDR_CHECK(rows.size() % row_values == 0 &&
              m.row + static_cast<int64_t>(rows.size() / row_values) <= res.height)
        << "read_rows past the last row";
    const int n = static_cast<int>(rows.size() / row_values);
    const int nscan = res.scanline_count();
    for (int k = 0; k < n; ++k, ++m.row) {
        HDR_RETURN_IF_ERROR(m.fill(max_scanline_bytes(len)));
        const uint8_t* p = m.buf.data() + m.begin;
        const uint8_t* end = m.buf.data() + m.filled;
        const bool rle = starts_new_rle(p, end, len);
        const uint8_t* next = p;
        std::string fault = rle ? scan_new_rle(p, end, len, &next) : scan_old(p, end, len, &next);
        if (!fault.empty()) {
            return make_error(ErrorCode::kCorruptData,
                              m.path,
                              "scanline " + std::to_string(m.row) + " of " + std::to_string(nscan) +
                                  ": " + fault);
        }
        float* row = rows.data() + static_cast<size_t>(k) * row_values;
        // -X: the scanline runs right to left (read_rgbe's place_scanline).
        const Placement pl =
            res.x_decreasing ? Placement{row + row_values - 3, -3} : Placement{row, 3};
        const bool ok = rle ? decode_new_rle(p, next, len, m.scan.data())
                            : decode_old(p, next, len, m.scan.data());
        if (!ok) {
            return make_error(ErrorCode::kInternal, m.path, "RGBE decoder passes disagree");
        }
        if (rle) {
            convert_planes(m.scan.data(), len, m.transform.scale, pl);
        } else {
            convert_interleaved(m.scan.data(), len, m.transform.scale, pl);
        }
        if (m.transform.xyze) {
            xyz_to_rgb_scanline(m.transform.xyz_m, m.transform.bright, len, pl);
        }
        m.begin += static_cast<size_t>(next - p);
    }
    return {};
}

Result<void> RgbeRowReader::rewind() {
    Impl& m = *impl_;
    if (::lseek(m.fd, static_cast<off_t>(m.header.data_offset), SEEK_SET) < 0) {
        return make_error(
            ErrorCode::kIoError, m.path, std::string("cannot seek: ") + std::strerror(errno));
    }
    m.begin = m.filled = 0;
    m.eof = false;
    m.row = 0;
    return {};
}

}  // namespace hdr::io
