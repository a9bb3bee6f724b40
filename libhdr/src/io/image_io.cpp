// SPDX-License-Identifier: MIT
#include "hdr/io/image_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <utility>

#include "hdr/io/exr.h"
#include "hdr/io/ldr.h"
#include "hdr/io/pfm.h"
#include "hdr/io/rgbe.h"

#include "io/file_checks_impl.h"
#include "io/sniff_impl.h"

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

Result<Image> read_image(const std::string& path) {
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
        return make_error(ErrorCode::kCorruptData,
                          path,
                          std::string("does not start with the ") + to_string(format) +
                              " signature (corrupt, or another kind of file)");
    }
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
            return read_ldr_float(path);
    }
    return make_error(ErrorCode::kInternal, path, "unhandled format");
}

Result<void> write_image(const std::string& path, const Image& image, const WriteOptions& options) {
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
    switch (format) {
        case FileFormat::kRgbe:
            return c == 3 ? write_rgbe(path, image) : write_rgbe(path, to_rgb(image));
        case FileFormat::kPfm:
            return c == 4 ? write_pfm(path, to_rgb(image)) : write_pfm(path, image);
        case FileFormat::kExr:
            return write_exr(path, image, options);
        case FileFormat::kJpeg:
            if (c == 4) {
                return write_ldr(path, to_rgb(image), options.bits, options.jpeg_quality);
            }
            return write_ldr(path, image, options.bits, options.jpeg_quality);
        case FileFormat::kPng:
        case FileFormat::kTiff:
            return write_ldr(path, image, options.bits, options.jpeg_quality);
    }
    return make_error(ErrorCode::kInternal, path, "unhandled format");
}

Result<void> write_image(const std::string& path, Image&& image, const WriteOptions& options) {
    Image own = std::move(image);
    Result<FileFormat> format = format_from_extension(path);
    const bool ldr = format.ok() && (*format == FileFormat::kPng || *format == FileFormat::kTiff ||
                                     (*format == FileFormat::kJpeg && own.channels() != 4));
    const int c = own.channels();
    if (!ldr || !options.validate().ok() || own.empty() || (c != 1 && c != 3 && c != 4)) {
        return write_image(path, static_cast<const Image&>(own), options);  // its errors
    }
    return write_ldr(path, std::move(own), options.bits, options.jpeg_quality);
}

}  // namespace hdr::io
