// SPDX-License-Identifier: MIT
// The band reader and writer of issue #20's streaming tone-map: io::RgbeRowReader gives
// read_rgbe's pixels and metadata row by row; io::write_png_rows writes write_image's bytes,
// compressed in segments on the thread pool (#19) that libpng (through OpenCV) decodes, the
// same bytes whatever the thread count.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/task_arena.h>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/image_io.h"
#include "hdr/io/png_rows.h"
#include "hdr/io/rgbe.h"
#include "hdr/io/rgbe_rows.h"

#include "support/test_support.h"

namespace hdr::io {
namespace {

using test::expect_error;
using test::TempDir;

// Every row of `path` through RgbeRowReader, `band` rows at a time, twice (rewind between).
void expect_rows_equal_read_rgbe(const std::string& path, int band) {
    auto whole = read_rgbe(path);
    ASSERT_TRUE(whole.ok()) << whole.error();
    auto reader = RgbeRowReader::open(path);
    ASSERT_TRUE(reader.ok()) << reader.error();
    ASSERT_EQ(reader->width(), whole->width());
    ASSERT_EQ(reader->height(), whole->height());
    EXPECT_EQ(reader->metadata().find(kMetaView) != nullptr,
              whole->metadata().find(kMetaView) != nullptr);
    if (const std::string* v = whole->metadata().find(kMetaView)) {
        EXPECT_EQ(*reader->metadata().find(kMetaView), *v);
    }
    const size_t rv = 3 * static_cast<size_t>(whole->width());
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<float> rows;
        for (int y = 0; y < whole->height(); y += band) {
            const int n = std::min(band, whole->height() - y);
            rows.assign(static_cast<size_t>(n) * rv, -1.0f);
            ASSERT_TRUE(reader->read_rows(rows).ok());
            EXPECT_EQ(std::memcmp(rows.data(), whole->row(y), rows.size() * sizeof(float)), 0)
                << path << " rows " << y << ".." << y + n << " pass " << pass;
        }
        ASSERT_TRUE(reader->rewind().ok());
        EXPECT_EQ(reader->next_row(), 0);
    }
}

TEST(RgbeRowReader, RowsAreReadRgbesPixels) {
    // A shared RLE file with a VIEW line, and files we write: RLE, flat (width < 8), with
    // EXPOSURE (divided out) and odd sizes.
    expect_rows_equal_read_rgbe(test::shared_data("hdr/grace.hdr"), 7);
    TempDir dir;
    Rng rng(3);
    for (int w : {5, 64, 301}) {
        Image im(w, 37, 3);
        for (float& v : im.data()) {
            v = static_cast<float>(std::exp(8.0 * rng.uniform_double() - 4.0));
        }
        im.metadata().set(kMetaExposure, "2.5");
        const std::string path = dir.file(std::to_string(w) + "wide.hdr");
        ASSERT_TRUE(write_rgbe(path, im).ok());
        expect_rows_equal_read_rgbe(path, 1);
        expect_rows_equal_read_rgbe(path, 16);
    }
}

// A flat 3x2 picture with resolution line `res`, pixel i = (i + 1, i + 1, i + 1, 128).
std::string tiny_rgbe(const std::string& res) {
    std::string s = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + res + "\n";
    for (int i = 0; i < 6; ++i) {
        s.append(3, static_cast<char>(10 * (i + 1)));
        s.push_back(static_cast<char>(128));
    }
    return s;
}

TEST(RgbeRowReader, RightToLeftRowsAreMirroredAsReadRgbe) {
    TempDir dir;
    const std::string path = dir.file("mirrored.hdr");
    ASSERT_TRUE(write_file_atomically(path, tiny_rgbe("-Y 2 -X 3")).ok());
    expect_rows_equal_read_rgbe(path, 1);
}

TEST(RgbeRowReader, OtherOrientationsAreUnsupported) {
    TempDir dir;
    for (const char* res : {"+Y 2 +X 3", "+X 3 -Y 2"}) {
        const std::string path = dir.file("o.hdr");
        ASSERT_TRUE(write_file_atomically(path, tiny_rgbe(res)).ok());
        expect_error(RgbeRowReader::open(path), ErrorCode::kUnsupported, path, "top first");
    }
}

TEST(RgbeRowReader, CorruptFilesNameTheFileAndScanline) {
    TempDir dir;
    expect_error(RgbeRowReader::open(dir.file("missing.hdr")), ErrorCode::kIoError, "missing.hdr");
    const std::string path = dir.file("cut.hdr");
    std::string s = tiny_rgbe("-Y 2 +X 3");
    s.resize(s.size() - 5);  // the second scanline ends early
    ASSERT_TRUE(write_file_atomically(path, s).ok());
    auto reader = RgbeRowReader::open(path);
    ASSERT_TRUE(reader.ok());
    std::vector<float> row(9);
    EXPECT_TRUE(reader->read_rows(row).ok());
    expect_error(reader->read_rows(row), ErrorCode::kCorruptData, path, "scanline 1 of 2");
    const std::string text = dir.file("text.hdr");
    ASSERT_TRUE(write_file_atomically(text, "hello\n").ok());
    expect_error(RgbeRowReader::open(text), ErrorCode::kCorruptData, text);
}

// A display image with values outside [0, 1] and NaN (clamped by both writers).
Image display_image(int w, int h, int nc) {
    Image im(w, h, nc);
    Rng rng(9);
    for (float& v : im.data()) {
        v = static_cast<float>(1.2 * rng.uniform_double() - 0.1);
    }
    im.data()[5] = std::numeric_limits<float>::quiet_NaN();
    return im;
}

TEST(PngRows, BytesEqualWriteImagesForEveryDepthAndLayout) {
    TempDir dir;
    for (int nc : {1, 3}) {
        for (int bits : {8, 16}) {
            for (bool cicp : {false, true}) {
                SCOPED_TRACE(std::to_string(nc) + " channels, " + std::to_string(bits) + " bits");
                Image im = display_image(97, 41, nc);
                Metadata meta;
                if (cicp) {
                    meta.set(kMetaCicp, "9 16 0 1");
                }
                im.metadata() = meta;
                const std::string a = dir.file("a.png");
                const std::string b = dir.file("b.png");
                WriteOptions wo;
                wo.bits = bits;
                ASSERT_TRUE(write_image(a, im, wo).ok());
                auto w =
                    write_png_rows(b, {97, 41, nc, bits}, [&](PngRowWriter& png) -> Result<void> {
                        HDR_RETURN_IF_ERROR(png.begin(meta));
                        const size_t rv = 97 * static_cast<size_t>(nc);
                        for (int y = 0; y < 41; y += 10) {
                            const int n = std::min(10, 41 - y);
                            HDR_RETURN_IF_ERROR(png.write_rows(
                                std::span<const float>(im.row(y), static_cast<size_t>(n) * rv)));
                        }
                        return Result<void>{};
                    });
                ASSERT_TRUE(w.ok()) << w.error();
                auto x = read_file(a);
                auto y = read_file(b);
                ASSERT_TRUE(x.ok() && y.ok());
                EXPECT_TRUE(*x == *y) << x->size() << " vs " << y->size() << " bytes";
            }
        }
    }
}

TEST(PngRows, AFailedOrIncompleteWriteLeavesNoFile) {
    TempDir dir;
    const std::string path = dir.file("x.png");
    auto failed = write_png_rows(path, {8, 4, 3, 8}, [&](PngRowWriter& png) -> Result<void> {
        HDR_RETURN_IF_ERROR(png.begin({}));
        return make_error(ErrorCode::kCorruptData, "in.hdr", "scanline 2: bad run");
    });
    ASSERT_FALSE(failed.ok());
    EXPECT_EQ(failed.error().code, ErrorCode::kCorruptData);
    auto short_write = write_png_rows(path, {8, 4, 3, 8}, [&](PngRowWriter& png) -> Result<void> {
        HDR_RETURN_IF_ERROR(png.begin({}));
        const std::vector<float> row(24, 0.5f);
        return png.write_rows(row);
    });
    expect_error(short_write, ErrorCode::kInternal, path, "1 of 4 rows");
    EXPECT_EQ(dir.entry_count(), 0u);
    expect_error(write_png_rows(path, {0, 4, 3, 8}, {}), ErrorCode::kInvalidArgument, path);
    expect_error(write_png_rows(path, {8, 4, 2, 8}, {}), ErrorCode::kInvalidArgument, path);
    expect_error(
        write_png_rows(
            dir.file("nodir/x.png"), {8, 4, 3, 8}, [](PngRowWriter&) { return Result<void>{}; }),
        ErrorCode::kIoError,
        "x.png");
}

// `im` (values in [0, 1] and beyond) written with write_png_rows, `band` rows per call.
Result<void> write_in_bands(const std::string& path, const Image& im, int bits, int seg, int band) {
    const PngRowsInfo info{im.width(), im.height(), im.channels(), bits, seg};
    return write_png_rows(path, info, [&](PngRowWriter& png) -> Result<void> {
        HDR_RETURN_IF_ERROR(png.begin({}));
        const size_t rv = static_cast<size_t>(im.width()) * im.channels();
        for (int y = 0; y < im.height(); y += band) {
            const int n = std::min(band, im.height() - y);
            HDR_RETURN_IF_ERROR(
                png.write_rows(std::span<const float>(im.row(y), static_cast<size_t>(n) * rv)));
        }
        return Result<void>{};
    });
}

TEST(PngRows, SegmentedFilesDecodeToTheRoundedValues) {
    // libpng (through cv::imread) checks every chunk's CRC, inflates the segments as one zlib
    // stream and checks its Adler-32; the codes must be the values rounded, in every layout.
    TempDir dir;
    for (int nc : {1, 3, 4}) {
        for (int bits : {8, 16}) {
            for (int seg : {1, 3, 0}) {
                SCOPED_TRACE(std::to_string(nc) + " channels, " + std::to_string(bits) +
                             " bits, segments of " + std::to_string(seg) + " rows");
                const Image im = display_image(53, 29, nc);
                const std::string path = dir.file("seg.png");
                ASSERT_TRUE(write_in_bands(path, im, bits, seg, 5).ok());
                const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
                ASSERT_FALSE(m.empty());
                ASSERT_EQ(m.rows, 29);
                ASSERT_EQ(m.cols, 53);
                ASSERT_EQ(m.channels(), nc);
                ASSERT_EQ(m.depth(), bits == 8 ? CV_8U : CV_16U);
                // The writers' rounding, in float as they do it (v * max + 0.5 truncated).
                const float top = bits == 8 ? 255.0f : 65535.0f;
                int wrong = 0;
                for (int y = 0; y < 29; ++y) {
                    for (int x = 0; x < 53; ++x) {
                        for (int c = 0; c < nc; ++c) {
                            const float v = im.row(y)[x * nc + c];
                            const auto want =
                                static_cast<int>(std::min(1.0f, std::max(0.0f, v)) * top + 0.5f);
                            const int cv_c = nc >= 3 && c < 3 ? 2 - c : c;  // BGR(A)
                            const int got = bits == 8 ? m.ptr<uint8_t>(y)[x * nc + cv_c]
                                                      : m.ptr<uint16_t>(y)[x * nc + cv_c];
                            wrong += got != want;
                        }
                    }
                }
                EXPECT_EQ(wrong, 0);
            }
        }
    }
}

TEST(PngRows, SameBytesWhateverTheThreadsAndBands) {
    // Many segments (4 rows each), written on one thread and on two, one row per call and all
    // rows in one call: one file.
    TempDir dir;
    const Image im = display_image(211, 97, 3);
    auto bytes = [&](int threads, int band) {
        const std::string path = dir.file("t.png");
        tbb::task_arena arena(threads);
        Result<void> w;
        arena.execute([&] { w = write_in_bands(path, im, 8, 4, band); });
        EXPECT_TRUE(w.ok()) << w.error();
        auto r = read_file(path);
        return r.ok() ? *r : std::string();
    };
    const std::string one = bytes(1, 1);
    ASSERT_FALSE(one.empty());
    EXPECT_TRUE(one == bytes(2, 1));
    EXPECT_TRUE(one == bytes(2, 97));
    EXPECT_TRUE(one == bytes(1, 10));
    // A different split is a different (still valid) file: the split is what fixes the bytes.
    const std::string path = dir.file("d.png");
    ASSERT_TRUE(write_in_bands(path, im, 8, 5, 97).ok());
    auto other = read_file(path);
    ASSERT_TRUE(other.ok());
    EXPECT_FALSE(one == *other);
    EXPECT_FALSE(cv::imread(path, cv::IMREAD_UNCHANGED).empty());
}

}  // namespace
}  // namespace hdr::io
