// SPDX-License-Identifier: MIT
#include "hdr/io/ldr.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdr/core/rng.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/stack_file.h"

#include "support/test_support.h"

namespace hdr::io {
namespace {

LdrImage random_codes(int w, int h, int c, int bits, uint64_t seed) {
    LdrImage im;
    im.width = w;
    im.height = h;
    im.channels = c;
    im.bits = bits;
    im.data.resize(static_cast<size_t>(w) * h * c);
    Rng rng(seed);
    for (uint16_t& v : im.data) {
        v = static_cast<uint16_t>(rng.uniform_u32(static_cast<uint32_t>(im.levels())));
    }
    im.data[0] = 0;
    im.data[1] = static_cast<uint16_t>(im.levels() - 1);
    return im;
}

using test::expect_error;

TEST(Ldr, CodeValuesRoundTripExactlyThroughPngAndTiff) {
    test::TempDir dir;
    for (const char* ext : {".png", ".tif"}) {
        for (int bits : {8, 16}) {
            for (int channels : {1, 3}) {
                const LdrImage im = random_codes(13, 7, channels, bits, bits + channels);
                const std::string path = dir.file(std::string("c") + std::to_string(bits) + "_" +
                                                  std::to_string(channels) + ext);
                Result<void> w = write_ldr(path, im);
                ASSERT_TRUE(w.ok()) << w.error();
                Result<LdrImage> back = read_ldr(path);
                ASSERT_TRUE(back.ok()) << back.error();
                EXPECT_EQ(back->bits, bits) << path;
                EXPECT_EQ(back->channels, channels) << path;
                EXPECT_EQ(back->width, 13);
                EXPECT_EQ(back->height, 7);
                EXPECT_EQ(back->data, im.data) << path;
            }
        }
    }
}

TEST(Ldr, PureRedReadsAsRedNotBlue) {
    test::TempDir dir;
    Image red(4, 2, 3);
    for (size_t i = 0; i < red.pixel_count(); ++i) {
        red.data()[i * 3] = 1.0f;
    }
    for (const char* name : {"red.png", "red.tif", "red.jpg"}) {
        const std::string path = dir.file(name);
        ASSERT_TRUE(write_ldr(path, red, 8, 95).ok()) << path;
        // OpenCV itself sees a red file: BGR = (0, 0, 255).
        const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
        ASSERT_EQ(m.type(), CV_8UC3) << path;
        EXPECT_LT(m.at<cv::Vec3b>(0, 0)[0], 5) << path;
        EXPECT_GT(m.at<cv::Vec3b>(0, 0)[2], 250) << path;
        Result<LdrImage> codes = read_ldr(path);
        ASSERT_TRUE(codes.ok()) << codes.error();
        EXPECT_GT(codes->at(1, 1, 0), 250) << path;
        EXPECT_LT(codes->at(1, 1, 2), 5) << path;
    }
}

TEST(Ldr, FloatWriteClampsAndRounds) {
    test::TempDir dir;
    Image im(6, 1, 1);
    const float in[6] = {-0.5f, 0.0f, 0.5f, 1.0f / 255.0f * 2.4f, 1.0f, 7.0f};
    std::copy(in, in + 6, im.data().begin());
    for (int bits : {8, 16}) {
        const std::string path = dir.file(std::string("g") + std::to_string(bits) + ".png");
        ASSERT_TRUE(write_ldr(path, im, bits, 95).ok());
        Result<LdrImage> codes = read_ldr(path);
        ASSERT_TRUE(codes.ok());
        const int max = (1 << bits) - 1;
        for (int x = 0; x < 6; ++x) {
            const float clamped = std::min(std::max(in[x], 0.0f), 1.0f);
            EXPECT_EQ(codes->at(x, 0, 0), std::lround(clamped * max)) << bits << " bits, x " << x;
        }
        Result<Image> f = read_ldr_float(path);
        ASSERT_TRUE(f.ok());
        EXPECT_EQ(f->at(5, 0), 1.0f);
        EXPECT_FLOAT_EQ(f->at(2, 0), static_cast<float>(codes->at(2, 0, 0)) / max);
    }
}

TEST(Ldr, SixteenBitFloatRoundTripIsWithinHalfAStep) {
    test::TempDir dir;
    Image im(9, 5, 3);
    Rng rng(5);
    for (float& v : im.data()) {
        v = rng.uniform_float();
    }
    const std::string path = dir.file("f16.tif");
    ASSERT_TRUE(write_ldr(path, im, 16, 95).ok());
    Result<Image> back = read_ldr_float(path);
    ASSERT_TRUE(back.ok());
    EXPECT_LE(test::max_abs_diff(im, *back), 0.5 / 65535.0 + 1e-7);
}

TEST(Ldr, RgbaPngDropsAlphaOnRead) {
    test::TempDir dir;
    const std::string path = dir.file("rgba.png");
    // BGRA (10, 20, 30, 40) in OpenCV's order is RGB (30, 20, 10).
    cv::Mat m(2, 2, CV_8UC4, cv::Scalar(10, 20, 30, 40));
    ASSERT_TRUE(cv::imwrite(path, m));
    Result<LdrImage> codes = read_ldr(path);
    ASSERT_TRUE(codes.ok()) << codes.error();
    EXPECT_EQ(codes->channels, 3);
    EXPECT_EQ(codes->at(1, 1, 0), 30);
    EXPECT_EQ(codes->at(1, 1, 1), 20);
    EXPECT_EQ(codes->at(1, 1, 2), 10);
}

TEST(Ldr, JpegIsEightBitOnly) {
    test::TempDir dir;
    const std::string path = dir.file("deep.jpg");
    Result<void> r = write_ldr(path, Image(2, 2, 3, 0.5f), 16, 95);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    EXPECT_NE(r.error().message.find(path), std::string::npos);
    EXPECT_EQ(dir.entry_count(), 0u);
}

TEST(Ldr, BadWriteArguments) {
    test::TempDir dir;
    const std::string exr = dir.file("x.exr");
    Result<void> r = write_ldr(exr, Image(2, 2, 3), 8, 95);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    const std::string png = dir.file("x.png");
    r = write_ldr(png, Image(2, 2, 3), 12, 95);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    LdrImage big = random_codes(2, 2, 3, 8, 1);
    big.data[3] = 300;
    r = write_ldr(png, big);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r.error().message.find("300"), std::string::npos);
    EXPECT_EQ(dir.entry_count(), 0u);
}

TEST(LdrBadInput, FloatTiffIsRejectedClearly) {
    test::TempDir dir;
    const std::string path = dir.file("float.tif");
    ASSERT_TRUE(cv::imwrite(path, cv::Mat(2, 2, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5))));
    Result<LdrImage> r = read_ldr(path);
    expect_error(r, ErrorCode::kUnsupported, path);
    EXPECT_NE(r.error().message.find("float"), std::string::npos) << r.error();
}

TEST(LdrBadInput, TruncatedGarbageEmptyMissingDirectory) {
    test::TempDir dir;
    const std::string good = dir.file("good.png");
    ASSERT_TRUE(write_ldr(good, random_codes(64, 64, 3, 8, 9)).ok());
    Result<std::string> read = read_file(good);
    ASSERT_TRUE(read.ok());
    const std::string& bytes = *read;
    const std::string trunc = dir.file("trunc.png");
    std::ofstream(trunc, std::ios::binary) << bytes.substr(0, 40);
    expect_error(read_ldr(trunc), ErrorCode::kCorruptData, trunc);
    const std::string garbage = dir.file("garbage.jpg");
    std::ofstream(garbage, std::ios::binary) << "definitely not a jpeg";
    expect_error(read_ldr(garbage), ErrorCode::kCorruptData, garbage);
    const std::string empty = dir.file("empty.png");
    std::ofstream(empty, std::ios::binary).close();
    expect_error(read_ldr(empty), ErrorCode::kCorruptData, empty);
    const std::string missing = dir.file("missing.png");
    expect_error(read_ldr(missing), ErrorCode::kIoError, missing);
    const std::string sub = dir.file("sub.tif");
    std::filesystem::create_directory(sub);
    expect_error(read_ldr(sub), ErrorCode::kIoError, sub);
}

// The consuming overload quantises into the image's own buffer: the same files as the const&
// overload for every channel count, depth and format, including out-of-range and NaN values.
TEST(Ldr, ConsumingWriteGivesTheSameFiles) {
    test::TempDir dir;
    Rng rng(5);
    for (int c : {1, 3, 4}) {
        Image im(37, 23, c);
        for (float& v : im.data()) {
            v = 1.2f * rng.uniform_float() - 0.1f;  // some below 0 and above 1
        }
        im.data()[3] = std::nanf("");
        for (int bits : {8, 16}) {
            for (const char* ext : {".png", ".tif", ".jpg"}) {
                if (std::string(ext) == ".jpg" && (bits == 16 || c == 4)) {
                    continue;
                }
                const std::string tag = std::to_string(c) + "_" + std::to_string(bits) + ext;
                const std::string a = dir.file("ref_" + tag);
                const std::string b = dir.file("moved_" + tag);
                ASSERT_TRUE(write_ldr(a, im, bits, 90).ok()) << tag;
                Image copy = im;
                ASSERT_TRUE(write_ldr(b, std::move(copy), bits, 90).ok()) << tag;
                auto ra = read_file(a);
                auto rb = read_file(b);
                ASSERT_TRUE(ra.ok() && rb.ok());
                EXPECT_EQ(*ra, *rb) << tag;
            }
        }
    }
}

}  // namespace
}  // namespace hdr::io

namespace hdr::io {
namespace {

/// What read_ldr gave before its direct JPEG path: cv::imdecode (IMREAD_UNCHANGED), BGR to RGB.
LdrImage through_imdecode(const std::string& path) {
    const Result<std::string> bytes = read_file(path);
    EXPECT_TRUE(bytes.ok());
    const cv::Mat buf(1, static_cast<int>(bytes->size()), CV_8U, const_cast<char*>(bytes->data()));
    cv::Mat mat = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
    LdrImage out;
    if (mat.empty()) {
        return out;
    }
    if (mat.channels() == 3) {
        cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
    }
    out.width = mat.cols;
    out.height = mat.rows;
    out.channels = mat.channels();
    out.bits = 8;
    for (int y = 0; y < mat.rows; ++y) {
        const uint8_t* row = mat.ptr<uint8_t>(y);
        out.data.insert(out.data.end(), row, row + static_cast<size_t>(mat.cols) * out.channels);
    }
    return out;
}

void expect_as_imdecode(const std::string& path) {
    SCOPED_TRACE(path);
    const LdrImage want = through_imdecode(path);
    ASSERT_FALSE(want.data.empty());
    Result<LdrImage> got = read_ldr(path);
    ASSERT_TRUE(got.ok()) << got.error();
    EXPECT_EQ(got->width, want.width);
    EXPECT_EQ(got->height, want.height);
    EXPECT_EQ(got->channels, want.channels);
    EXPECT_EQ(got->bits, 8);
    EXPECT_TRUE(got->data == want.data);
}

// read_ldr decodes JPEG with libjpeg directly (ldr_read.cpp): the pixels must be OpenCV's, on
// real camera files (a St. Louis and a Canon S45 frame), on colour (4:2:0, progressive) and grey
// files that we write, and on a truncated file (a libjpeg warning: it takes the
// imdecode path, which fills the missing rows as before).
TEST(LdrJpeg, DirectDecodeGivesOpenCvsPixels) {
    expect_as_imdecode(test::shared_data("stacks/stlouis_arch/StLouisArchMultExpEV-4.72.jpeg"));
    expect_as_imdecode(test::shared_data("stacks/canon_s45/img07.jpg"));
    test::TempDir dir;
    const LdrImage colour = random_codes(67, 45, 3, 8, 5);
    const LdrImage grey = random_codes(33, 20, 1, 8, 6);
    ASSERT_TRUE(write_ldr(dir.file("420.jpg"), colour, 90).ok());  // libjpeg's 4:2:0
    expect_as_imdecode(dir.file("420.jpg"));
    const std::string progressive = dir.file("progressive.jpg");
    cv::Mat bgr(colour.height, colour.width, CV_8UC3);
    for (size_t i = 0; i < colour.data.size(); ++i) {
        bgr.data[i] = static_cast<uint8_t>(colour.data[i]);
    }
    ASSERT_TRUE(cv::imwrite(progressive, bgr, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
    expect_as_imdecode(progressive);
    ASSERT_TRUE(write_ldr(dir.file("grey.jpg"), grey, 90).ok());
    expect_as_imdecode(dir.file("grey.jpg"));
    // Truncated to half: libjpeg warns ("premature end of data") and pads the rest.
    const Result<std::string> whole = read_file(dir.file("420.jpg"));
    ASSERT_TRUE(whole.ok());
    {
        std::ofstream cut(dir.file("cut.jpg"), std::ios::binary);
        cut.write(whole->data(), static_cast<std::streamsize>(whole->size() / 2));
    }
    expect_as_imdecode(dir.file("cut.jpg"));
}

/// read_stack_frames' frames hold read_stack_images' codes, as bytes when `bytes`.
void expect_frames_as_images(const std::vector<std::string>& paths, bool bytes) {
    Result<std::vector<CodeImage>> images = read_stack_images(paths);
    Result<std::vector<CodeFrame>> frames = read_stack_frames(paths);
    ASSERT_TRUE(images.ok() && frames.ok()) << paths[0];
    ASSERT_EQ(frames->size(), images->size());
    for (size_t k = 0; k < frames->size(); ++k) {
        const CodeImage& im = (*images)[k];
        const CodeView v = (*frames)[k].view();
        EXPECT_EQ(v.codes8 != nullptr, bytes) << paths[k];
        ASSERT_EQ(v.width, im.width);
        ASSERT_EQ(v.height, im.height);
        ASSERT_EQ(v.channels, im.channels);
        ASSERT_EQ(v.bits, im.bits);
        ASSERT_EQ(v.size, im.data.size());
        for (size_t i = 0; i < v.size; ++i) {
            ASSERT_EQ(v.codes8 ? v.codes8[i] : v.codes16[i], im.data[i]) << paths[k] << " " << i;
        }
    }
}

TEST(LdrJpeg, StackFramesAsBytesHoldReadLdrsCodes) {
    test::TempDir dir;
    const LdrImage colour = random_codes(67, 45, 3, 8, 5);
    const LdrImage other = random_codes(67, 45, 3, 8, 7);
    const LdrImage grey = random_codes(67, 45, 1, 8, 6);
    ASSERT_TRUE(write_ldr(dir.file("a.jpg"), colour, 90).ok());
    ASSERT_TRUE(write_ldr(dir.file("b.jpg"), other, 90).ok());
    ASSERT_TRUE(write_ldr(dir.file("a.png"), other).ok());
    ASSERT_TRUE(write_ldr(dir.file("g1.jpg"), grey, 90).ok());
    ASSERT_TRUE(write_ldr(dir.file("g2.jpg"), grey, 80).ok());
    const Result<std::string> whole = read_file(dir.file("b.jpg"));
    ASSERT_TRUE(whole.ok());
    {
        std::ofstream cut(dir.file("cut.jpg"), std::ios::binary);
        cut.write(whole->data(), static_cast<std::streamsize>(whole->size() / 2));
    }
    // JPEGs the direct decode takes: bytes. A PNG, or a damaged JPEG that goes to imdecode,
    // puts the whole stack in 16-bit storage, with the same codes.
    expect_frames_as_images({dir.file("a.jpg"), dir.file("b.jpg")}, true);
    expect_frames_as_images({dir.file("g1.jpg"), dir.file("g2.jpg")}, true);
    expect_frames_as_images({dir.file("a.jpg"), dir.file("a.png")}, false);
    expect_frames_as_images({dir.file("a.jpg"), dir.file("cut.jpg")}, false);
    // The same errors as read_stack_images.
    for (const std::vector<std::string>& bad :
         {std::vector<std::string>{dir.file("a.jpg"), dir.file("g1.jpg")},
          std::vector<std::string>{dir.file("a.jpg"), dir.file("missing.jpg")}}) {
        Result<std::vector<CodeImage>> images = read_stack_images(bad);
        Result<std::vector<CodeFrame>> frames = read_stack_frames(bad);
        ASSERT_FALSE(images.ok());
        ASSERT_FALSE(frames.ok());
        EXPECT_EQ(frames.error().code, images.error().code);
        EXPECT_EQ(frames.error().to_string(), images.error().to_string());
    }
}

}  // namespace
}  // namespace hdr::io
