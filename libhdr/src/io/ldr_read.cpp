// SPDX-License-Identifier: MIT
// 8/16-bit PNG, JPEG and TIFF decoded through OpenCV's imgcodecs (writing is in ldr.cpp, without
// OpenCV: a program that only writes these files, such as tone-map, does not load imgcodecs
// and the ~110 shared libraries Debian's build of it pulls in: docs/measurements.md #19). BGR
// exists only inside this file: everything that leaves it is RGB (or grey). Files are decoded from
// memory (imdecode) so that we report I/O errors ourselves.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdr/io/atomic_file.h"
#include "hdr/io/ldr.h"

#include "io/sniff_impl.h"

namespace hdr::io {
namespace {

const char* depth_name(int depth) {
    switch (depth) {
        case CV_8S:
            return "signed 8-bit";
        case CV_16S:
            return "signed 16-bit";
        case CV_32S:
            return "32-bit integer";
        case CV_32F:
            return "32-bit float";
        case CV_64F:
            return "64-bit float";
        case CV_16F:
            return "16-bit float";
        default:
            return "unknown";
    }
}

/// The LDR format a path's extension names (.png, .jpg/.jpeg, .tif/.tiff), if any.
std::optional<FileFormat> ldr_format_of(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    if (ext == ".png") {
        return FileFormat::kPng;
    }
    if (ext == ".jpg" || ext == ".jpeg") {
        return FileFormat::kJpeg;
    }
    if (ext == ".tif" || ext == ".tiff") {
        return FileFormat::kTiff;
    }
    return std::nullopt;
}

Result<LdrImage> decode_ldr(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string bytes, read_file(path));
    if (bytes.empty()) {
        return make_error(ErrorCode::kCorruptData, path, "empty file");
    }
    cv::Mat mat;
    try {
        const cv::Mat buf(1,
                          static_cast<int>(bytes.size()),
                          CV_8U,
                          const_cast<char*>(bytes.data()));  // imdecode only reads it
        mat = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kCorruptData, path, std::string("OpenCV: ") + e.what());
    }
    if (mat.empty()) {
        // Say what the file is when it is not what its name says (a text file named .jpg).
        const std::string_view head(bytes.data(), std::min<size_t>(bytes.size(), 16));
        const std::optional<FileFormat> named = ldr_format_of(path);
        if (named && detail::sniff_format(head) != named) {
            return make_error(
                ErrorCode::kCorruptData,
                path,
                "not " + detail::a_file_of_format(*named) + ": " + detail::describe_content(head));
        }
        return make_error(ErrorCode::kCorruptData,
                          path,
                          "cannot decode as PNG, JPEG or TIFF (corrupt or unknown content)");
    }
    if (mat.depth() != CV_8U && mat.depth() != CV_16U) {
        return make_error(ErrorCode::kUnsupported,
                          path,
                          std::string(depth_name(mat.depth())) +
                              " samples; only 8- and 16-bit integer images are LDR "
                              "(use .exr or .pfm for float data)");
    }
    LdrImage out;
    out.width = mat.cols;
    out.height = mat.rows;
    out.bits = mat.depth() == CV_8U ? 8 : 16;
    cv::Mat rgb;
    switch (mat.channels()) {
        case 1:
            rgb = mat;
            break;
        case 2:
            // Grey + alpha: keep the grey.
            cv::extractChannel(mat, rgb, 0);
            break;
        case 3:
            cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB);
            break;
        case 4:
            cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB);  // alpha is dropped
            break;
        default:
            return make_error(ErrorCode::kUnsupported,
                              path,
                              std::to_string(mat.channels()) + " channels (expected 1, 3 or 4)");
    }
    out.channels = rgb.channels();
    out.data.resize(out.pixel_count() * out.channels);
    const size_t row_values = static_cast<size_t>(out.width) * out.channels;
    for (int y = 0; y < out.height; ++y) {
        uint16_t* dst = out.data.data() + y * row_values;
        if (out.bits == 8) {
            const uint8_t* src = rgb.ptr<uint8_t>(y);
            std::copy(src, src + row_values, dst);
        } else {
            const uint16_t* src = rgb.ptr<uint16_t>(y);
            std::copy(src, src + row_values, dst);
        }
    }
    return out;
}

}  // namespace

Result<LdrImage> read_ldr(const std::string& path) {
    return decode_ldr(path);
}

Result<Image> read_ldr_float(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const LdrImage codes, decode_ldr(path));
    Image image(codes.width, codes.height, codes.channels);
    const float scale = 1.0f / static_cast<float>(codes.levels() - 1);
    std::span<float> dst = image.data();
    for (size_t i = 0; i < dst.size(); ++i) {
        dst[i] = static_cast<float>(codes.data[i]) * scale;
    }
    return image;
}

}  // namespace hdr::io
