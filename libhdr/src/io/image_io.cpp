// SPDX-License-Identifier: MIT
#include "hdr/io/image_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string_view>
#include <utility>

#include "hdr/io/exr.h"
#include "hdr/io/ldr.h"
#include "hdr/io/pfm.h"
#include "hdr/io/rgbe.h"

#include "io/file_checks_impl.h"
#include "io/image_read_impl.h"
#include "io/sniff_impl.h"
#include "io/value_scan_impl.h"

namespace hdr::io {
namespace {

constexpr std::array<std::pair<std::string_view, FileFormat>, 10> kExtensions = {{
    {".hdr", FileFormat::kRgbe},
    {".pic", FileFormat::kRgbe},
    {".rgbe", FileFormat::kRgbe},
    {".exr", FileFormat::kExr},
    {".pfm", FileFormat::kPfm},
    {".png", FileFormat::kPng},
    {".jpg", FileFormat::kJpeg},
    {".jpeg", FileFormat::kJpeg},
    {".tif", FileFormat::kTiff},
    {".tiff", FileFormat::kTiff},
}};

constexpr std::array<std::pair<std::string_view, ExrCompression>, 10> kCompressions = {{
    {"none", ExrCompression::kNone},
    {"rle", ExrCompression::kRle},
    {"zips", ExrCompression::kZips},
    {"zip", ExrCompression::kZip},
    {"piz", ExrCompression::kPiz},
    {"pxr24", ExrCompression::kPxr24},
    {"b44", ExrCompression::kB44},
    {"b44a", ExrCompression::kB44a},
    {"dwaa", ExrCompression::kDwaa},
    {"dwab", ExrCompression::kDwab},
}};

std::string known_extensions() {
    std::string s;
    for (const auto& [ext, format] : kExtensions) {
        s += s.empty() ? "" : " ";
        s += std::string(ext);
    }
    return s;
}

/// Formats whose files always begin with a fixed signature (RGBE's "#?" line is optional).
bool has_mandatory_signature(FileFormat f) {
    return f != FileFormat::kRgbe;
}

/// Copies `image` without its alpha channel (4 -> 3), or with grey replicated (1 -> 3), for
/// targets that hold RGB only. Metadata is kept.
Image to_rgb(const Image& image) {
    Image out(image.width(), image.height(), 3);
    const std::span<const float> src = image.data();
    const std::span<float> dst = out.data();
    const int c = image.channels();
    for (size_t i = 0; i < image.pixel_count(); ++i) {
        for (int k = 0; k < 3; ++k) {
            dst[i * 3 + k] = src[i * c + (c == 1 ? 0 : k)];
        }
    }
    out.metadata() = image.metadata();
    return out;
}

std::string plural(size_t n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

/// The report of a non-EXR write of `image` (as it goes to the encoder: RGB for RGBE) in
/// `format`, from one scan of its values (WriteReport lists what each format does).
WriteReport limits_report(FileFormat format, const Image& image, int source_channels) {
    WriteReport rep;
    rep.format = format;
    const bool ldr =
        format == FileFormat::kPng || format == FileFormat::kJpeg || format == FileFormat::kTiff;
    // LDR clamps above 1 (the next float after 1.0f is the first value clamped). RGBE counts
    // per pixel, and its values in the same pass.
    const float hi = ldr ? std::nextafter(1.0f, 2.0f) : std::numeric_limits<float>::max();
    const float gain = static_cast<float>(image.metadata().get_double(kMetaExposure).value_or(1.0));
    const detail::RgbeScan px =
        format == FileFormat::kRgbe ? detail::scan_rgbe(image, gain) : detail::RgbeScan{};
    const detail::ValueScan scan =
        format == FileFormat::kRgbe ? px.values : detail::scan_values(image, hi, 0.0f);
    rep.max_finite = scan.max_finite;
    rep.nonfinite = scan.nonfinite();
    std::vector<std::string>& notes = rep.notes;
    if (source_channels == 4 && image.channels() == 3) {
        notes.push_back(std::string("alpha channel dropped (") + to_string(format) +
                        " holds no alpha)");
    }
    if (format == FileFormat::kRgbe) {
        rep.clamped = px.clamped;
        rep.flushed = px.flushed;
        rep.negative = scan.negative;
        if (px.clamped > 0) {
            notes.push_back(plural(px.clamped, "pixel") +
                            " at or beyond RGBE's largest value, 2^127 (1.7e38; +inf "
                            "included), clamped to it");
        }
        if (px.flushed > 0) {
            notes.push_back(plural(px.flushed, "pixel") +
                            " below RGBE's smallest value, 2^-128 (2.9e-39), written black");
        }
        if (scan.negative > 0) {
            notes.push_back(plural(scan.negative, "negative value") +
                            " written as 0 (RGBE has no sign)");
        }
        if (scan.nan > 0) {
            notes.push_back(plural(scan.nan, "NaN value") + " written as 0");
        }
    } else if (ldr) {
        rep.clamped = scan.above + scan.pos_inf;
        rep.negative = scan.negative;
        if (rep.clamped > 0) {
            notes.push_back(plural(rep.clamped, "value") + " above 1 (up to " +
                            detail::format_number(scan.pos_inf > 0 ? INFINITY : scan.max_finite) +
                            ") clipped to 1: " + to_string(format) +
                            " holds [0, 1] (tone-map radiance first)");
        }
        if (scan.negative > 0) {
            notes.push_back(plural(scan.negative, "negative value") + " written as 0");
        }
        if (scan.nan > 0) {
            notes.push_back(plural(scan.nan, "NaN value") + " written as 0");
        }
    } else if (rep.nonfinite > 0) {  // PFM: 32-bit float holds everything
        notes.push_back(plural(rep.nonfinite, "NaN or infinite value") +
                        " in the image, stored as they are");
    }
    return rep;
}

}  // namespace

const char* to_string(FileFormat format) {
    switch (format) {
        case FileFormat::kRgbe:
            return "Radiance RGBE";
        case FileFormat::kExr:
            return "OpenEXR";
        case FileFormat::kPfm:
            return "PFM";
        case FileFormat::kPng:
            return "PNG";
        case FileFormat::kJpeg:
            return "JPEG";
        case FileFormat::kTiff:
            return "TIFF";
    }
    return "unknown";
}

const char* to_string(ExrCompression compression) {
    for (const auto& [name, c] : kCompressions) {
        if (c == compression) {
            return name.data();  // the literals are NUL-terminated
        }
    }
    return "unknown";
}

Result<FileFormat> format_from_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    for (const auto& [known, format] : kExtensions) {
        if (ext == known) {
            return format;
        }
    }
    return make_error(
        ErrorCode::kUnsupported,
        path,
        (ext.empty() ? std::string("no file extension") : "unknown file extension '" + ext + "'") +
            " (known: " + known_extensions() + ")");
}

std::optional<FileFormat> format_from_content(std::string_view head) {
    return detail::sniff_format(head);
}

Result<ExrCompression> parse_exr_compression(const std::string& name) {
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    for (const auto& [known, c] : kCompressions) {
        if (lower == known) {
            return c;
        }
    }
    std::string valid;
    for (const auto& [known, c] : kCompressions) {
        valid += valid.empty() ? "" : ", ";
        valid += std::string(known);
    }
    return make_error(ErrorCode::kInvalidArgument,
                      "",
                      "unknown EXR compression '" + name + "' (valid: " + valid + ")");
}

Result<void> WriteOptions::validate() const {
    if (bits != 8 && bits != 16) {
        return make_error(
            ErrorCode::kInvalidArgument, "", "bits must be 8 or 16, not " + std::to_string(bits));
    }
    if (jpeg_quality < 1 || jpeg_quality > 100) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "JPEG quality must be in 1..100, not " + std::to_string(jpeg_quality));
    }
    const auto c = static_cast<int>(exr_compression);
    if (c < static_cast<int>(ExrCompression::kNone) ||
        c > static_cast<int>(ExrCompression::kDwab)) {
        return make_error(ErrorCode::kInvalidArgument, "", "invalid EXR compression value");
    }
    return {};
}

namespace detail {

Result<FileFormat> check_image_file(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const FileFormat format, format_from_extension(path));
    HDR_RETURN_IF_ERROR(detail::check_openable(path));
    // Sniff the first bytes, so that a file whose extension lies gets a clear error instead of
    // a confusing one from the wrong decoder.
    char head_buf[16] = {};
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return make_error(
            ErrorCode::kIoError, path, std::string("cannot open: ") + std::strerror(errno));
    }
    in.read(head_buf, sizeof head_buf);
    const std::string_view head(head_buf, static_cast<size_t>(in.gcount()));
    in.close();
    if (head.empty()) {
        return make_error(ErrorCode::kCorruptData, path, "empty file");
    }
    const std::optional<FileFormat> content = format_from_content(head);
    if (content && *content != format) {
        return make_error(ErrorCode::kCorruptData,
                          path,
                          std::string("content looks like ") + to_string(*content) + ", not " +
                              to_string(format) + " (wrong file extension?)");
    }
    if (!content && has_mandatory_signature(format)) {
        // The same words as read_exposure_info and read_ldr: "not a JPEG file: a text file
        // (starts 'hello')".
        return make_error(
            ErrorCode::kCorruptData,
            path,
            "not " + detail::a_file_of_format(format) + ": " + detail::describe_content(head));
    }
    return format;
}

Result<Image> read_radiance_format(const std::string& path, FileFormat format) {
    switch (format) {
        case FileFormat::kRgbe:
            return read_rgbe(path);
        case FileFormat::kExr:
            return read_exr(path);
        case FileFormat::kPfm:
            return read_pfm(path);
        case FileFormat::kPng:
        case FileFormat::kJpeg:
        case FileFormat::kTiff:
            return make_error(ErrorCode::kUnsupported,
                              path,
                              std::string("a ") + to_string(format) +
                                  " file is not a radiance map (use .hdr, .exr or .pfm)");
    }
    return make_error(ErrorCode::kInternal, path, "unhandled format");
}

}  // namespace detail

Result<Image> read_radiance_image(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const FileFormat format, detail::check_image_file(path));
    return detail::read_radiance_format(path, format);
}

Result<void> write_image(const std::string& path,
                         const Image& image,
                         const WriteOptions& options,
                         WriteReport* report) {
    HDR_ASSIGN_OR_RETURN(const FileFormat format, format_from_extension(path));
    if (Result<void> v = options.validate(); !v.ok()) {
        return v.error().with_context(path);
    }
    const int c = image.channels();
    if (image.empty()) {
        return make_error(ErrorCode::kInvalidArgument, path, "cannot write an empty image");
    }
    if (c != 1 && c != 3 && c != 4) {
        return make_error(
            ErrorCode::kUnsupported,
            path,
            "images with " + std::to_string(c) + " channels cannot be written (1, 3 or 4 only)");
    }
    if (format == FileFormat::kExr) {
        return write_exr(path, image, options, report);
    }
    // The image as its format holds it: RGBE is RGB; PFM and JPEG drop alpha.
    const bool rgb = format == FileFormat::kRgbe
                         ? c != 3
                         : c == 4 && (format == FileFormat::kPfm || format == FileFormat::kJpeg);
    Image converted;
    if (rgb) {
        converted = to_rgb(image);
    }
    const Image& out = rgb ? converted : image;
    WriteReport rep;
    if (report != nullptr) {
        rep = limits_report(format, out, c);
    }
    Result<void> written;
    switch (format) {
        case FileFormat::kRgbe:
            written = write_rgbe(path, out);
            break;
        case FileFormat::kPfm:
            written = write_pfm(path, out);
            break;
        case FileFormat::kJpeg:
        case FileFormat::kPng:
        case FileFormat::kTiff:
            written = write_ldr(path, out, options.bits, options.jpeg_quality);
            break;
        case FileFormat::kExr:
            break;  // above
    }
    if (written.ok() && report != nullptr) {
        *report = std::move(rep);
    }
    return written;
}

Result<void> write_image(const std::string& path,
                         Image&& image,
                         const WriteOptions& options,
                         WriteReport* report) {
    Image own = std::move(image);
    Result<FileFormat> format = format_from_extension(path);
    const bool ldr = format.ok() && (*format == FileFormat::kPng || *format == FileFormat::kTiff ||
                                     (*format == FileFormat::kJpeg && own.channels() != 4));
    const int c = own.channels();
    if (!ldr || !options.validate().ok() || own.empty() || (c != 1 && c != 3 && c != 4)) {
        return write_image(path, static_cast<const Image&>(own), options, report);  // its errors
    }
    WriteReport rep;
    if (report != nullptr) {
        rep = limits_report(*format, own, c);  // before the codes overwrite the values
    }
    Result<void> written = write_ldr(path, std::move(own), options.bits, options.jpeg_quality);
    if (written.ok() && report != nullptr) {
        *report = std::move(rep);
    }
    return written;
}

}  // namespace hdr::io
