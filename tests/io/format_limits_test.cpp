// SPDX-License-Identifier: MIT
// Every writer at and beyond its format's limits (issue #20, "no value lost"): no finite value
// may come back infinite or NaN, and what each format does to what it cannot hold is the
// documented clamp or flush, counted in io::WriteReport.

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <gtest/gtest.h>

#include "hdr/core/metadata.h"
#include "hdr/io/atomic_file.h"
#include "hdr/io/image_io.h"
#include "hdr/io/ldr.h"

#include "io/value_scan_impl.h"
#include "support/test_support.h"

namespace hdr::io {
namespace {

/// A one-row RGB image holding `values` (padded with zeros to a multiple of 3).
Image row_of(std::vector<float> values) {
    while (values.size() % 3 != 0) {
        values.push_back(0.0f);
    }
    Image im(static_cast<int>(values.size() / 3), 1, 3);
    std::copy(values.begin(), values.end(), im.data().begin());
    return im;
}

Image read_back(const std::string& path) {
    Result<Image> r = read_image(path);
    EXPECT_TRUE(r.ok()) << r.error();
    return r.ok() ? *r : Image();
}

bool any_nonfinite(const Image& im) {
    for (const float v : im.data()) {
        if (!std::isfinite(v)) {
            return true;
        }
    }
    return false;
}

bool mentions(const WriteReport& r, const std::string& fragment) {
    for (const std::string& n : r.notes) {
        if (n.find(fragment) != std::string::npos) {
            return true;
        }
    }
    return false;
}

// ---------------------------------------------------------------------------------------------
// OpenEXR half

TEST(HalfLimits, ImathRoundsAsOurThresholdsSay) {
    // The thresholds the writer decides by, checked against the conversion it uses.
    EXPECT_EQ(static_cast<float>(Imath::half(detail::kHalfMax)), 65504.0f);
    EXPECT_EQ(static_cast<float>(Imath::half(std::nextafter(detail::kHalfOverflow, 0.0f))),
              65504.0f);
    EXPECT_TRUE(std::isinf(static_cast<float>(Imath::half(detail::kHalfOverflow))));  // 65520
    EXPECT_TRUE(std::isinf(static_cast<float>(Imath::half(-70000.0f))));
    EXPECT_EQ(static_cast<float>(Imath::half(0x1p-24f)), 0x1p-24f);  // smallest subnormal
    EXPECT_EQ(static_cast<float>(Imath::half(0x1p-14f * 0.75f)), 0x1p-14f * 0.75f);  // subnormal
    EXPECT_EQ(static_cast<float>(Imath::half(detail::kHalfUnderflow)), 0.0f);        // 2^-25: a tie
    EXPECT_EQ(static_cast<float>(Imath::half(std::nextafter(detail::kHalfUnderflow, 1.0f))),
              0x1p-24f);
}

TEST(HalfLimits, DefaultWritesHalfWhenEveryValueFits) {
    test::TempDir dir;
    // 65519.99 rounds to 65504; subnormals down to 2^-24 survive.
    const Image im = row_of({65504.0f, std::nextafter(65520.0f, 0.0f), 0x1p-24f, 0x1p-20f, -3.0f});
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("a.exr"), im, {}, &rep).ok());
    EXPECT_TRUE(rep.exr_half);
    EXPECT_TRUE(rep.notes.empty());
    EXPECT_EQ(rep.clamped + rep.flushed, 0u);
    const Image back = read_back(dir.file("a.exr"));
    EXPECT_EQ(back.at(0, 0, 0), 65504.0f);
    EXPECT_EQ(back.at(0, 0, 1), 65504.0f);
    EXPECT_EQ(back.at(0, 0, 2), 0x1p-24f);
    EXPECT_EQ(back.at(1, 0, 0), 0x1p-20f);
    EXPECT_EQ(back.at(1, 0, 1), -3.0f);
}

TEST(HalfLimits, DefaultWritesFloatWhenAValueWouldBecomeInfinite) {
    // The Canon S45 case: a merged map peaking at 645120 was written as half with inf pixels.
    test::TempDir dir;
    for (const float big : {65520.0f, -65520.0f, 645120.0f, 3.0e38f}) {
        const Image im = row_of({1.0f, big, 0.5f});
        WriteReport rep;
        ASSERT_TRUE(write_image(dir.file("b.exr"), im, {}, &rep).ok()) << big;
        EXPECT_FALSE(rep.exr_half) << big;
        EXPECT_DOUBLE_EQ(rep.max_finite, std::fabs(big));
        EXPECT_TRUE(mentions(rep,
                             "exceed half's largest finite value, 65504: written as 32-bit "
                             "float"))
            << big;
        const Image back = read_back(dir.file("b.exr"));
        EXPECT_FALSE(any_nonfinite(back)) << big;
        EXPECT_EQ(back.at(0, 0, 1), big);
    }
    // Without a report too (the default every tool gets).
    ASSERT_TRUE(write_image(dir.file("c.exr"), row_of({645120.0f})).ok());
    EXPECT_EQ(read_back(dir.file("c.exr")).at(0, 0, 0), 645120.0f);
}

TEST(HalfLimits, DefaultWritesFloatWhenANonzeroValueWouldBecomeZero) {
    test::TempDir dir;
    const Image im = row_of({1.0f, 0x1p-25f, 1e-30f});
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("t.exr"), im, {}, &rep).ok());
    EXPECT_FALSE(rep.exr_half);
    EXPECT_TRUE(mentions(rep, "2 nonzero values at or below 2^-25"));
    const Image back = read_back(dir.file("t.exr"));
    EXPECT_EQ(back.at(0, 0, 1), 0x1p-25f);
    EXPECT_EQ(back.at(0, 0, 2), 1e-30f);
}

TEST(HalfLimits, ForcedHalfClampsToTheLargestFiniteHalfNeverToInfinity) {
    test::TempDir dir;
    const Image im = row_of({65520.0f, -1e6f, 1e-9f, 2.0f, INFINITY, std::nanf("")});
    WriteOptions half;
    half.half = true;
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("h.exr"), im, half, &rep).ok());
    EXPECT_TRUE(rep.exr_half);
    EXPECT_EQ(rep.clamped, 2u);
    EXPECT_EQ(rep.flushed, 1u);
    EXPECT_EQ(rep.nonfinite, 2u);
    EXPECT_TRUE(mentions(rep, "2 values beyond half's range (up to 1e+06) clamped to ±65504"));
    EXPECT_TRUE(mentions(rep, "1 nonzero values at or below 2^-25"));
    EXPECT_TRUE(mentions(rep, "2 NaN or infinite values in the image, stored as they are"));
    const Image back = read_back(dir.file("h.exr"));
    EXPECT_EQ(back.at(0, 0, 0), 65504.0f);
    EXPECT_EQ(back.at(0, 0, 1), -65504.0f);
    EXPECT_EQ(back.at(0, 0, 2), 0.0f);
    EXPECT_EQ(back.at(1, 0, 0), 2.0f);
    EXPECT_TRUE(std::isinf(back.at(1, 0, 1)));  // infinity in, infinity out: not ours
    EXPECT_TRUE(std::isnan(back.at(1, 0, 2)));
}

TEST(HalfLimits, ForcedFloatIsExact) {
    test::TempDir dir;
    const Image im = row_of(
        {std::numeric_limits<float>::max(), std::numeric_limits<float>::denorm_min(), -123.456f});
    WriteOptions full;
    full.half = false;
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("f.exr"), im, full, &rep).ok());
    EXPECT_FALSE(rep.exr_half);
    EXPECT_TRUE(rep.notes.empty());
    const Image back = read_back(dir.file("f.exr"));
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(back.at(0, 0, c), im.at(0, 0, c));
    }
}

// ---------------------------------------------------------------------------------------------
// Radiance RGBE: a shared exponent E = 1..255 for 2^(E-128)

TEST(RgbeLimits, ClampsAbove2To127AndFlushesBelow2ToMinus128) {
    test::TempDir dir;
    const float largest = std::bit_cast<float>(uint32_t{0x7effffff});  // just below 2^127
    // Pixels: (1e38: fits), (2^127: clamped), (+inf: clamped), (1e-39: black), (-2, NaN, 1).
    const Image im = row_of({1e38f,
                             0.0f,
                             0.0f,
                             0x1p127f,
                             1.0f,
                             0.0f,
                             INFINITY,
                             0.0f,
                             0.0f,
                             1e-39f,
                             0.0f,
                             0.0f,
                             -2.0f,
                             std::nanf(""),
                             1.0f});
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("r.hdr"), im, {}, &rep).ok());
    EXPECT_EQ(rep.format, FileFormat::kRgbe);
    EXPECT_EQ(rep.clamped, 2u);
    EXPECT_EQ(rep.flushed, 1u);
    EXPECT_EQ(rep.negative, 1u);
    EXPECT_TRUE(mentions(rep, "2 pixels at or beyond RGBE's largest value, 2^127"));
    EXPECT_TRUE(mentions(rep, "1 pixel below RGBE's smallest value, 2^-128"));
    EXPECT_TRUE(mentions(rep, "1 negative value written as 0"));
    EXPECT_TRUE(mentions(rep, "1 NaN value written as 0"));
    const Image back = read_back(dir.file("r.hdr"));
    EXPECT_FALSE(any_nonfinite(back));
    EXPECT_NEAR(back.at(0, 0, 0), 1e38f, 1e38f / 128);  // within half a mantissa step
    EXPECT_GT(back.at(1, 0, 0), 1.6e38f);               // clamped to the largest, not inf
    EXPECT_LE(back.at(1, 0, 0), largest);
    EXPECT_GT(back.at(2, 0, 0), 1.6e38f);  // +inf -> the largest
    EXPECT_EQ(back.at(3, 0, 0), 0.0f);     // below 2^-128: black
    // Negative and NaN: mantissa 0, which Ward's decode puts at half a step (0.5/256 of the
    // pixel's scale), as for any channel far below its pixel's largest.
    EXPECT_LE(back.at(4, 0, 0), 1.0f / 256);
    EXPECT_LE(back.at(4, 0, 1), 1.0f / 256);
    EXPECT_NEAR(back.at(4, 0, 2), 1.0f, 1.0f / 128);
}

TEST(RgbeLimits, TheExposureGainCountsTowardsTheLimit) {
    // EXPOSURE=10 is multiplied into the pixels: 1e38 · 10 is beyond 2^127 and is clamped.
    test::TempDir dir;
    Image im = row_of({1e38f, 1.0f, 1.0f});
    im.metadata().set(kMetaExposure, "10");
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("e.hdr"), im, {}, &rep).ok());
    EXPECT_EQ(rep.clamped, 1u);
    const Image back = read_back(dir.file("e.hdr"));
    EXPECT_FALSE(any_nonfinite(back));
    EXPECT_GT(back.at(0, 0, 0), 1.6e37f);  // (largest RGBE) / 10, divided out again
}

// ---------------------------------------------------------------------------------------------
// PFM: 32-bit float, nothing to lose

TEST(PfmLimits, TheWholeFloatRangeIsKept) {
    test::TempDir dir;
    const Image im = row_of({std::numeric_limits<float>::max(),
                             -std::numeric_limits<float>::max(),
                             std::numeric_limits<float>::denorm_min(),
                             -0.0f,
                             INFINITY,
                             1e-38f});
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("p.pfm"), im, {}, &rep).ok());
    EXPECT_EQ(rep.clamped + rep.flushed + rep.negative, 0u);
    EXPECT_EQ(rep.nonfinite, 1u);
    ASSERT_EQ(rep.notes.size(), 1u);
    EXPECT_TRUE(mentions(rep, "stored as they are"));
    const Image back = read_back(dir.file("p.pfm"));
    for (size_t i = 0; i < im.data().size(); ++i) {
        EXPECT_EQ(std::bit_cast<uint32_t>(back.data()[i]), std::bit_cast<uint32_t>(im.data()[i]))
            << i;
    }
}

// ---------------------------------------------------------------------------------------------
// 8- and 16-bit LDR: [0, 1], rounded to the nearest code

TEST(LdrLimits, ClampToZeroOneAndRoundToTheNearestCode) {
    test::TempDir dir;
    for (const int bits : {8, 16}) {
        const float max = bits == 8 ? 255.0f : 65535.0f;
        // 1 -> top code; just under half a code -> 0, half a code -> 1; above 1, +inf, -0.1,
        // -inf and NaN at the limits.
        const Image im = row_of(
            {1.0f, 0.49f / max, 0.5f / max, 1.5f, INFINITY, -0.1f, -INFINITY, std::nanf(""), 0.5f});
        WriteOptions o;
        o.bits = bits;
        WriteReport rep;
        const std::string path = dir.file(std::to_string(bits) + "bit.png");
        ASSERT_TRUE(write_image(path, im, o, &rep).ok());
        EXPECT_EQ(rep.clamped, 2u) << bits;
        EXPECT_EQ(rep.negative, 2u) << bits;
        EXPECT_EQ(rep.nonfinite, 3u) << bits;
        EXPECT_TRUE(mentions(rep, "2 values above 1 (up to inf) clipped to 1: PNG holds [0, 1]"));
        EXPECT_TRUE(mentions(rep, "2 negative values written as 0"));
        EXPECT_TRUE(mentions(rep, "1 NaN value written as 0"));
        Result<LdrImage> codes = read_ldr(path);
        ASSERT_TRUE(codes.ok()) << codes.error();
        const uint16_t top = static_cast<uint16_t>(max);
        const std::vector<uint16_t> want = {
            top, 0, 1, top, top, 0, 0, 0, static_cast<uint16_t>(std::lround(0.5f * max))};
        for (size_t i = 0; i < want.size(); ++i) {
            EXPECT_EQ(codes->data[i], want[i]) << bits << " bits, value " << i;
        }
        // The consuming overload reports the same before its codes overwrite the values.
        WriteReport moved;
        Image copy = im;
        ASSERT_TRUE(write_image(dir.file("m.tif"), std::move(copy), o, &moved).ok());
        EXPECT_EQ(moved.clamped, 2u);
        EXPECT_EQ(moved.format, FileFormat::kTiff);
    }
}

TEST(WriteReport, AlphaDroppedIsSaid) {
    test::TempDir dir;
    Image rgba(2, 2, 4, 0.5f);
    WriteReport rep;
    ASSERT_TRUE(write_image(dir.file("a.hdr"), rgba, {}, &rep).ok());
    EXPECT_TRUE(mentions(rep, "alpha channel dropped (Radiance RGBE holds no alpha)"));
    ASSERT_TRUE(write_image(dir.file("a.png"), rgba, {}, &rep).ok());
    EXPECT_TRUE(rep.notes.empty());  // PNG keeps alpha
}

// ---------------------------------------------------------------------------------------------
// Temporary files and signals

TEST(TemporaryFiles, ASignalHandlerCanRemoveTheTemporaryOfAWriteInProgress) {
    test::TempDir dir;
    const std::string target = dir.file("out.exr");
    std::string seen;
    Result<void> r = write_atomically(target, [&](const std::string& tmp) -> Result<void> {
        std::ofstream(tmp) << "half written";
        seen = tmp;
        EXPECT_TRUE(std::filesystem::exists(tmp));
        remove_temporary_files();  // what the tools' SIGINT/SIGTERM handler calls
        EXPECT_FALSE(std::filesystem::exists(tmp));
        remove_temporary_files();  // a second signal: nothing left, nothing freed twice
        return make_error(ErrorCode::kIoError, target, "interrupted");
    });
    EXPECT_FALSE(r.ok());
    EXPECT_NE(seen.find("/.out.exr.tmp-"), std::string::npos) << seen;
    EXPECT_EQ(dir.entry_count(), 0u);
    // Finished writes are unregistered: a later cleanup does not touch their files.
    ASSERT_TRUE(write_file_atomically(dir.file("kept.txt"), "done").ok());
    remove_temporary_files();
    EXPECT_TRUE(std::filesystem::exists(dir.file("kept.txt")));
}

}  // namespace
}  // namespace hdr::io
