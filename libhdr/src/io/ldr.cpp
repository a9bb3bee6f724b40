// SPDX-License-Identifier: MIT
// 8/16-bit PNG, JPEG and TIFF through OpenCV's imgcodecs (PNG written by io::write_png_rows). BGR
// exists only inside this file: everything that leaves it is RGB (or grey). Files are decoded from
// and encoded to memory (imdecode/imencode) so that we report I/O errors ourselves and write
// atomically.
#include "hdr/io/ldr.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hdr/core/metadata.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/png_rows.h"

#include "core/huge_pages_impl.h"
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

/// The OpenCV extension for `path` (".png", ".jpg", ".tif"), or an error for non-LDR paths.
/// (Not format_from_extension: this file must not pull the whole dispatcher in.)
Result<std::string> ldr_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    if (ext == ".png") {
        return std::string(".png");
    }
    if (ext == ".jpg" || ext == ".jpeg") {
        return std::string(".jpg");
    }
    if (ext == ".tif" || ext == ".tiff") {
        return std::string(".tif");
    }
    return make_error(ErrorCode::kInvalidArgument,
                      path,
                      "not an LDR file extension (use .png, .jpg/.jpeg or .tif/.tiff)");
}

/// Encodes a BGR(A)/grey cv::Mat (already in OpenCV's channel order) as JPEG or TIFF and
/// writes it atomically. PNG goes through io::write_png_rows instead (write_png below).
Result<void> encode_and_write(const std::string& path,
                              const std::string& ext,
                              const cv::Mat& bgr,
                              int jpeg_quality) {
    if (ext == ".jpg" && bgr.depth() != CV_8U) {
        return make_error(
            ErrorCode::kUnsupported, path, "JPEG holds 8 bits only (use PNG or TIFF)");
    }
    if (ext == ".jpg" && bgr.channels() == 4) {
        return make_error(ErrorCode::kUnsupported, path, "JPEG holds no alpha channel");
    }
    if (ext == ".jpg" && (jpeg_quality < 1 || jpeg_quality > 100)) {
        return make_error(ErrorCode::kInvalidArgument,
                          path,
                          "JPEG quality " + std::to_string(jpeg_quality) + " is not in 1..100");
    }
    std::vector<uchar> encoded;
    try {
        // Room for the worst case up front: OpenCV's encoders append to the vector, and growing
        // it by doubling copies and first-touches up to twice the file (reserved pages that are
        // never written cost nothing).
        encoded.reserve(bgr.total() * bgr.elemSize() + (size_t{1} << 20));
        std::vector<int> params;
        if (ext == ".jpg") {
            params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
        }
        if (!cv::imencode(ext, bgr, encoded, params)) {
            return make_error(ErrorCode::kInternal, path, "OpenCV could not encode the image");
        }
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, path, std::string("OpenCV: ") + e.what());
    }
    // Written straight from the encoder's buffer (no copy into a string).
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (f == nullptr) {
            return make_error(ErrorCode::kIoError, path, "cannot create file");
        }
        const bool ok = std::fwrite(encoded.data(), 1, encoded.size(), f) == encoded.size();
        if (std::fclose(f) != 0 || !ok) {
            return make_error(ErrorCode::kIoError, path, "write failed (disk full?)");
        }
        return {};
    });
}

/// OpenCV's channel position of our channel c (RGB -> BGR, RGBA -> BGRA, grey stays).
inline int bgr_index(int channels, int c) {
    return channels >= 3 && c < 3 ? 2 - c : c;
}

/// Quantises float rows in [0, 1] to T codes in OpenCV's channel order (rows in parallel, this
/// runs on every tone-mapped frame). Clamp to [0, 1] with NaN -> 0 (std::max(0, v) is 0 for
/// NaN), then round to nearest: v + 0.5 truncated equals lround for v >= 0. Branch-free per
/// value so that the compiler vectorises it.
template <typename T>
void quantise_to_bgr(const Image& image, cv::Mat* mat) {
    const int c = image.channels();
    const int w = image.width();
    const float max_code = static_cast<float>(std::numeric_limits<T>::max());
    std::span<const float> src = image.data();
    const size_t row_values = static_cast<size_t>(w) * c;
    int perm[4];
    for (int k = 0; k < c; ++k) {
        perm[k] = bgr_index(c, k);
    }
    auto q = [max_code](float v) {
        return static_cast<T>(std::min(1.0f, std::max(0.0f, v)) * max_code + 0.5f);
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, image.height(), 16),
                      [&](const tbb::blocked_range<int>& rows) {
                          for (int y = rows.begin(); y < rows.end(); ++y) {
                              const float* in = src.data() + y * row_values;
                              T* out = mat->ptr<T>(y);
                              if (c == 3) {
                                  for (int x = 0; x < w; ++x) {
                                      out[3 * x + 0] = q(in[3 * x + 2]);
                                      out[3 * x + 1] = q(in[3 * x + 1]);
                                      out[3 * x + 2] = q(in[3 * x + 0]);
                                  }
                              } else if (c == 1) {
                                  for (int x = 0; x < w; ++x) {
                                      out[x] = q(in[x]);
                                  }
                              } else {
                                  for (int x = 0; x < w; ++x) {
                                      for (int k = 0; k < c; ++k) {
                                          out[c * x + perm[k]] = q(in[c * x + k]);
                                      }
                                  }
                              }
                          }
                      });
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

namespace {

/// PNG through io::write_png_rows (compressed on the thread pool; OpenCV's filter, level and
/// strategy, which we measured to be the fastest of its settings on 10-megapixel tone-mapped
/// images: an explicit level makes libpng try all five filters per row, 2-3x slower for a 0-20%
/// smaller file; level 0 is slower still because of the 30 MB it writes). `T` is float (values
/// in [0, 1]) or uint16_t (codes).
template <typename T>
Result<void> write_png(const std::string& path,
                       std::span<const T> values,
                       int width,
                       int height,
                       int channels,
                       int bits,
                       const Metadata& meta) {
    return write_png_rows(
        path, {width, height, channels, bits}, [&](PngRowWriter& png) -> Result<void> {
            HDR_RETURN_IF_ERROR(png.begin(meta));
            if constexpr (std::is_same_v<T, float>) {
                return png.write_rows(values);
            } else {
                return png.write_code_rows(values);
            }
        });
}

/// Quantises `image` in place: its float buffer is overwritten, front to back, with the codes
/// (T per value, OpenCV's channel order), and a cv::Mat over that memory is returned. Value i
/// (4 bytes at offset 4i) becomes sizeof(T) <= 4 bytes at offset sizeof(T) i <= 4i, so a
/// sequential pass only ever overwrites bytes it has already read. Codes are stored through
/// unsigned char (memcpy), which may alias the floats. Sequential on purpose: a parallel pass
/// would race on that overlap.
template <typename T>
cv::Mat quantise_in_place(Image* image) {
    const int c = image->channels();
    const int w = image->width();
    const int h = image->height();
    const float max_code = static_cast<float>(std::numeric_limits<T>::max());
    float* const src = image->data().data();
    auto* const dst = reinterpret_cast<unsigned char*>(src);
    const size_t pixels = static_cast<size_t>(w) * h;
    // Chunks of pixels are quantised into a local buffer (which the compiler knows does not
    // alias the floats, so the loop vectorises) and then copied down; a chunk's codes land at
    // or below its own floats, after those have been read.
    auto run = [&](auto channels) {
        constexpr int kC = decltype(channels)::value;
        constexpr size_t kChunk = 1024;
        T codes[kChunk * kC];
        for (size_t i0 = 0; i0 < pixels; i0 += kChunk) {
            const size_t n = std::min(kChunk, pixels - i0);
            const float* in = src + i0 * kC;
            for (size_t i = 0; i < n; ++i) {
                for (int k = 0; k < kC; ++k) {
                    const float v = in[i * kC + k];
                    const int to = kC >= 3 && k < 3 ? 2 - k : k;  // RGB(A) -> BGR(A)
                    codes[i * kC + to] =
                        static_cast<T>(std::min(1.0f, std::max(0.0f, v)) * max_code + 0.5f);
                }
            }
            std::memcpy(dst + i0 * kC * sizeof(T), codes, n * kC * sizeof(T));
        }
    };
    if (c == 1) {
        run(std::integral_constant<int, 1>{});
    } else if (c == 3) {
        run(std::integral_constant<int, 3>{});
    } else {
        run(std::integral_constant<int, 4>{});
    }
    return cv::Mat(h, w, CV_MAKETYPE(sizeof(T) == 1 ? CV_8U : CV_16U, c), dst);
}

Result<void> write_ldr_impl(
    const std::string& path, const Image& image, Image* owned, int bits, int jpeg_quality) {
    HDR_ASSIGN_OR_RETURN(const std::string ext, ldr_extension(path));
    if (bits != 8 && bits != 16) {
        return make_error(
            ErrorCode::kInvalidArgument, path, "bits must be 8 or 16, not " + std::to_string(bits));
    }
    if (image.empty()) {
        return make_error(ErrorCode::kInvalidArgument, path, "cannot write an empty image");
    }
    const int c = image.channels();
    if (c != 1 && c != 3 && c != 4) {
        return make_error(ErrorCode::kUnsupported,
                          path,
                          "LDR files take 1, 3 or 4 channels, image has " + std::to_string(c));
    }
    if (ext == ".png") {
        return write_png<float>(
            path, image.data(), image.width(), image.height(), c, bits, image.metadata());
    }
    if (owned != nullptr) {
        const cv::Mat mat =
            bits == 8 ? quantise_in_place<uint8_t>(owned) : quantise_in_place<uint16_t>(owned);
        return encode_and_write(path, ext, mat, jpeg_quality);
    }
    cv::Mat mat(image.height(), image.width(), CV_MAKETYPE(bits == 8 ? CV_8U : CV_16U, c));
    hdr::detail::advise_huge_pages(mat.data, mat.total() * mat.elemSize());
    if (bits == 8) {
        quantise_to_bgr<uint8_t>(image, &mat);
    } else {
        quantise_to_bgr<uint16_t>(image, &mat);
    }
    return encode_and_write(path, ext, mat, jpeg_quality);
}

}  // namespace

Result<void> write_ldr(const std::string& path, const Image& image, int bits, int jpeg_quality) {
    return write_ldr_impl(path, image, nullptr, bits, jpeg_quality);
}

Result<void> write_ldr(const std::string& path, Image&& image, int bits, int jpeg_quality) {
    Image own = std::move(image);
    return write_ldr_impl(path, own, &own, bits, jpeg_quality);
}

Result<void> write_ldr(const std::string& path, const LdrImage& image, int jpeg_quality) {
    HDR_ASSIGN_OR_RETURN(const std::string ext, ldr_extension(path));
    if (image.bits != 8 && image.bits != 16) {
        return make_error(ErrorCode::kInvalidArgument,
                          path,
                          "bits must be 8 or 16, not " + std::to_string(image.bits));
    }
    if (image.width <= 0 || image.height <= 0) {
        return make_error(ErrorCode::kInvalidArgument, path, "cannot write an empty image");
    }
    if (image.channels != 1 && image.channels != 3) {
        return make_error(
            ErrorCode::kUnsupported,
            path,
            "code images have 1 or 3 channels, not " + std::to_string(image.channels));
    }
    HDR_CHECK(image.data.size() == image.pixel_count() * image.channels)
        << "CodeImage data holds " << image.data.size() << " values for " << image.width << "x"
        << image.height << "x" << image.channels;
    const uint16_t max_code = static_cast<uint16_t>(image.levels() - 1);
    const auto too_big = std::find_if(
        image.data.begin(), image.data.end(), [&](uint16_t v) { return v > max_code; });
    if (too_big != image.data.end()) {
        return make_error(ErrorCode::kInvalidData,
                          path,
                          "code value " + std::to_string(*too_big) + " does not fit in " +
                              std::to_string(image.bits) + " bits");
    }
    if (ext == ".png") {
        return write_png<uint16_t>(
            path, image.data, image.width, image.height, image.channels, image.bits, {});
    }
    cv::Mat mat(
        image.height, image.width, CV_MAKETYPE(image.bits == 8 ? CV_8U : CV_16U, image.channels));
    const size_t row_values = static_cast<size_t>(image.width) * image.channels;
    for (int y = 0; y < image.height; ++y) {
        const uint16_t* src = image.data.data() + y * row_values;
        for (size_t i = 0; i < row_values; ++i) {
            const size_t k = i % image.channels;
            const size_t j = i - k + bgr_index(image.channels, static_cast<int>(k));
            if (image.bits == 8) {
                mat.ptr<uint8_t>(y)[j] = static_cast<uint8_t>(src[i]);
            } else {
                mat.ptr<uint16_t>(y)[j] = src[i];
            }
        }
    }
    return encode_and_write(path, ext, mat, jpeg_quality);
}

}  // namespace hdr::io
