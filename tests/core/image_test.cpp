// SPDX-License-Identifier: MIT
#include "hdr/core/image.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "hdr/core/error.h"
#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"

namespace hdr {
namespace {

TEST(Image, InterleavedRowMajorLayout) {
    Image im(3, 2, 3);
    im.at(2, 1, 1) = 7.0f;
    // (y * width + x) * channels + c = (1 * 3 + 2) * 3 + 1 = 16
    EXPECT_EQ(im.data()[16], 7.0f);
    EXPECT_EQ(im.row(1)[2 * 3 + 1], 7.0f);
    EXPECT_EQ(im.pixel_count(), 6u);
}

// Images of 4 MB and more have their pages faulted in on oneTBB's threads before the fill
// (core/huge_pages_impl.h): every value is still the fill.
TEST(Image, LargeImageIsFilledEverywhere) {
    for (const float fill : {0.25f, -3.0f}) {
        Image im(2048, 1024, 3, fill);  // 24 MB
        const std::span<const float> d = im.data();
        ASSERT_EQ(d.size(), size_t{2048} * 1024 * 3);
        EXPECT_EQ(std::count(d.begin(), d.end(), fill), static_cast<std::ptrdiff_t>(d.size()));
    }
}

TEST(ImageView, ChannelAndCropViewsShareStorage) {
    Image im(4, 3, 3);
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 4; ++x) {
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) = static_cast<float>(100 * y + 10 * x + c);
            }
        }
    }
    ImageView<float> g = im.view().channel(1);
    EXPECT_EQ(g.channels, 1);
    EXPECT_EQ(g(2, 1), 121.0f);
    ImageView<float> crop = im.view().crop(1, 1, 2, 2);
    EXPECT_EQ(crop(0, 0, 2), 112.0f);
    crop(1, 1, 0) = -1.0f;
    EXPECT_EQ(im.at(2, 2, 0), -1.0f);
    Image copy = Image::from_view(im.view().crop(1, 1, 2, 2));
    EXPECT_EQ(copy.width(), 2);
    EXPECT_EQ(copy.at(0, 0, 2), 112.0f);
    ImageView<const float> cv = im.view();
    EXPECT_EQ(cv(3, 2, 2), 232.0f);
}

TEST(ImageView, WrapsPlanarBufferWithoutCopy) {
    // A planar RRR..GGG..BBB buffer of 2x2 pixels seen as a 3-channel view.
    float planar[12] = {0, 1, 2, 3, 10, 11, 12, 13, 20, 21, 22, 23};
    ImageView<float> v{planar, 2, 2, 3, 4, 1, 2};
    EXPECT_EQ(v(1, 1, 0), 3.0f);
    EXPECT_EQ(v(0, 1, 2), 22.0f);
}

TEST(Metadata, SetReplacesAddAppends) {
    Metadata m;
    m.add(kMetaHeaderLine, "a");
    m.add(kMetaHeaderLine, "b");
    m.set(kMetaExposure, "2.5");
    m.set(kMetaExposure, "4");
    EXPECT_EQ(m.find_all(kMetaHeaderLine), (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(m.get_double(kMetaExposure), 4.0);
    m.set(kMetaView, "-vtv x");
    EXPECT_FALSE(m.get_double(kMetaView).has_value());
    EXPECT_EQ(m.size(), 4u);
}

TEST(Result, HoldsValueOrError) {
    Result<int> good = 3;
    ASSERT_TRUE(good.ok());
    EXPECT_EQ(*good, 3);
    Result<int> bad = make_error(ErrorCode::kCorruptData, "in.hdr", "bad RLE run");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::kCorruptData);
    EXPECT_EQ(bad.error().message, "in.hdr: bad RLE run");
    Result<void> v;
    EXPECT_TRUE(v.ok());
}

TEST(Rng, DeterministicAndUniform) {
    Rng a(42, 7), b(42, 7), c(42, 8);
    double sum = 0.0;
    bool differs = false;
    for (int i = 0; i < 100000; ++i) {
        float x = a.uniform_float();
        ASSERT_EQ(x, b.uniform_float());
        differs |= (x != c.uniform_float());
        ASSERT_GE(x, 0.0f);
        ASSERT_LT(x, 1.0f);
        sum += x;
    }
    EXPECT_TRUE(differs);
    EXPECT_NEAR(sum / 100000, 0.5, 0.005);  // 5 sigma for n = 1e5 is 0.0046
}

TEST(Rng, Pcg32ReferenceOutput) {
    // First outputs of pcg32 for seed 42, stream 54, from the PCG reference demo (pcg32-demo).
    Rng r(42u, 54u);
    EXPECT_EQ(r.next_u32(), 0xa15c02b7u);
    EXPECT_EQ(r.next_u32(), 0x7b47f409u);
    EXPECT_EQ(r.next_u32(), 0xba1d3330u);
}

}  // namespace
}  // namespace hdr
