// SPDX-License-Identifier: MIT
#include "hdr/io/exr.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hdr/core/rng.h"
#include "hdr/io/atomic_file.h"

#include "support/test_support.h"

// The test writes a few special files (uint channels, data-window offsets, luminance/chroma)
// with OpenEXR directly, since our writer does not produce them.

namespace hdr::io {
namespace {

// OpenCV 4.6 keeps its EXR codec off unless this is set (opencv/opencv#21326); it reads the
// variable lazily, at the first EXR call, so setting it during static initialisation is enough.
const bool kOpenCvExrEnabled = ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0) == 0;

/// Random positive and negative values within half's normal range (2^-14 .. 2^15).
Image random_image(int w, int h, int c, uint64_t seed) {
    Image im(w, h, c);
    Rng rng(seed);
    for (float& v : im.data()) {
        const float mag =
            std::ldexp(1.0f + rng.uniform_float(), static_cast<int>(rng.uniform_u32(28)) - 13);
        v = rng.uniform_u32(4) == 0 ? -mag : mag;
    }
    return im;
}

/// A smooth image (what lossy codecs are designed for), values in about [0.05, 4].
Image smooth_image(int w, int h, int c) {
    Image im(w, h, c);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int k = 0; k < c; ++k) {
                im.at(x, y, k) = 0.05f + 2.0f * (1.0f + std::sin(0.07f * x + 0.05f * y + k));
            }
        }
    }
    return im;
}

WriteOptions options(bool half, ExrCompression c) {
    WriteOptions o;
    o.half = half;
    o.exr_compression = c;
    return o;
}

using test::expect_error;

struct MinMax {
    float min = std::numeric_limits<float>::infinity();
    float max = -std::numeric_limits<float>::infinity();
};

MinMax min_max(const Image& im, int channels) {
    MinMax m;
    for (size_t i = 0; i < im.pixel_count(); ++i) {
        for (int c = 0; c < channels; ++c) {
            const float v = im.data()[i * im.channels() + c];
            m.min = std::min(m.min, v);
            m.max = std::max(m.max, v);
        }
    }
    return m;
}

constexpr ExrCompression kLossless[] = {ExrCompression::kNone,
                                        ExrCompression::kRle,
                                        ExrCompression::kZips,
                                        ExrCompression::kZip,
                                        ExrCompression::kPiz};

TEST(Exr, FloatRoundTripIsExactWithLosslessCompression) {
    test::TempDir dir;
    for (int channels : {1, 3, 4}) {
        const Image im = random_image(23, 19, channels, 10 + channels);
        for (ExrCompression c : kLossless) {
            const std::string path = dir.file(std::string("f") + std::to_string(channels) + "_" +
                                              std::to_string(static_cast<int>(c)) + ".exr");
            ASSERT_TRUE(write_exr(path, im, options(false, c)).ok()) << path;
            Result<Image> back = read_exr(path);
            ASSERT_TRUE(back.ok()) << back.error();
            ASSERT_EQ(back->channels(), channels);
            EXPECT_EQ(test::max_abs_diff(im, *back), 0.0) << path;
        }
    }
}

TEST(Exr, HalfRoundTripRoundsToNearestHalf) {
    test::TempDir dir;
    // The writer hands half rows to OpenEXR in bands of 256 (exr.cpp): the tall image takes
    // three, the last one partial (256 + 256 + 88 rows), and must come back as one image.
    for (const Image& im : {random_image(31, 17, 3, 7), random_image(5, 600, 3, 8)}) {
        for (ExrCompression c : kLossless) {
            const std::string path = dir.file(std::string("h") + std::to_string(im.height()) + "_" +
                                              std::to_string(static_cast<int>(c)) + ".exr");
            {
                Result<void> w = write_exr(path, im, options(true, c));
                ASSERT_TRUE(w.ok()) << w.error();
            }
            Result<Image> back = read_exr(path);
            ASSERT_TRUE(back.ok()) << back.error();
            // Exactly the nearest half: within half an ulp, i.e. relative error <= 2^-11.
            EXPECT_LE(test::max_rel_diff(im, *back), std::ldexp(1.0, -11)) << path;
            for (size_t i = 0; i < im.data().size(); ++i) {
                ASSERT_EQ(back->data()[i], static_cast<float>(Imath::half(im.data()[i]))) << i;
            }
        }
    }
}

double mean_rel_diff(const Image& a, const Image& b) {
    double sum = 0.0;
    for (size_t i = 0; i < a.data().size(); ++i) {
        sum += std::abs(a.data()[i] - b.data()[i]) / std::abs(a.data()[i]);
    }
    return sum / static_cast<double>(a.data().size());
}

TEST(Exr, LossyCompressionsStayClose) {
    test::TempDir dir;
    const Image im = smooth_image(64, 48, 3);

    // PXR24 keeps 16 mantissa bits of floats and B44 packs 4x4 half blocks: both are close.
    // DWA is perceptual (DCT, default level 45) and looser on dark values, so it gets a looser
    // per-pixel bound and a tight mean bound. The point: the data survive every codec.
    struct Case {
        ExrCompression c;
        double max_rel;
    };

    const Case cases[] = {{ExrCompression::kPxr24, 0.01},
                          {ExrCompression::kB44, 0.02},
                          {ExrCompression::kB44a, 0.02},
                          {ExrCompression::kDwaa, 0.1},
                          {ExrCompression::kDwab, 0.1}};
    for (bool half : {true, false}) {
        for (const Case& k : cases) {
            const std::string path = dir.file(std::string(half ? "h" : "f") +
                                              std::to_string(static_cast<int>(k.c)) + ".exr");
            ASSERT_TRUE(write_exr(path, im, options(half, k.c)).ok()) << path;
            Result<Image> back = read_exr(path);
            ASSERT_TRUE(back.ok()) << back.error();
            EXPECT_LE(test::max_rel_diff(im, *back, 0.05), k.max_rel) << path;
            EXPECT_LE(mean_rel_diff(im, *back), 0.005) << path;
        }
    }
}

TEST(Exr, MetadataRoundTrip) {
    test::TempDir dir;
    Image im = random_image(4, 4, 3, 3);
    im.metadata().set(kMetaPrimaries, "0.708 0.292 0.17 0.797 0.131 0.046 0.3127 0.329");
    im.metadata().set(kMetaPixAspect, "2");
    im.metadata().add(kMetaHeaderLine, "first line");
    im.metadata().add(kMetaHeaderLine, "second line");
    im.metadata().set("owner", "someone");
    im.metadata().set(kMetaSoftware, "test-suite");
    const std::string path = dir.file("m.exr");
    ASSERT_TRUE(write_exr(path, im, options(true, ExrCompression::kZip)).ok());
    Result<Image> back = read_exr(path);
    ASSERT_TRUE(back.ok()) << back.error();
    const Metadata& m = back->metadata();
    ASSERT_TRUE(m.contains(kMetaPrimaries));
    std::istringstream prim(*m.find(kMetaPrimaries));
    const float expected[8] = {0.708f, 0.292f, 0.17f, 0.797f, 0.131f, 0.046f, 0.3127f, 0.329f};
    for (float e : expected) {
        float v = 0;
        prim >> v;
        EXPECT_EQ(v, e);
    }
    ASSERT_TRUE(m.get_double(kMetaPixAspect).has_value());
    EXPECT_DOUBLE_EQ(*m.get_double(kMetaPixAspect), 2.0);
    EXPECT_EQ(m.find_all(kMetaHeaderLine), (std::vector<std::string>{"first line", "second line"}));
    ASSERT_TRUE(m.contains("owner"));
    EXPECT_EQ(*m.find("owner"), "someone");
    ASSERT_TRUE(m.contains(kMetaSoftware));
    EXPECT_EQ(*m.find(kMetaSoftware), "test-suite");
}

TEST(Exr, WithoutPrimariesNoChromaticitiesAreWritten) {
    test::TempDir dir;
    const std::string path = dir.file("n.exr");
    ASSERT_TRUE(write_exr(path, random_image(2, 2, 3, 4), {}).ok());
    Result<Image> back = read_exr(path);
    ASSERT_TRUE(back.ok());
    EXPECT_FALSE(back->metadata().contains(kMetaPrimaries));
    EXPECT_TRUE(back->metadata().contains(kMetaSoftware));  // we sign what we write
}

TEST(Exr, MalformedPrimariesMetadataIsAnError) {
    test::TempDir dir;
    Image im(2, 2, 3);
    im.metadata().set(kMetaPrimaries, "0.64 0.33 oops");
    const std::string path = dir.file("bad.exr");
    Result<void> r = write_exr(path, im, {});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r.error().message.find(path), std::string::npos);
    EXPECT_EQ(dir.entry_count(), 0u);  // nothing left behind
}

TEST(Exr, ReadsUintChannelsAndDataWindowOffsets) {
    test::TempDir dir;
    const std::string path = dir.file("uint.exr");
    // Data window (10, 20) - (13, 22): 4 x 3 pixels inside a 100 x 100 display window.
    const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(99, 99));
    const Imath::Box2i data(Imath::V2i(10, 20), Imath::V2i(13, 22));
    Imf::Header header(display, data);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const char* n : {"R", "G", "B"}) {
        header.channels().insert(n, Imf::Channel(Imf::UINT));
    }
    std::vector<uint32_t> px(4 * 3 * 3);
    for (size_t i = 0; i < px.size(); ++i) {
        px[i] = static_cast<uint32_t>(1000 * i + 7);
    }
    Imf::FrameBuffer fb;
    for (int c = 0; c < 3; ++c) {
        fb.insert(c == 0   ? "R"
                  : c == 1 ? "G"
                           : "B",
                  Imf::Slice::Make(Imf::UINT, px.data() + c, data, 12, 48));
    }
    {
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(3);
    }
    Result<Image> im = read_exr(path);
    ASSERT_TRUE(im.ok()) << im.error();
    ASSERT_EQ(im->width(), 4);
    ASSERT_EQ(im->height(), 3);
    ASSERT_EQ(im->channels(), 3);
    for (size_t i = 0; i < px.size(); ++i) {
        EXPECT_EQ(im->data()[i], static_cast<float>(px[i])) << i;
    }
}

TEST(Exr, ReadsLuminanceOnlyAndLuminanceChroma) {
    test::TempDir dir;
    const int w = 8;
    const int h = 6;
    std::vector<Imf::Rgba> px(w * h);
    for (int i = 0; i < w * h; ++i) {
        const float v = 0.25f + 0.01f * i;
        px[i] = Imf::Rgba(v, v, v, 1.0f);  // grey, so luminance/chroma is lossless up to half
    }
    for (Imf::RgbaChannels mode : {Imf::WRITE_Y, Imf::WRITE_YC, Imf::WRITE_YCA}) {
        const std::string path =
            dir.file(std::string("y") + std::to_string(static_cast<int>(mode)) + ".exr");
        {
            Imf::RgbaOutputFile out(path.c_str(), w, h, mode);
            out.setFrameBuffer(px.data(), 1, w);
            out.writePixels(h);
        }
        Result<Image> im = read_exr(path);
        ASSERT_TRUE(im.ok()) << im.error();
        const int expect_channels = mode == Imf::WRITE_Y ? 1 : mode == Imf::WRITE_YC ? 3 : 4;
        ASSERT_EQ(im->channels(), expect_channels) << path;
        for (int i = 0; i < w * h; ++i) {
            for (int c = 0; c < std::min(3, expect_channels); ++c) {
                EXPECT_NEAR(im->data()[i * expect_channels + c], float(px[i].r), 2e-3) << path;
            }
        }
    }
}

TEST(Exr, UnsupportedChannelSetListsTheChannels) {
    test::TempDir dir;
    const std::string path = dir.file("xy.exr");
    Imf::Header header(2, 2);
    header.channels().insert("U", Imf::Channel(Imf::HALF));
    header.channels().insert("V", Imf::Channel(Imf::HALF));
    {
        Imf::OutputFile out(path.c_str(), header);
        std::vector<Imath::half> buf(4, Imath::half(1.0f));
        Imf::FrameBuffer fb;
        fb.insert("U", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(buf.data()), 2, 4));
        fb.insert("V", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(buf.data()), 2, 4));
        out.setFrameBuffer(fb);
        out.writePixels(2);
    }
    Result<Image> im = read_exr(path);
    expect_error(im, ErrorCode::kUnsupported, path);
    EXPECT_NE(im.error().message.find("U, V"), std::string::npos) << im.error();
}

TEST(Exr, OpenCvReadsOurFiles) {
    ASSERT_TRUE(kOpenCvExrEnabled);
    test::TempDir dir;
    const Image im = random_image(12, 7, 3, 21);
    for (bool half : {false, true}) {
        const std::string path = dir.file(half ? "cv_half.exr" : "cv_float.exr");
        ASSERT_TRUE(write_exr(path, im, options(half, ExrCompression::kPiz)).ok());
        const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
        ASSERT_EQ(m.type(), CV_32FC3) << path;
        ASSERT_EQ(m.cols, 12);
        ASSERT_EQ(m.rows, 7);
        for (int y = 0; y < 7; ++y) {
            for (int x = 0; x < 12; ++x) {
                const cv::Vec3f bgr = m.at<cv::Vec3f>(y, x);
                for (int c = 0; c < 3; ++c) {
                    const float v = im.at(x, y, c);
                    const float expect = half ? static_cast<float>(Imath::half(v)) : v;
                    ASSERT_EQ(bgr[2 - c], expect) << path << " " << x << "," << y << "," << c;
                }
            }
        }
    }
}

// Facts from ../shared/data/hdr/README.txt (openexr-images, ILM).
TEST(ExrRealFiles, DeskRgbaHalfPiz) {
    Result<Image> im = read_exr(test::shared_data("hdr/Desk.exr"));
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->width(), 644);
    EXPECT_EQ(im->height(), 874);
    EXPECT_EQ(im->channels(), 4);
    const MinMax m = min_max(*im, 3);
    EXPECT_NEAR(m.min, -0.0119, 0.0005);  // the README's small negative values
    EXPECT_NEAR(m.max, 234.0, 1.0);
}

TEST(ExrRealFiles, CannonRgbHalfB44) {
    Result<Image> im = read_exr(test::shared_data("hdr/Cannon.exr"));
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->width(), 780);
    EXPECT_EQ(im->height(), 566);
    EXPECT_EQ(im->channels(), 3);
    EXPECT_NEAR(min_max(*im, 3).max, 2.64, 0.01);
    ASSERT_TRUE(im->metadata().contains("owner"));
    EXPECT_EQ(*im->metadata().find("owner"), "Copyright 2006 Industrial Light & Magic");
}

TEST(ExrRealFiles, BrightRingsRgbHalfZip) {
    Result<Image> im = read_exr(test::shared_data("hdr/BrightRings.exr"));
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->width(), 800);
    EXPECT_EQ(im->height(), 800);
    EXPECT_EQ(im->channels(), 3);
    const MinMax m = min_max(*im, 3);
    EXPECT_NEAR(m.min, 0.5, 0.001);
    EXPECT_NEAR(m.max, 1025.0, 1.0);
}

TEST(ExrRealFiles, DeskSurvivesAFloatRewrite) {
    test::TempDir dir;
    Result<Image> im = read_exr(test::shared_data("hdr/Desk.exr"));
    ASSERT_TRUE(im.ok());
    const std::string path = dir.file("desk.exr");
    ASSERT_TRUE(write_exr(path, *im, options(false, ExrCompression::kPiz)).ok());
    Result<Image> back = read_exr(path);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(test::max_abs_diff(*im, *back), 0.0);
}

TEST(ExrBadInput, Truncated) {
    test::TempDir dir;
    Result<std::string> bytes = read_file(test::shared_data("hdr/Desk.exr"));
    ASSERT_TRUE(bytes.ok());
    for (size_t keep : {size_t{8}, size_t{300}, bytes->size() / 2, bytes->size() - 1}) {
        const std::string path = dir.file(std::string("trunc") + std::to_string(keep) + ".exr");
        std::ofstream(path, std::ios::binary) << bytes->substr(0, keep);
        expect_error(read_exr(path), ErrorCode::kCorruptData, path);
    }
}

TEST(ExrBadInput, GarbageEmptyMissingDirectory) {
    test::TempDir dir;
    const std::string garbage = dir.file("garbage.exr");
    std::ofstream(garbage, std::ios::binary) << "this is not an OpenEXR file at all\n";
    expect_error(read_exr(garbage), ErrorCode::kCorruptData, garbage);
    const std::string empty = dir.file("empty.exr");
    std::ofstream(empty, std::ios::binary).close();
    expect_error(read_exr(empty), ErrorCode::kCorruptData, empty);
    const std::string missing = dir.file("missing.exr");
    expect_error(read_exr(missing), ErrorCode::kIoError, missing);
    const std::string sub = dir.file("sub.exr");
    std::filesystem::create_directory(sub);
    expect_error(read_exr(sub), ErrorCode::kIoError, sub);
}

TEST(ExrBadInput, AbsurdDataWindowIsRefused) {
    test::TempDir dir;
    // A valid header claiming 60000 x 60000 RGB, then no pixel data at all: the reader must
    // refuse before allocating ~40 GB.
    const std::string path = dir.file("huge.exr");
    {
        Imf::Header header(60000, 60000);
        header.compression() = Imf::ZIP_COMPRESSION;
        header.channels().insert("R", Imf::Channel(Imf::HALF));
        header.channels().insert("G", Imf::Channel(Imf::HALF));
        header.channels().insert("B", Imf::Channel(Imf::HALF));
        Imf::OutputFile out(path.c_str(), header);  // closed without writing pixels
    }
    expect_error(read_exr(path), ErrorCode::kCorruptData, path);
}

TEST(ExrWrite, RejectsTwoChannelsAndLeavesNothing) {
    test::TempDir dir;
    const std::string path = dir.file("two.exr");
    Result<void> r = write_exr(path, Image(2, 2, 2), {});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    EXPECT_NE(r.error().message.find(path), std::string::npos);
    EXPECT_EQ(dir.entry_count(), 0u);
}

TEST(ExrWrite, MissingDirectoryIsAnIoError) {
    test::TempDir dir;
    const std::string path = dir.file("no/such/dir/out.exr");
    Result<void> r = write_exr(path, Image(2, 2, 3), {});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kIoError);
    EXPECT_NE(r.error().message.find(path), std::string::npos);
}

}  // namespace
}  // namespace hdr::io
