// SPDX-License-Identifier: MIT
// 8/16-bit PNG, JPEG and TIFF written without OpenCV: PNG by io::write_png_rows, JPEG through
// libjpeg(-turbo) and TIFF through libtiff, the libraries OpenCV's own encoders call, with the
// settings those encoders use when given no options (so that programs which only write these
// files do not load OpenCV's imgcodecs; reading is in ldr_read.cpp). Codes are RGB (or grey)
// throughout. Each file is written to a temporary beside the target and renamed into place.
#include "hdr/io/ldr.h"

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>
#include <tiffio.h>

#include "hdr/core/metadata.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/png_rows.h"

namespace hdr::io {
namespace {

/// The format for `path` (".png", ".jpg", ".tif"), or an error for non-LDR paths.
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

/// Where the rows come from: floats in [0, 1] (clamped, NaN -> 0, v * max + 0.5 truncated, the
/// rounding of png_rows.cpp) or codes as stored.
struct RowCodes {
    int width = 0;
    int height = 0;
    int channels = 0;
    int bits = 8;
    std::span<const float> values;
    std::span<const uint16_t> codes;

    size_t row_values() const { return static_cast<size_t>(width) * channels; }

    template <typename T>
    void row(int y, T* out) const {
        constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
        const size_t n = row_values();
        const size_t off = static_cast<size_t>(y) * n;
        if (!codes.empty()) {
            for (size_t i = 0; i < n; ++i) {
                out[i] = static_cast<T>(codes[off + i]);
            }
            return;
        }
        for (size_t i = 0; i < n; ++i) {
            out[i] = static_cast<T>(std::min(1.0f, std::max(0.0f, values[off + i])) * kMax + 0.5f);
        }
    }
};

/// PNG through io::write_png_rows (compressed on the thread pool; OpenCV's filter, level and
/// strategy, which we measured to be the fastest of its settings on 10-megapixel tone-mapped
/// images: an explicit level makes libpng try all five filters per row, 2-3x slower for a 0-20%
/// smaller file; level 0 is slower still because of the 30 MB it writes).
Result<void> write_png(const std::string& path, const RowCodes& rc, const Metadata& meta) {
    return write_png_rows(
        path, {rc.width, rc.height, rc.channels, rc.bits}, [&](PngRowWriter& png) -> Result<void> {
            HDR_RETURN_IF_ERROR(png.begin(meta));
            return rc.codes.empty() ? png.write_rows(rc.values) : png.write_code_rows(rc.codes);
        });
}

struct JpegError {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};

void on_jpeg_error(j_common_ptr cinfo) {
    auto* e = reinterpret_cast<JpegError*>(cinfo->err);
    e->mgr.format_message(cinfo, e->message);
    std::longjmp(e->jump, 1);
}

void on_jpeg_message(j_common_ptr, int) {}  // libjpeg's warnings and traces: not printed

// The libjpeg calls, behind one setjmp (this function holds no object with a destructor).
// As OpenCV's JpegEncoder::write with only a quality given: jpeg_set_defaults, no restart
// interval, jpeg_set_quality limited to baseline tables, 4:2:0 chroma (libjpeg's default).
bool jpeg_encode(std::FILE* f, const RowCodes& rc, int quality, uint8_t* row, JpegError* err) {
    jpeg_compress_struct cinfo{};
    cinfo.err = jpeg_std_error(&err->mgr);
    err->mgr.error_exit = on_jpeg_error;
    err->mgr.emit_message = on_jpeg_message;
    if (setjmp(err->jump)) {
        jpeg_destroy_compress(&cinfo);
        return false;
    }
    jpeg_create_compress(&cinfo);
    jpeg_stdio_dest(&cinfo, f);
    cinfo.image_width = static_cast<JDIMENSION>(rc.width);
    cinfo.image_height = static_cast<JDIMENSION>(rc.height);
    cinfo.input_components = rc.channels;
    cinfo.in_color_space = rc.channels == 3 ? JCS_RGB : JCS_GRAYSCALE;
    jpeg_set_defaults(&cinfo);
    cinfo.restart_interval = 0;
    jpeg_set_quality(&cinfo, quality, TRUE);
    jpeg_start_compress(&cinfo, TRUE);
    for (int y = 0; y < rc.height; ++y) {
        rc.row(y, row);
        JSAMPROW rows[1] = {row};
        jpeg_write_scanlines(&cinfo, rows, 1);
    }
    jpeg_finish_compress(&cinfo);
    jpeg_destroy_compress(&cinfo);
    return true;
}

Result<void> write_jpeg(const std::string& path, const RowCodes& rc, int quality) {
    if (rc.bits != 8) {
        return make_error(
            ErrorCode::kUnsupported, path, "JPEG holds 8 bits only (use PNG or TIFF)");
    }
    if (rc.channels == 4) {
        return make_error(ErrorCode::kUnsupported, path, "JPEG holds no alpha channel");
    }
    if (quality < 1 || quality > 100) {
        return make_error(ErrorCode::kInvalidArgument,
                          path,
                          "JPEG quality " + std::to_string(quality) + " is not in 1..100");
    }
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (f == nullptr) {
            return make_error(ErrorCode::kIoError, path, "cannot create file");
        }
        std::vector<uint8_t> row(rc.row_values());
        JpegError err{};
        const bool encoded = jpeg_encode(f, rc, quality, row.data(), &err);
        const bool flushed = std::fflush(f) == 0 && !std::ferror(f);
        if (std::fclose(f) != 0 || !flushed) {
            return make_error(ErrorCode::kIoError, path, "write failed (disk full?)");
        }
        if (!encoded) {
            return make_error(ErrorCode::kInternal, path, std::string("libjpeg: ") + err.message);
        }
        return {};
    });
}

int on_tiff_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    auto* msg = static_cast<std::string*>(user);
    if (msg->empty()) {
        *msg = std::string(module != nullptr ? module : "libtiff") + ": " + buf;
    }
    return 1;  // handled: libtiff prints nothing
}

int on_tiff_warning(TIFF*, void*, const char*, const char*, va_list) {
    return 1;
}

// As OpenCV's TiffEncoder with no options: LZW with the horizontal predictor, interleaved
// samples, strips of about 8 KiB, unsigned integers, unassociated alpha for RGBA.
Result<void> write_tiff(const std::string& path, const RowCodes& rc) {
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        std::string message;
        TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
        if (opts == nullptr) {
            return make_error(ErrorCode::kInternal, path, "libtiff could not start");
        }
        TIFFOpenOptionsSetErrorHandlerExtR(opts, on_tiff_error, &message);
        TIFFOpenOptionsSetWarningHandlerExtR(opts, on_tiff_warning, nullptr);
        TIFF* tif = TIFFOpenExt(tmp.c_str(), "w", opts);
        TIFFOpenOptionsFree(opts);
        if (tif == nullptr) {
            return make_error(ErrorCode::kIoError, path, "cannot create file: " + message);
        }
        const size_t row_bytes = rc.row_values() * (rc.bits / 8);
        const auto strip_rows =
            static_cast<uint32_t>(std::clamp<size_t>((size_t{1} << 13) / row_bytes, 1, rc.height));
        bool ok = TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(rc.width)) &&
                  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(rc.height)) &&
                  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(rc.bits)) &&
                  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(rc.channels)) &&
                  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_UINT) &&
                  TIFFSetField(tif,
                               TIFFTAG_PHOTOMETRIC,
                               rc.channels == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB) &&
                  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) &&
                  TIFFSetField(tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT) &&
                  TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_LZW) &&
                  TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL) &&
                  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, strip_rows);
        if (ok && rc.channels == 4) {
            const uint16_t extra[1] = {EXTRASAMPLE_UNASSALPHA};
            ok = TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, 1, extra);
        }
        std::vector<uint8_t> row(row_bytes);
        for (int y = 0; ok && y < rc.height; ++y) {
            if (rc.bits == 8) {
                rc.row(y, row.data());
            } else {
                rc.row(y, reinterpret_cast<uint16_t*>(row.data()));
            }
            ok = TIFFWriteScanline(tif, row.data(), static_cast<uint32_t>(y), 0) == 1;
        }
        ok = ok && TIFFFlush(tif) == 1;
        TIFFClose(tif);
        if (!ok) {
            return make_error(ErrorCode::kIoError,
                              path,
                              "TIFF: " + (message.empty() ? std::string("write failed") : message));
        }
        return {};
    });
}

Result<void> write_codes(const std::string& path,
                         const std::string& ext,
                         const RowCodes& rc,
                         int jpeg_quality,
                         const Metadata& meta) {
    if (ext == ".png") {
        return write_png(path, rc, meta);
    }
    if (ext == ".jpg") {
        return write_jpeg(path, rc, jpeg_quality);
    }
    return write_tiff(path, rc);
}

}  // namespace

Result<void> write_ldr(const std::string& path, const Image& image, int bits, int jpeg_quality) {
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
    RowCodes rc;
    rc.width = image.width();
    rc.height = image.height();
    rc.channels = c;
    rc.bits = bits;
    rc.values = image.data();
    return write_codes(path, ext, rc, jpeg_quality, image.metadata());
}

Result<void> write_ldr(const std::string& path, Image&& image, int bits, int jpeg_quality) {
    const Image own = std::move(image);
    return write_ldr(path, own, bits, jpeg_quality);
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
    RowCodes rc;
    rc.width = image.width;
    rc.height = image.height;
    rc.channels = image.channels;
    rc.bits = image.bits;
    rc.codes = image.data;
    return write_codes(path, ext, rc, jpeg_quality, {});
}

}  // namespace hdr::io
