// SPDX-License-Identifier: MIT
#include "hdr/tonemap/display.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/metadata.h"
#include "hdr/io/image_io.h"
#include "hdr/tonemap/ward_histogram.h"

#include "tonemap/tonemap_impl.h"

namespace hdr::tonemap {
namespace {

TEST(Display, SrgbKnownValues) {
    DisplayParams srgb;
    // IEC 61966-2-1: the linear segment and the power segment.
    EXPECT_NEAR(encode_display(0.0, srgb), 0.0, 1e-12);
    EXPECT_NEAR(encode_display(0.002, srgb), 12.92 * 0.002, 1e-12);
    EXPECT_NEAR(encode_display(0.5, srgb), 0.735356983, 1e-8);
    EXPECT_NEAR(encode_display(0.18, srgb), 0.461356129, 1e-8);
    EXPECT_NEAR(encode_display(1.0, srgb), 1.0, 1e-12);
    EXPECT_NEAR(encode_display(7.0, srgb), 1.0, 1e-12);   // clamped
    EXPECT_NEAR(encode_display(-1.0, srgb), 0.0, 1e-12);  // clamped
}

TEST(Display, GammaAndLinear) {
    DisplayParams g{TransferFunction::kGamma, 2.0};
    EXPECT_NEAR(encode_display(0.25, g), 0.5, 1e-12);
    DisplayParams lin{TransferFunction::kLinear};
    EXPECT_NEAR(encode_display(0.25, lin), 0.25, 1e-12);
    EXPECT_FALSE(DisplayParams({TransferFunction::kGamma, 0.0}).validate().ok());
    EXPECT_EQ(DisplayParams({TransferFunction::kGamma, 50.0}).validate().error().code,
              ErrorCode::kInvalidArgument);
}

TEST(Display, DecodeInvertsEncode) {
    for (auto tf : {TransferFunction::kSrgb, TransferFunction::kGamma, TransferFunction::kLinear}) {
        DisplayParams d{tf, 2.4};
        for (double v = 0.0; v <= 1.0; v += 0.01) {
            EXPECT_NEAR(decode_display(encode_display(v, d), d), v, 1e-9);
        }
    }
}

TEST(Display, TableEncoderMatchesExactWithin2e6) {
    for (auto tf : {TransferFunction::kSrgb, TransferFunction::kGamma}) {
        DisplayParams d{tf, 2.2};
        detail::Encoder enc(d);
        double worst = 0.0;
        // Log-spaced over the whole domain, including the tail below the table.
        for (double v = 1e-9; v <= 1.0; v *= 1.001) {
            worst = std::max(
                worst,
                std::abs(enc(static_cast<float>(v)) - encode_display(static_cast<float>(v), d)));
        }
        EXPECT_LT(worst, 2e-6) << static_cast<int>(tf);
        EXPECT_EQ(enc(2.0f), 1.0f);
        EXPECT_EQ(enc(0.0f), 0.0f);
        EXPECT_EQ(enc(-1.0f), 0.0f);
    }
}

TEST(Display, FitGamutKeepsLuminanceAndHue) {
    float rgb[3] = {3.0f, 0.2f, 0.1f};
    const float y = 0.5f;
    ASSERT_TRUE(detail::fit_gamut(rgb, y));
    EXPECT_NEAR(std::max({rgb[0], rgb[1], rgb[2]}), 1.0f, 1e-6);
    EXPECT_GT(rgb[0], rgb[1]);  // still red
    float inside[3] = {0.5f, 0.4f, 0.3f};
    EXPECT_FALSE(detail::fit_gamut(inside, detail::luma(inside)));
    EXPECT_EQ(inside[0], 0.5f);
    float bright[3] = {5.0f, 5.0f, 0.0f};
    EXPECT_TRUE(detail::fit_gamut(bright, 2.0f));
    EXPECT_EQ(bright[2], 1.0f);  // luminance >= 1: white
}

TEST(Display, FaultScanCountsEachPixelOnce) {
    Image im(4, 1, 3, 1.0f);
    im.at(0, 0, 0) = std::nanf("");
    im.at(0, 0, 1) = -1.0f;  // same pixel: counts as non-finite only
    im.at(1, 0, 2) = -0.5f;
    im.at(2, 0, 1) = INFINITY;  // clamped, not replaced
    InputFaults f = detail::scan_faults(im);
    EXPECT_EQ(f.nonfinite_pixels, 1u);
    EXPECT_EQ(f.clamped_pixels, 1u);
    EXPECT_EQ(f.negative_pixels, 1u);
    Image clean = detail::sanitized_copy(im, 7.0f);
    for (float v : clean.data()) {
        EXPECT_TRUE(std::isfinite(v) && v >= 0.0f);
    }
    EXPECT_EQ(clean.at(2, 0, 1), 7.0f);
    EXPECT_EQ(clean.at(0, 0, 0), 0.0f);
    EXPECT_EQ(clean.at(3, 0, 0), 1.0f);
    EXPECT_EQ(detail::max_finite_colour(im), 1.0f);
    // -inf is replaced (there is no "most negative radiance"); NaN beside +inf wins.
    Image mixed(2, 1, 3, 1.0f);
    mixed.at(0, 0, 0) = -INFINITY;
    mixed.at(1, 0, 0) = INFINITY;
    mixed.at(1, 0, 1) = std::nanf("");
    InputFaults g = detail::scan_faults(mixed);
    EXPECT_EQ(g.nonfinite_pixels, 2u);
    EXPECT_EQ(g.clamped_pixels, 0u);
}

TEST(Display, OctaveTableInterpolatesSmoothFunctions) {
    detail::OctaveTable t;
    t.build(-10, 10, [](double x) { return std::sqrt(x); });
    for (double x = 0.001; x < 1000.0; x *= 1.37) {
        EXPECT_NEAR(t(static_cast<float>(x)), std::sqrt(x), 1e-6 * std::sqrt(x) + 1e-7) << x;
    }
    EXPECT_FLOAT_EQ(t(1e-6f), std::sqrt(std::ldexp(1.0, -10)));  // clamped below
    EXPECT_FLOAT_EQ(t(1e6f), 32.0f);                             // clamped above
}

// ITU-R BT.2100 PQ: the signal of 0, 100, 1000 and 10000 cd/m² (BT.2100 Table 4; the 100 and
// 1000 cd/m² values as tabulated in ITU-R BT.2408, and 203 cd/m², its HDR reference white, at
// 58%), and the EOTF inverting it.
TEST(Display, PqSignalsOfBt2100) {
    EXPECT_LT(pq_encode(0.0), 1e-6);  // c1^m2 = 7.3e-7
    EXPECT_NEAR(pq_encode(100.0), 0.5081, 1e-4);
    EXPECT_NEAR(pq_encode(203.0), 0.5806, 1e-4);
    EXPECT_NEAR(pq_encode(1000.0), 0.7518, 1e-4);
    EXPECT_NEAR(pq_encode(10000.0), 1.0, 1e-12);
    EXPECT_NEAR(pq_encode(20000.0), 1.0, 1e-12);  // clamped
    for (double f : {0.01, 0.1, 1.0, 50.0, 100.0, 1000.0, 4000.0, 10000.0}) {
        EXPECT_NEAR(pq_decode(pq_encode(f)), f, 1e-9 * f + 1e-9) << f;
    }
    // A display value asks for black + (peak - black) v cd/m².
    DisplayParams d{TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020, 1000.0, 0.05};
    EXPECT_NEAR(encode_display(1.0, d), pq_encode(1000.0), 1e-12);
    EXPECT_NEAR(encode_display(0.0, d), pq_encode(0.05), 1e-12);
    EXPECT_NEAR(encode_display(0.1, d), pq_encode(0.05 + 999.95 * 0.1), 1e-12);
}

// BT.2100 Table 5 HLG: the OETF's points (0, 1/12 -> 0.5 where its two pieces meet, 1 -> 1),
// the system gamma (1.2 at 1000 cd/m²), and BT.2408's reference white: 203 cd/m² on a 1000
// cd/m² display is a 75% signal.
TEST(Display, HlgSignalsOfBt2100) {
    EXPECT_NEAR(hlg_oetf(0.0), 0.0, 1e-12);
    EXPECT_NEAR(hlg_oetf(1.0 / 12.0), 0.5, 1e-7);
    EXPECT_NEAR(hlg_oetf(1.0 / 12.0 + 1e-9), 0.5, 1e-7);  // continuous
    EXPECT_NEAR(hlg_oetf(1.0), 1.0, 1e-7);
    EXPECT_NEAR(hlg_oetf(0.01), std::sqrt(0.03), 1e-12);
    EXPECT_NEAR(hlg_oetf(0.5), 0.17883277 * std::log(6.0 - 0.28466892) + 0.55991073, 1e-12);
    for (double e : {0.0, 0.01, 1.0 / 12, 0.3, 1.0}) {
        EXPECT_NEAR(hlg_inverse_oetf(hlg_oetf(e)), e, 1e-9) << e;
    }
    EXPECT_NEAR(hlg_system_gamma(1000.0), 1.2, 1e-12);
    EXPECT_NEAR(hlg_system_gamma(2000.0), 1.2 + 0.42 * std::log10(2.0), 1e-12);
    DisplayParams d{TransferFunction::kHlg, 2.2, DisplayPrimaries::kRec2020, 1000.0, 0.0};
    EXPECT_NEAR(encode_display(0.203, d), 0.75, 2e-3);
    EXPECT_NEAR(encode_display(1.0, d), 1.0, 1e-7);
}

TEST(Display, DecodeInvertsEncodeForHdrDisplays) {
    for (auto tf : {TransferFunction::kPq, TransferFunction::kHlg}) {
        DisplayParams d{tf, 2.2, DisplayPrimaries::kRec2020, 1000.0, 0.05};
        for (double v = 0.0; v <= 1.0; v += 0.01) {
            EXPECT_NEAR(decode_display(encode_display(v, d), d), v, 1e-9) << static_cast<int>(tf);
        }
    }
}

// Rec.709 -> BT.2020: ITU-R BT.2087 Table 1 (4 decimals); Rec.709 -> Display P3 (P3 primaries,
// D65): the matrix published with CSS Color 4's conversion code (7 digits).
TEST(Display, PrimariesMatricesMatchPublishedValues) {
    const double bt2087[9] = {
        0.6274, 0.3293, 0.0433, 0.0691, 0.9195, 0.0114, 0.0164, 0.0880, 0.8956};
    const double p3[9] = {
        0.8224621, 0.1775380, 0.0, 0.0331941, 0.9668058, 0.0, 0.0170827, 0.0723974, 0.9105199};
    const auto m2020 = rec709_to(DisplayPrimaries::kRec2020);
    const auto mp3 = rec709_to(DisplayPrimaries::kDisplayP3);
    for (size_t i = 0; i < 9; ++i) {
        EXPECT_NEAR(m2020[i], bt2087[i], 6e-5) << i;
        EXPECT_NEAR(mp3[i], p3[i], 2e-6) << i;
    }
    for (int r = 0; r < 3; ++r) {  // white stays white
        EXPECT_NEAR(m2020[3 * r] + m2020[3 * r + 1] + m2020[3 * r + 2], 1.0, 1e-12);
    }
    const auto id = rec709_to(DisplayPrimaries::kRec709);
    EXPECT_EQ(id[0], 1.0);
    EXPECT_EQ(id[1], 0.0);
}

// The table encoder with primaries conversion and HDR transfer functions against the exact
// functions: PQ per channel; HLG per pixel (its OOTF uses the pixel's luminance).
TEST(Display, EncoderConvertsPrimariesAndEncodesHdr) {
    const float rgb709[3] = {0.8f, 0.3f, 0.05f};
    const auto m = rec709_to(DisplayPrimaries::kRec2020);
    double c2020[3];
    for (int r = 0; r < 3; ++r) {
        c2020[r] = m[3 * r] * rgb709[0] + m[3 * r + 1] * rgb709[1] + m[3 * r + 2] * rgb709[2];
    }
    DisplayParams pq{TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020, 1000.0, 0.05};
    detail::Encoder enc(pq);
    float out[3];
    enc.encode_pixel(rgb709, out);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(out[c], encode_display(c2020[c], pq), 2e-6) << c;
    }
    DisplayParams hlg{TransferFunction::kHlg, 2.2, DisplayPrimaries::kRec2020, 1000.0, 0.0};
    detail::Encoder enc_hlg(hlg);
    enc_hlg.encode_pixel(rgb709, out);
    const double yd = 0.2627 * c2020[0] + 0.6780 * c2020[1] + 0.0593 * c2020[2];  // BT.2100
    const double gamma = 1.2;
    for (int c = 0; c < 3; ++c) {
        const double es = c2020[c] * std::pow(yd, (1.0 - gamma) / gamma);
        EXPECT_NEAR(out[c], hlg_oetf(es), 2e-4) << c;
    }
    // Grey keeps R = G = B and matches the scalar function.
    const float grey[3] = {0.4f, 0.4f, 0.4f};
    enc_hlg.encode_pixel(grey, out);
    EXPECT_NEAR(out[0], encode_display(0.4, hlg), 1e-5);
    EXPECT_NEAR(out[1], out[0], 1e-6);
}

// Ward's operator drives a PQ/HLG display with its own ld_min and ld_max: those are checked
// (BT.2100 encodes up to 10000 cd/m²), not the DisplayParams' own peak and black.
TEST(Display, WardValidatesTheDisplayItDrives) {
    WardParams p;
    p.display = {TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020, 0.0, 5.0};
    p.ld_max = 4000.0;
    p.ld_min = 0.01;
    EXPECT_TRUE(p.validate().ok());
    p.ld_max = 20000.0;
    ASSERT_FALSE(p.validate().ok());
    EXPECT_NE(p.validate().error().message.find("10000"), std::string::npos);
    EXPECT_FALSE(DisplayParams({TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020, 0.0})
                     .validate()
                     .ok());
}

TEST(Display, EncodingIsDescribedForTheWriters) {
    Metadata md;
    describe_encoding({TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020}, &md);
    ASSERT_NE(md.find(kMetaCicp), nullptr);
    EXPECT_EQ(*md.find(kMetaCicp), "9 16 0 1");
    EXPECT_EQ(*md.find(kMetaPrimaries), "0.708 0.292 0.17 0.797 0.131 0.046 0.3127 0.329");
    describe_encoding({TransferFunction::kHlg, 2.2, DisplayPrimaries::kRec2020}, &md);
    EXPECT_EQ(*md.find(kMetaCicp), "9 18 0 1");
    describe_encoding({TransferFunction::kSrgb, 2.2, DisplayPrimaries::kDisplayP3}, &md);
    EXPECT_EQ(*md.find(kMetaCicp), "12 13 0 1");
    describe_encoding({TransferFunction::kGamma, 1.8}, &md);
    EXPECT_EQ(md.find(kMetaCicp), nullptr);  // H.273 has no code for gamma 1.8
}

// CRC-32 of a PNG chunk (PNG spec §5.5), written here from the spec to check the file.
uint32_t crc32_of(const unsigned char* p, size_t n) {
    uint32_t table[256];
    for (uint32_t i = 0; i < 256; ++i) {
        uint32_t c = i;
        for (int k = 0; k < 8; ++k) {
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        }
        table[i] = c;
    }
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
    }
    return c ^ 0xFFFFFFFFu;
}

// A tone-mapped 16-bit PQ image written as PNG carries a cICP chunk (9, 16, 0, 1) right after
// IHDR, with a valid CRC (checked the same way as libpng's own IEND), and reads back.
TEST(Display, PngCarriesCicpChunk) {
    Image im(16, 8, 3, 0.0f);
    for (int x = 0; x < 16; ++x) {
        for (int y = 0; y < 8; ++y) {
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) = std::pow(10.0f, 0.3f * x) / 179.0f;
            }
        }
    }
    WardParams p;
    p.display = {TransferFunction::kPq, 2.2, DisplayPrimaries::kRec2020};
    p.ld_max = 1000.0;
    p.ld_min = 0.05;
    auto r = tonemap_ward(im, p);
    ASSERT_TRUE(r.ok()) << r.error();
    const std::string path = ::testing::TempDir() + "/pq_cicp.png";
    io::WriteOptions wo;
    wo.bits = 16;
    ASSERT_TRUE(io::write_image(path, r->image, wo).ok());
    std::ifstream f(path, std::ios::binary);
    const std::vector<unsigned char> b((std::istreambuf_iterator<char>(f)),
                                       std::istreambuf_iterator<char>());
    ASSERT_GT(b.size(), 8u + 25u + 16u);
    auto be32 = [&](size_t i) {
        return (uint32_t{b[i]} << 24) | (uint32_t{b[i + 1]} << 16) | (uint32_t{b[i + 2]} << 8) |
               uint32_t{b[i + 3]};
    };
    const size_t c = 8 + 25;
    EXPECT_EQ(be32(c), 4u);
    EXPECT_EQ(std::string(b.begin() + c + 4, b.begin() + c + 8), "cICP");
    EXPECT_EQ(b[c + 8], 9);
    EXPECT_EQ(b[c + 9], 16);
    EXPECT_EQ(b[c + 10], 0);
    EXPECT_EQ(b[c + 11], 1);
    EXPECT_EQ(be32(c + 12), crc32_of(&b[c + 4], 8));
    const size_t iend = b.size() - 12;  // libpng's IEND validates the CRC routine
    EXPECT_EQ(std::string(b.begin() + iend + 4, b.begin() + iend + 8), "IEND");
    EXPECT_EQ(be32(iend + 8), crc32_of(&b[iend + 4], 4));
    auto back = io::read_image(path);
    ASSERT_TRUE(back.ok()) << back.error();
    EXPECT_EQ(back->width(), 16);
    // Each pixel is the PQ signal of the display light its display value asks for.
    for (int x = 0; x < 16; x += 5) {
        const double lw = std::pow(10.0, 0.3 * x);  // cd/m², 179 x the pixel
        const double v = r->report.curve.display_value(lw);
        EXPECT_NEAR(back->at(x, 4, 1), pq_encode(0.05 + (1000.0 - 0.05) * v), 2e-3) << x;
        EXPECT_NEAR(back->at(x, 4, 1), r->image.at(x, 4, 1), 1.0 / 65535) << x;
    }
}

}  // namespace
}  // namespace hdr::tonemap
