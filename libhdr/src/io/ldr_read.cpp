// SPDX-License-Identifier: MIT
// 8/16-bit PNG, JPEG and TIFF decoded through OpenCV's imgcodecs (writing is in ldr.cpp, without
// OpenCV: a program that only writes these files, such as tone-map, does not load imgcodecs
// and the ~110 shared libraries Debian's build of it pulls in: docs/measurements.md #19). BGR
// exists only inside this file: everything that leaves it is RGB (or grey). Files are decoded from
// memory (imdecode) so that we report I/O errors ourselves.
//
// JPEG first goes through libjpeg(-turbo) directly, the library OpenCV's JpegDecoder calls, with
// the settings that decoder uses (libjpeg's defaults: JDCT_ISLOW, fancy upsampling; RGB or grey
// out, so the same pixels: tests/io/ldr_test.cpp compares them with cv::imdecode), decoding
// straight into the frame's 16-bit buffer a few rows at a time, or, for read_stack_frames'
// CodeFrame, into its bytes as libjpeg writes them (half the memory, no widening: issue #17,
// docs/measurements.md "#17 (session 6) whole merge"). Through imdecode a 12 MP frame
// made a 37 MB BGR Mat, a second one for the swap to RGB and then the 73 MB CodeImage, three
// passes and 147 MB of fresh pages per frame (issue #17: docs/measurements.md "#17 (session
// 5) whole merge"). Anything that direct path does not take exactly as OpenCV would (CMYK,
// motion JPEG without Huffman tables, a header claiming more pixels than the file could hold, a
// warning such as a truncated file, an error) goes on to
// imdecode as before, so odd and damaged files are read and reported as they were.
#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <new>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include "hdr/io/atomic_file.h"
#include "hdr/io/ldr.h"

#include "core/huge_pages_impl.h"
#include "io/ldr_frame_impl.h"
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

struct JpegReadError {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
};

/// The direct decode takes frames of at most this many values per byte of file (a flat 12 MP
/// JPEG holds a few hundred): a header claiming a far larger image than the file could hold
/// goes to imdecode, which judges it as before, rather than to a huge allocation here.
constexpr uint64_t kMaxValuesPerFileByte = 4096;

/// And at most OpenCV's own default limit (CV_IO_MAX_IMAGE_PIXELS, 2^30 pixels): a larger frame
/// goes to imdecode, which refuses it as before.
constexpr uint64_t kMaxDirectPixels = uint64_t{1} << 30;

void on_jpeg_read_error(j_common_ptr cinfo) {
    std::longjmp(reinterpret_cast<JpegReadError*>(cinfo->err)->jump, 1);
}

// A warning (corrupt data that libjpeg would work around, e.g. a truncated file) stops the
// direct decode at once: imdecode then reads the file as before. Traces are ignored.
void on_jpeg_read_message(j_common_ptr cinfo, int level) {
    if (level < 0) {
        std::longjmp(reinterpret_cast<JpegReadError*>(cinfo->err)->jump, 1);
    }
}

/// The frame's storage for the direct decode: 16-bit values (a CodeImage) or bytes (a
/// CodeFrame, which takes libjpeg's 8-bit rows as they are). `allocate` sizes it for `values`
/// codes, false when the memory is not there.
bool allocate(LdrImage* out, size_t values) {
    try {
        // Huge pages before the first touch (core/huge_pages_impl.h: a 73 MB frame is 37
        // faults instead of 18,000).
        out->data.reserve(values);
        hdr::detail::advise_huge_pages(out->data.data(), values * sizeof(uint16_t));
        out->data.resize(values);
    } catch (const std::bad_alloc&) {
        return false;
    }
    return true;
}

bool allocate(CodeFrame* out, size_t values) {
    // Not zero-filled: the decode writes every byte (and the kernel's fresh pages are zero).
    out->bytes.reset(new (std::nothrow) uint8_t[values]);
    if (!out->bytes) {
        return false;
    }
    out->size = values;
    hdr::detail::advise_huge_pages(out->bytes.get(), values);
    return true;
}

/// The direct JPEG decode (see the file comment) of `bytes` into `out`; false where it does not
/// apply or fails (then imdecode reads the file). The libjpeg calls are behind one setjmp: this
/// function holds no object with a destructor (`out` is the caller's).
template <typename Frame>
bool decode_jpeg_direct(const std::string& bytes, Frame* out) {
    JpegReadError err{};
    jpeg_decompress_struct cinfo{};
    cinfo.err = jpeg_std_error(&err.mgr);
    err.mgr.error_exit = on_jpeg_read_error;
    err.mgr.emit_message = on_jpeg_read_message;
    if (setjmp(err.jump)) {
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    jpeg_create_decompress(&cinfo);
    jpeg_mem_src(&cinfo,
                 reinterpret_cast<const unsigned char*>(bytes.data()),
                 static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&cinfo, TRUE);
    // OpenCV converts CMYK and YCCK itself, and gives motion JPEG its standard Huffman tables.
    // (JpegDecoder's test: no Huffman table at all).
    const bool huffman =
        cinfo.ac_huff_tbl_ptrs[0] != nullptr || cinfo.ac_huff_tbl_ptrs[1] != nullptr ||
        cinfo.dc_huff_tbl_ptrs[0] != nullptr || cinfo.dc_huff_tbl_ptrs[1] != nullptr;
    const uint64_t values = static_cast<uint64_t>(cinfo.image_width) * cinfo.image_height *
                            static_cast<uint64_t>(cinfo.num_components);
    if ((cinfo.num_components != 1 && cinfo.num_components != 3) || !huffman ||
        values > kMaxValuesPerFileByte * bytes.size() ||
        static_cast<uint64_t>(cinfo.image_width) * cinfo.image_height > kMaxDirectPixels) {
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    // As JpegDecoder::readData with IMREAD_UNCHANGED: colour for more than one component.
    cinfo.out_color_space = cinfo.num_components == 3 ? JCS_RGB : JCS_GRAYSCALE;
    jpeg_start_decompress(&cinfo);
    out->width = static_cast<int>(cinfo.output_width);
    out->height = static_cast<int>(cinfo.output_height);
    out->channels = cinfo.output_components;
    out->bits = 8;
    const size_t row_values = static_cast<size_t>(out->width) * out->channels;
    if (!allocate(out, row_values * out->height)) {  // imdecode then reports it (nothing may
        jpeg_destroy_decompress(&cinfo);             // throw out)
        return false;
    }
    constexpr int kRows = 16;
    if constexpr (std::is_same_v<Frame, CodeFrame>) {
        // Bytes: libjpeg writes the frame's rows in place.
        JSAMPROW rows[kRows];
        while (cinfo.output_scanline < cinfo.output_height) {
            const size_t y0 = cinfo.output_scanline;
            for (int i = 0; i < kRows; ++i) {
                const size_t y = std::min<size_t>(y0 + i, cinfo.output_height - 1);
                rows[i] = out->bytes.get() + y * row_values;
            }
            jpeg_read_scanlines(&cinfo, rows, kRows);
        }
    } else {
        JSAMPARRAY rows = (*cinfo.mem->alloc_sarray)(reinterpret_cast<j_common_ptr>(&cinfo),
                                                     JPOOL_IMAGE,
                                                     static_cast<JDIMENSION>(row_values),
                                                     kRows);
        while (cinfo.output_scanline < cinfo.output_height) {
            const size_t y0 = cinfo.output_scanline;
            const JDIMENSION got = jpeg_read_scanlines(&cinfo, rows, kRows);
            for (JDIMENSION i = 0; i < got; ++i) {
                const JSAMPLE* src = rows[i];
                uint16_t* dst = out->data.data() + (y0 + i) * row_values;
                for (size_t j = 0; j < row_values; ++j) {
                    dst[j] = src[j];
                }
            }
        }
    }
    jpeg_finish_decompress(&cinfo);
    jpeg_destroy_decompress(&cinfo);
    return true;
}

bool is_jpeg(const std::string& bytes) {
    return detail::sniff_format(std::string_view(
               bytes.data(), std::min<size_t>(bytes.size(), 16))) == FileFormat::kJpeg;
}

/// `bytes` (the file at `path`, not empty) decoded; `direct`: JPEG tries the direct decode first.
Result<LdrImage> decode_ldr_bytes(const std::string& path, const std::string& bytes, bool direct) {
    if (direct && is_jpeg(bytes)) {
        LdrImage decoded;
        if (decode_jpeg_direct(bytes, &decoded)) {
            return decoded;
        }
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

Result<LdrImage> decode_ldr(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string bytes, read_file(path));
    if (bytes.empty()) {
        return make_error(ErrorCode::kCorruptData, path, "empty file");
    }
    return decode_ldr_bytes(path, bytes, true);
}

}  // namespace

Result<LdrImage> read_ldr(const std::string& path) {
    return decode_ldr(path);
}

namespace detail {

Result<CodeFrame> read_ldr_frame(const std::string& path) {
    HDR_ASSIGN_OR_RETURN(const std::string bytes, read_file(path));
    if (bytes.empty()) {
        return make_error(ErrorCode::kCorruptData, path, "empty file");
    }
    CodeFrame frame;
    if (is_jpeg(bytes)) {
        if (decode_jpeg_direct(bytes, &frame)) {
            return frame;
        }
        frame = CodeFrame{};
    }
    // What the direct decode does not take goes the way read_ldr takes it (imdecode).
    HDR_ASSIGN_OR_RETURN(frame.wide, decode_ldr_bytes(path, bytes, false));
    frame.width = frame.wide.width;
    frame.height = frame.wide.height;
    frame.channels = frame.wide.channels;
    frame.bits = frame.wide.bits;
    return frame;
}

}  // namespace detail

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
