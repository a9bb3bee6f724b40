// SPDX-License-Identifier: MIT
// LDR files hold sRGB code values: decoded to linear light on reading, encoded on writing
// (issue #20: hdr-convert wrote linear values into PNGs and read sRGB codes as radiance).
#include "hdr/pipeline/ldr_transfer.h"

#include <cmath>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"
#include "hdr/io/ldr.h"

#include "support/test_support.h"

namespace hdr::pipeline {
namespace {

// IEC 61966-2-1, written out here independently of tonemap::decode_display.
double srgb_to_linear(double e) {
    return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

TEST(LdrTransfer, DecodesSrgbCodeValuesExactlyAndKeepsAlpha) {
    Image im(4, 1, 4, 0.0f);
    const float codes[4] = {0.0f, 10.0f / 255, 124.0f / 255, 1.0f};
    for (int x = 0; x < 4; ++x) {
        for (int c = 0; c < 4; ++c) {
            im.at(x, 0, c) = codes[x];
        }
    }
    Result<Image> lin = decode_ldr_values(im, tonemap::DisplayParams{});
    ASSERT_TRUE(lin.ok()) << lin.error();
    for (int x = 0; x < 4; ++x) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(lin->at(x, 0, c), srgb_to_linear(codes[x]), 1e-7) << x;
        }
        EXPECT_EQ(lin->at(x, 0, 3), codes[x]);  // alpha is not a colour
    }
    EXPECT_NEAR(lin->at(2, 0, 0), 0.2016, 1e-4);  // code 124 is linear 0.2016, not 0.486
    EXPECT_NEAR(lin->at(1, 0, 0), 10.0 / 255 / 12.92, 1e-9);  // the linear toe
    tonemap::DisplayParams linear;
    linear.transfer = tonemap::TransferFunction::kLinear;
    Result<Image> same = decode_ldr_values(im, linear);
    ASSERT_TRUE(same.ok());
    EXPECT_EQ(same->data()[8], codes[2]);
    tonemap::DisplayParams bad;
    bad.transfer = tonemap::TransferFunction::kGamma;
    bad.gamma = 0.0;
    EXPECT_EQ(decode_ldr_values(im, bad).error().code, ErrorCode::kInvalidArgument);
}

TEST(LdrTransfer, WritesSrgbCodesToLdrFilesAndLinearValuesElsewhere) {
    test::TempDir dir;
    Image im(3, 1, 3, 0.0f);
    const float lin[3] = {0.0f, 0.2f, 1.0f};
    for (int x = 0; x < 3; ++x) {
        for (int c = 0; c < 3; ++c) {
            im.at(x, 0, c) = lin[x];
        }
    }
    const tonemap::DisplayParams srgb;
    ASSERT_TRUE(write_image_encoded(dir.file("a.png"), im, {}, srgb).ok());
    Result<io::LdrImage> codes = io::read_ldr(dir.file("a.png"));
    ASSERT_TRUE(codes.ok()) << codes.error();
    EXPECT_EQ(codes->at(0, 0, 0), 0);
    EXPECT_EQ(codes->at(1, 0, 1), 124);  // 255 * (1.055 * 0.2^(1/2.4) - 0.055) = 123.55
    EXPECT_EQ(codes->at(2, 0, 2), 255);
    io::WriteOptions sixteen;
    sixteen.bits = 16;
    ASSERT_TRUE(write_image_encoded(dir.file("a.tif"), im, sixteen, srgb).ok());
    Result<io::LdrImage> codes16 = io::read_ldr(dir.file("a.tif"));
    ASSERT_TRUE(codes16.ok()) << codes16.error();
    EXPECT_EQ(codes16->at(1, 0, 0), 31754);  // 65535 * 0.484533 = 31753.6
    // HDR outputs keep linear values; the source image is not changed.
    ASSERT_TRUE(write_image_encoded(dir.file("a.pfm"), im, {}, srgb).ok());
    Result<Image> back = io::read_image(dir.file("a.pfm"));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->at(1, 0, 0), 0.2f);
    EXPECT_EQ(im.at(1, 0, 0), 0.2f);
    // Round trip through 16 bits: within the quantisation of the code values.
    Result<Image> read16 = io::read_image(dir.file("a.tif"));
    ASSERT_TRUE(read16.ok());
    Result<Image> lin16 = decode_ldr_values(std::move(*read16), srgb);
    ASSERT_TRUE(lin16.ok());
    EXPECT_NEAR(lin16->at(1, 0, 0), 0.2, 1e-5);
}

}  // namespace
}  // namespace hdr::pipeline
