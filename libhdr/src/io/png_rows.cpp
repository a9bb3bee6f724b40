// SPDX-License-Identifier: MIT
// PNG by rows (hdr/io/png_rows.h) through libpng, with the settings OpenCV's PNG encoder uses
// when given no options (grfmt_png.cpp PngEncoder::write: png_set_filter SUB, compression
// level Z_BEST_SPEED, strategy Z_RLE; 16-bit samples swapped to big-endian), so that the bytes
// equal io::write_image's (ldr.cpp encodes through cv::imencode and then inserts cICP after
// IHDR, which we write in the same place).
#include "hdr/io/png_rows.h"

#include <algorithm>
#include <bit>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <png.h>
#include <zlib.h>

#include "hdr/core/metadata.h"
#include "hdr/io/atomic_file.h"

namespace hdr::io {

struct PngRowWriter::Impl {
    std::string path;
    std::FILE* file = nullptr;
    png_structp png = nullptr;
    png_infop info = nullptr;
    std::string libpng_error;    // the last message libpng gave
    std::vector<uint8_t> codes;  // one row of codes

    ~Impl() {
        if (png != nullptr) {
            png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
        }
        if (file != nullptr) {
            std::fclose(file);
        }
    }
};

namespace {

void on_png_error(png_structp png, png_const_charp msg) {
    *static_cast<std::string*>(png_get_error_ptr(png)) = msg != nullptr ? msg : "libpng error";
    png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

// The libpng calls, each behind its own setjmp (libpng reports errors by longjmp; these
// functions hold no object with a destructor). Return false on a libpng error.
bool png_begin(png_structp png, png_infop info, const PngRowsInfo& ri, const uint8_t* cicp) {
    if (setjmp(png_jmpbuf(png))) {
        return false;
    }
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
    png_set_IHDR(png,
                 info,
                 static_cast<png_uint_32>(ri.width),
                 static_cast<png_uint_32>(ri.height),
                 ri.bits,
                 ri.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (cicp != nullptr) {
        png_byte name[5] = {'c', 'I', 'C', 'P', 0};
        png_write_chunk(png, name, cicp, 4);
    }
    if (ri.bits == 16 && std::endian::native == std::endian::little) {
        png_set_swap(png);
    }
    return true;
}

bool png_row(png_structp png, const uint8_t* row) {
    if (setjmp(png_jmpbuf(png))) {
        return false;
    }
    png_write_row(png, row);
    return true;
}

bool png_end(png_structp png, png_infop info) {
    if (setjmp(png_jmpbuf(png))) {
        return false;
    }
    png_write_end(png, info);
    return true;
}

// ldr.cpp's quantisation: clamp to [0, 1] (NaN -> 0), then v * max + 0.5 truncated.
template <typename T>
void quantise_row(const float* in, size_t n, T* out) {
    constexpr float kMax = static_cast<float>(std::numeric_limits<T>::max());
    for (size_t i = 0; i < n; ++i) {
        out[i] = static_cast<T>(std::min(1.0f, std::max(0.0f, in[i])) * kMax + 0.5f);
    }
}

}  // namespace

PngRowWriter::PngRowWriter(std::unique_ptr<Impl> impl, const PngRowsInfo& info)
    : impl_(std::move(impl)), info_(info) {}

PngRowWriter::~PngRowWriter() = default;

Result<void> PngRowWriter::begin(const Metadata& metadata) {
    HDR_CHECK(!begun_) << "PngRowWriter::begin called twice";
    Impl& m = *impl_;
    uint8_t cicp[4] = {0, 0, 0, 0};
    bool has_cicp = false;
    // As ldr.cpp add_png_cicp: four H.273 code points "p t m f", else no chunk.
    if (const std::string* s = metadata.find(kMetaCicp)) {
        unsigned v[4] = {0, 0, 0, 0};
        has_cicp = std::sscanf(s->c_str(), "%u %u %u %u", &v[0], &v[1], &v[2], &v[3]) == 4 &&
                   v[0] <= 255 && v[1] <= 255 && v[2] <= 255 && v[3] <= 1;
        for (int i = 0; i < 4; ++i) {
            cicp[i] = static_cast<uint8_t>(v[i]);
        }
    }
    if (!png_begin(m.png, m.info, info_, has_cicp ? cicp : nullptr)) {
        return make_error(ErrorCode::kIoError, m.path, "PNG: " + m.libpng_error);
    }
    begun_ = true;
    return {};
}

Result<void> PngRowWriter::write_rows(std::span<const float> rows) {
    Impl& m = *impl_;
    const size_t row_values = static_cast<size_t>(info_.width) * info_.channels;
    HDR_CHECK(begun_ && rows.size() % row_values == 0 &&
              rows_ + static_cast<int64_t>(rows.size() / row_values) <= info_.height)
        << "PngRowWriter::write_rows: " << rows.size() << " values after " << rows_ << " rows";
    const size_t n = rows.size() / row_values;
    for (size_t k = 0; k < n; ++k, ++rows_) {
        const float* in = rows.data() + k * row_values;
        if (info_.bits == 8) {
            quantise_row(in, row_values, m.codes.data());
        } else {
            quantise_row(in, row_values, reinterpret_cast<uint16_t*>(m.codes.data()));
        }
        if (!png_row(m.png, m.codes.data())) {
            return make_error(ErrorCode::kIoError, m.path, "PNG: " + m.libpng_error);
        }
    }
    return {};
}

Result<void> PngRowWriter::finish() {
    Impl& m = *impl_;
    if (!begun_ || rows_ != info_.height) {
        return make_error(ErrorCode::kInternal,
                          m.path,
                          "PNG: " + std::to_string(rows_) + " of " + std::to_string(info_.height) +
                              " rows written");
    }
    if (!png_end(m.png, m.info)) {
        return make_error(ErrorCode::kIoError, m.path, "PNG: " + m.libpng_error);
    }
    png_destroy_write_struct(&m.png, &m.info);
    m.png = nullptr;
    m.info = nullptr;
    std::FILE* f = m.file;
    m.file = nullptr;
    const bool flushed = std::fflush(f) == 0 && !std::ferror(f);
    if (std::fclose(f) != 0 || !flushed) {
        return make_error(ErrorCode::kIoError, m.path, "write failed (disk full?)");
    }
    return {};
}

Result<void> write_png_rows(const std::string& path,
                            const PngRowsInfo& info,
                            const std::function<Result<void>(PngRowWriter&)>& produce) {
    if (info.width <= 0 || info.height <= 0 || (info.channels != 1 && info.channels != 3) ||
        (info.bits != 8 && info.bits != 16) || info.width > static_cast<int>(PNG_USER_WIDTH_MAX)) {
        return make_error(ErrorCode::kInvalidArgument,
                          path,
                          "PNG rows: bad size " + std::to_string(info.width) + "x" +
                              std::to_string(info.height) + ", " + std::to_string(info.channels) +
                              " channels, " + std::to_string(info.bits) + " bits");
    }
    return write_atomically(path, [&](const std::string& tmp) -> Result<void> {
        auto impl = std::make_unique<PngRowWriter::Impl>();
        impl->path = path;
        impl->file = std::fopen(tmp.c_str(), "wb");
        if (impl->file == nullptr) {
            return make_error(ErrorCode::kIoError, path, "cannot create file");
        }
        impl->png = png_create_write_struct(
            PNG_LIBPNG_VER_STRING, &impl->libpng_error, on_png_error, on_png_warning);
        impl->info = impl->png != nullptr ? png_create_info_struct(impl->png) : nullptr;
        if (impl->png == nullptr || impl->info == nullptr) {
            return make_error(ErrorCode::kInternal, path, "PNG: libpng could not start");
        }
        png_init_io(impl->png, impl->file);
        impl->codes.resize(static_cast<size_t>(info.width) * info.channels * (info.bits / 8));
        PngRowWriter writer(std::move(impl), info);
        HDR_RETURN_IF_ERROR(produce(writer));
        return writer.finish();
    });
}

}  // namespace hdr::io
