// SPDX-License-Identifier: MIT
#include "hdr/io/image_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hdr/core/rng.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/ldr.h"

#include "support/test_support.h"

namespace hdr::io {
namespace {

Image ramp(int w, int h, int c, float scale) {
    Image im(w, h, c);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int k = 0; k < c; ++k) {
                im.at(x, y, k) = scale * static_cast<float>(1 + x + 3 * y + 7 * k) /
                                 static_cast<float>(w + 3 * h + 7 * c);
            }
        }
    }
    return im;
}

void write_raw(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

using test::expect_error;

TEST(FormatFromExtension, KnownExtensionsCaseInsensitive) {
    const std::pair<const char*, FileFormat> cases[] = {
        {"a.hdr", FileFormat::kRgbe},
        {"a.PIC", FileFormat::kRgbe},
        {"dir.x/a.rgbe", FileFormat::kRgbe},
        {"a.Exr", FileFormat::kExr},
        {"a.pfm", FileFormat::kPfm},
        {"a.PNG", FileFormat::kPng},
        {"a.jpg", FileFormat::kJpeg},
        {"a.JPEG", FileFormat::kJpeg},
        {"a.tif", FileFormat::kTiff},
        {"a.TIFF", FileFormat::kTiff},
    };
    for (const auto& [path, format] : cases) {
        Result<FileFormat> f = format_from_extension(path);
        ASSERT_TRUE(f.ok()) << path;
        EXPECT_EQ(*f, format) << path;
    }
}

TEST(FormatFromExtension, UnknownListsTheKnownOnes) {
    for (const char* path : {"a.bmp", "noext", "a.exr.bak"}) {
        Result<FileFormat> f = format_from_extension(path);
        ASSERT_FALSE(f.ok()) << path;
        EXPECT_EQ(f.error().code, ErrorCode::kUnsupported);
        EXPECT_NE(f.error().message.find(path), std::string::npos) << f.error();
        EXPECT_NE(f.error().message.find(".hdr .pic .rgbe .exr .pfm"), std::string::npos)
            << f.error();
    }
}

TEST(FormatFromContent, Signatures) {
    EXPECT_EQ(format_from_content("\x89PNG\r\n\x1a\n...."), FileFormat::kPng);
    EXPECT_EQ(format_from_content("\xff\xd8\xff\xe0"), FileFormat::kJpeg);
    EXPECT_EQ(format_from_content(std::string_view("II*\0", 4)), FileFormat::kTiff);
    EXPECT_EQ(format_from_content(std::string_view("MM\0*", 4)), FileFormat::kTiff);
    EXPECT_EQ(format_from_content("\x76\x2f\x31\x01\x02"), FileFormat::kExr);
    EXPECT_EQ(format_from_content("PF\n4 4\n-1\n"), FileFormat::kPfm);
    EXPECT_EQ(format_from_content("Pf 4 4 -1\n"), FileFormat::kPfm);
    EXPECT_EQ(format_from_content("#?RADIANCE\n"), FileFormat::kRgbe);
    EXPECT_EQ(format_from_content("PFX"), std::nullopt);
    EXPECT_EQ(format_from_content("FORMAT=32-bit_rle_rgbe\n"), std::nullopt);
    EXPECT_EQ(format_from_content(""), std::nullopt);
}

TEST(ExrCompressionNames, ParseAndPrintRoundTrip) {
    for (const char* name :
         {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
        Result<ExrCompression> c = parse_exr_compression(name);
        ASSERT_TRUE(c.ok()) << name;
        EXPECT_STREQ(to_string(*c), name);
    }
    EXPECT_EQ(*parse_exr_compression("PIZ"), ExrCompression::kPiz);
    Result<ExrCompression> bad = parse_exr_compression("lzw");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(bad.error().message.find("lzw"), std::string::npos);
    EXPECT_NE(bad.error().message.find("none, rle, zips, zip, piz"), std::string::npos);
}

TEST(WriteOptions, Validate) {
    EXPECT_TRUE(WriteOptions{}.validate().ok());
    WriteOptions o;
    o.bits = 12;
    EXPECT_EQ(o.validate().error().code, ErrorCode::kInvalidArgument);
    o = {};
    o.jpeg_quality = 0;
    EXPECT_EQ(o.validate().error().code, ErrorCode::kInvalidArgument);
    o.jpeg_quality = 101;
    EXPECT_FALSE(o.validate().ok());
    o = {};
    o.exr_compression = static_cast<ExrCompression>(42);
    EXPECT_FALSE(o.validate().ok());
}

TEST(ImageIo, DispatchRoundTripsEveryFormat) {
    test::TempDir dir;
    const Image hdr_image = ramp(9, 5, 3, 50.0f);
    const Image ldr_image = ramp(9, 5, 3, 1.0f);
    WriteOptions full;
    full.half = false;

    struct Case {
        const char* name;
        const Image* image;
        WriteOptions options;
        double max_rel;  // bound on the round-trip error, relative (floor 1e-3)
    };

    const Case cases[] = {
        {"a.exr", &hdr_image, full, 0.0},
        {"b.exr", &hdr_image, WriteOptions{}, std::ldexp(1.0, -11)},  // half
        {"c.pfm", &hdr_image, {}, 0.0},
        {"d.hdr", &hdr_image, {}, 0.0},  // RGBE: per-pixel bound below
        {"e.png", &ldr_image, {}, 0.0},  // LDR: absolute bound of half a code value, below
        {"f.tif", &ldr_image, {}, 0.0},
    };
    for (const Case& k : cases) {
        const std::string path = dir.file(k.name);
        Result<void> w = write_image(path, *k.image, k.options);
        ASSERT_TRUE(w.ok()) << w.error();
        Result<Image> back = read_image(path);
        ASSERT_TRUE(back.ok()) << back.error();
        EXPECT_EQ(back->channels(), 3) << path;
        if (std::string(k.name).ends_with(".png") || std::string(k.name).ends_with(".tif")) {
            EXPECT_LE(test::max_abs_diff(*k.image, *back), 0.5 / 255.0 + 1e-7) << path;
        } else if (std::string(k.name).ends_with(".hdr")) {
            // RGBE shares one exponent per pixel: every channel lies within half a mantissa
            // step of the largest channel's scale, at most max * 2^-8 (mantissa >= 128).
            for (size_t i = 0; i < k.image->pixel_count(); ++i) {
                const float* a = k.image->data().data() + 3 * i;
                const float* b = back->data().data() + 3 * i;
                const float max = std::max({a[0], a[1], a[2]});
                for (int c = 0; c < 3; ++c) {
                    ASSERT_LE(std::abs(a[c] - b[c]), max * std::ldexp(1.0f, -8)) << i << " " << c;
                }
            }
        } else {
            EXPECT_LE(test::max_rel_diff(*k.image, *back, 1e-3), k.max_rel) << path;
        }
    }
    EXPECT_EQ(dir.entry_count(), std::size(cases));  // no temporaries left
}

TEST(ImageIo, SixteenBitPngThroughDispatch) {
    test::TempDir dir;
    const Image im = ramp(7, 3, 1, 1.0f);
    WriteOptions o;
    o.bits = 16;
    const std::string path = dir.file("g16.png");
    ASSERT_TRUE(write_image(path, im, o).ok());
    Result<LdrImage> codes = read_ldr(path);
    ASSERT_TRUE(codes.ok());
    EXPECT_EQ(codes->bits, 16);
    EXPECT_EQ(codes->channels, 1);
    Result<Image> back = read_image(path);
    ASSERT_TRUE(back.ok());
    EXPECT_LE(test::max_abs_diff(im, *back), 0.5 / 65535.0 + 1e-7);
}

TEST(ImageIo, AlphaIsDroppedForTargetsWithoutIt) {
    test::TempDir dir;
    Image rgba = ramp(4, 4, 4, 1.0f);
    rgba.metadata().add(kMetaHeaderLine, "kept");
    for (const char* name : {"a.pfm", "a.jpg", "a.hdr"}) {
        const std::string path = dir.file(name);
        Result<void> w = write_image(path, rgba);
        ASSERT_TRUE(w.ok()) << w.error();
        Result<Image> back = read_image(path);
        ASSERT_TRUE(back.ok()) << back.error();
        EXPECT_EQ(back->channels(), 3) << path;
        EXPECT_NEAR(back->at(3, 3, 0), rgba.at(3, 3, 0), 0.02) << path;
        EXPECT_NEAR(back->at(3, 3, 2), rgba.at(3, 3, 2), 0.02) << path;
    }
    for (const char* name : {"b.exr", "b.png", "b.tif"}) {
        const std::string path = dir.file(name);
        ASSERT_TRUE(write_image(path, rgba).ok()) << path;
        Result<Image> back = read_image(path);
        ASSERT_TRUE(back.ok()) << back.error();
        // EXR keeps alpha; the LDR reader returns RGB (code images carry no alpha).
        EXPECT_EQ(back->channels(), std::string(name) == "b.exr" ? 4 : 3) << path;
    }
}

TEST(ImageIo, GreyIsReplicatedForRgbe) {
    test::TempDir dir;
    const Image grey = ramp(5, 4, 1, 3.0f);
    const std::string path = dir.file("grey.hdr");
    ASSERT_TRUE(write_image(path, grey).ok());
    Result<Image> back = read_image(path);
    ASSERT_TRUE(back.ok()) << back.error();
    ASSERT_EQ(back->channels(), 3);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(back->at(4, 3, c), grey.at(4, 3), grey.at(4, 3) / 128.0) << c;
    }
}

TEST(ImageIo, OpenCvReadsOurPngAsTheSameColours) {
    test::TempDir dir;
    Image im(3, 2, 3);
    im.at(0, 0, 0) = 1.0f;  // red
    im.at(1, 0, 1) = 1.0f;  // green
    im.at(2, 0, 2) = 1.0f;  // blue
    im.at(0, 1, 0) = 0.2f;
    im.at(0, 1, 1) = 0.4f;
    im.at(0, 1, 2) = 0.6f;
    const std::string path = dir.file("cv.png");
    ASSERT_TRUE(write_image(path, im).ok());
    const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_8UC3);
    EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // BGR
    EXPECT_EQ(m.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 255, 0));
    EXPECT_EQ(m.at<cv::Vec3b>(0, 2), cv::Vec3b(255, 0, 0));
    EXPECT_EQ(m.at<cv::Vec3b>(1, 0), cv::Vec3b(153, 102, 51));  // round(0.6*255) = 153
}

TEST(ImageIo, MetadataCarriesFromExrToExr) {
    test::TempDir dir;
    Image im = ramp(3, 3, 3, 4.0f);
    im.metadata().set(kMetaPrimaries, "0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329");
    im.metadata().add(kMetaHeaderLine, "made by a test");
    const std::string a = dir.file("a.exr");
    const std::string b = dir.file("b.exr");
    ASSERT_TRUE(write_image(a, im).ok());
    Result<Image> r1 = read_image(a);
    ASSERT_TRUE(r1.ok());
    ASSERT_TRUE(write_image(b, *r1).ok());
    Result<Image> r2 = read_image(b);
    ASSERT_TRUE(r2.ok());
    EXPECT_EQ(r2->metadata(), r1->metadata());
    EXPECT_EQ(r2->metadata().find_all(kMetaHeaderLine), std::vector<std::string>{"made by a test"});
}

TEST(ImageIoBadInput, PngRenamedHdrSaysItLooksLikePng) {
    test::TempDir dir;
    const std::string png = dir.file("real.png");
    ASSERT_TRUE(write_image(png, ramp(4, 4, 3, 1.0f)).ok());
    const std::string hdr = dir.file("fake.hdr");
    std::filesystem::copy_file(png, hdr);
    expect_error(read_image(hdr), ErrorCode::kCorruptData, hdr, "looks like PNG");
    const std::string exr = dir.file("fake.exr");
    std::filesystem::copy_file(png, exr);
    expect_error(read_image(exr), ErrorCode::kCorruptData, exr, "looks like PNG");
}

TEST(ImageIoBadInput, GarbageWithAMandatorySignature) {
    test::TempDir dir;
    for (const char* name : {"g.exr", "g.pfm", "g.png", "g.jpg", "g.tif"}) {
        const std::string path = dir.file(name);
        write_raw(path, "garbage garbage garbage garbage");
        expect_error(
            read_image(path), ErrorCode::kCorruptData, path, "file: a text file (starts 'garbage");
    }
}

TEST(ImageIoBadInput, TruncatedFilesThroughDispatch) {
    test::TempDir dir;
    const Image im = ramp(32, 32, 3, 2.0f);
    for (const char* name : {"t.exr", "t.pfm", "t.png"}) {
        const std::string full = dir.file(std::string("full_") + name);
        ASSERT_TRUE(write_image(full, im).ok());
        Result<std::string> bytes = read_file(full);
        ASSERT_TRUE(bytes.ok());
        const std::string path = dir.file(name);
        write_raw(path, bytes->substr(0, bytes->size() / 2));
        expect_error(read_image(path), ErrorCode::kCorruptData, path);
    }
}

TEST(ImageIoBadInput, EmptyMissingDirectoryUnknownExtension) {
    test::TempDir dir;
    for (const char* name : {"e.hdr", "e.exr", "e.pfm", "e.png"}) {
        const std::string path = dir.file(name);
        write_raw(path, "");
        expect_error(read_image(path), ErrorCode::kCorruptData, path, "empty");
    }
    const std::string missing = dir.file("missing.hdr");
    expect_error(read_image(missing), ErrorCode::kIoError, missing);
    const std::string sub = dir.file("sub.exr");
    std::filesystem::create_directory(sub);
    expect_error(read_image(sub), ErrorCode::kIoError, sub, "directory");
    const std::string unknown = dir.file("x.bmp");
    write_raw(unknown, "BM");
    expect_error(read_image(unknown), ErrorCode::kUnsupported, unknown, ".exr");
}

TEST(ImageIoWrite, BadRequestsLeaveNoFile) {
    test::TempDir dir;
    Result<void> r = write_image(dir.file("x.bmp"), Image(2, 2, 3));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    r = write_image(dir.file("two.exr"), Image(2, 2, 2));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    EXPECT_NE(r.error().message.find("two.exr"), std::string::npos);
    WriteOptions o;
    o.bits = 16;
    r = write_image(dir.file("deep.jpg"), Image(2, 2, 3), o);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    o.bits = 7;
    r = write_image(dir.file("odd.png"), Image(2, 2, 3), o);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(r.error().message.find("odd.png"), std::string::npos);
    r = write_image(dir.file("empty.exr"), Image());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(dir.entry_count(), 0u);
}

TEST(ImageIoWrite, DoesNotClobberTheTargetOnFailure) {
    test::TempDir dir;
    const std::string path = dir.file("keep.exr");
    ASSERT_TRUE(write_image(path, ramp(2, 2, 3, 1.0f)).ok());
    Image bad(2, 2, 3);
    bad.metadata().set(kMetaPrimaries, "not numbers");
    ASSERT_FALSE(write_image(path, bad).ok());
    Result<Image> back = read_image(path);
    ASSERT_TRUE(back.ok());
    EXPECT_LT(test::max_abs_diff(*back, ramp(2, 2, 3, 1.0f)), 1e-3);
    EXPECT_EQ(dir.entry_count(), 1u);
}

}  // namespace
}  // namespace hdr::io

namespace hdr::io {
namespace {

// The regression files of tests/data/io/corrupt/README-exr-pfm-ldr.md.
TEST(CorruptFiles, EachGivesAClearError) {
    const std::pair<const char*, const char*> cases[] = {
        {"exr_truncated.exr", ""},
        {"exr_header_cut.exr", ""},
        {"exr_bad_zip_data.exr", "zlib"},
        {"exr_garbage.exr", "not an OpenEXR file: a text file"},
        {"pfm_truncated.pfm", "truncated"},
        {"pfm_negative_size.pfm", "width/height"},
        {"pfm_huge_size.pfm", "truncated"},
        {"pfm_bad_scale.pfm", "scale"},
        {"pfm_no_raster.pfm", ""},
        {"png_truncated.png", "decode"},
        {"png_renamed.hdr", "looks like PNG"},
    };
    for (const auto& [name, fragment] : cases) {
        const std::string path = test::test_data(std::string("io/corrupt/") + name);
        ASSERT_TRUE(std::filesystem::exists(path)) << path;
        expect_error(read_image(path), ErrorCode::kCorruptData, path, fragment);
    }
}

}  // namespace
}  // namespace hdr::io
