// SPDX-License-Identifier: MIT
// Tests of the Radiance RGBE reader/writer (libhdr/src/io/rgbe_read.cpp, rgbe_write.cpp).
//
// Synthetic files are built byte by byte here (helpers below) from a known image, so each
// header form, orientation and scanline kind is checked against values computed
// independently of the reader: channel = (M + 0.5) / 256 * 2^(E - 128) (Ward, Graphics Gems II,
// "Real Pixels"; Radiance colr_color).

#include "hdr/io/rgbe.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"
#include "hdr/core/version.h"
#include "hdr/io/rgbe_rows.h"

#include "io/rgbe_impl.h"
#include "support/test_support.h"

namespace hdr::io {
namespace {

using Bytes = std::vector<uint8_t>;

double uni(Rng& rng, double lo, double hi) {
    return lo + (hi - lo) * rng.uniform_double();
}

int uni_int(Rng& rng, int lo, int hi) {
    return lo + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(hi - lo + 1)));
}

struct Code {
    uint8_t r, g, b, e;
};

double expected_channel(uint8_t m, uint8_t e) {
    return e == 0 ? 0.0 : (m + 0.5) * std::ldexp(1.0, e - 136);
}

// A W x H image of random normalised codes (red mantissa in 128..255, as Radiance's encoder
// writes them, so a re-encode reproduces them), exponents spread over 2^-28 .. 2^32.
std::vector<Code> test_codes(int w, int h, uint64_t seed) {
    Rng rng(seed);
    std::vector<Code> c(static_cast<size_t>(w) * h);
    for (Code& k : c) {
        k.r = static_cast<uint8_t>(uni_int(rng, 128, 255));
        k.g = static_cast<uint8_t>(uni_int(rng, 2, 252));
        k.b = static_cast<uint8_t>(uni_int(rng, 2, 252));
        k.e = static_cast<uint8_t>(uni_int(rng, 100, 160));
    }
    return c;
}

void append(Bytes& b, std::string_view s) {
    b.insert(b.end(), s.begin(), s.end());
}

// Scanline encoders written independently of the library's.
void put_flat(Bytes& out, const std::vector<Code>& line) {
    for (const Code& k : line) {
        out.insert(out.end(), {k.r, k.g, k.b, k.e});
    }
}

// New-style RLE; `runs` uses a run for each stretch of equal bytes >= 2, else literals.
void put_new_rle(Bytes& out, const std::vector<Code>& line) {
    const int n = static_cast<int>(line.size());
    out.insert(out.end(), {2, 2, static_cast<uint8_t>(n >> 8), static_cast<uint8_t>(n & 255)});
    for (int c = 0; c < 4; ++c) {
        std::vector<uint8_t> v(n);
        for (int i = 0; i < n; ++i) {
            const Code& k = line[i];
            v[i] = c == 0 ? k.r : c == 1 ? k.g : c == 2 ? k.b : k.e;
        }
        int i = 0;
        while (i < n) {
            int j = i + 1;
            while (j < n && j - i < 127 && v[j] == v[i]) {
                ++j;
            }
            if (j - i >= 2) {
                out.push_back(static_cast<uint8_t>(128 + j - i));
                out.push_back(v[i]);
                i = j;
                continue;
            }
            // literal up to the next pair of equal bytes
            int k = i;
            while (k < n && k - i < 128 && !(k + 1 < n && v[k + 1] == v[k])) {
                ++k;
            }
            if (k == i) {
                k = i + 1;
            }
            out.push_back(static_cast<uint8_t>(k - i));
            out.insert(out.end(), v.begin() + i, v.begin() + k);
            i = k;
        }
    }
}

// Old-style RLE: repeats of the previous pixel become 1 1 1 n markers (count split in bytes,
// low byte first, each further marker worth 256x more).
void put_old_rle(Bytes& out, const std::vector<Code>& line) {
    size_t i = 0;
    while (i < line.size()) {
        const Code& k = line[i];
        out.insert(out.end(), {k.r, k.g, k.b, k.e});
        size_t j = i + 1;
        while (j < line.size() && std::memcmp(&line[j], &k, 4) == 0) {
            ++j;
        }
        size_t rep = j - i - 1;
        while (rep > 0) {
            out.insert(out.end(), {1, 1, 1, static_cast<uint8_t>(rep & 255)});
            rep >>= 8;
        }
        i = j;
    }
}

Bytes header(std::string_view lines, std::string_view res) {
    Bytes b;
    append(b, lines);
    append(b, "\n");
    append(b, res);
    append(b, "\n");
    return b;
}

Result<Image> decode(const Bytes& b, const std::string& name = "mem.hdr") {
    return decode_rgbe(std::span<const uint8_t>(b.data(), b.size()), name);
}

void expect_image_equals_codes(const Image& im, const std::vector<Code>& codes, int w, int h) {
    ASSERT_EQ(im.width(), w);
    ASSERT_EQ(im.height(), h);
    ASSERT_EQ(im.channels(), 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const Code& k = codes[static_cast<size_t>(y) * w + x];
            ASSERT_EQ(im.at(x, y, 0), static_cast<float>(expected_channel(k.r, k.e)))
                << "x=" << x << " y=" << y;
            ASSERT_EQ(im.at(x, y, 1), static_cast<float>(expected_channel(k.g, k.e)));
            ASSERT_EQ(im.at(x, y, 2), static_cast<float>(expected_channel(k.b, k.e)));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Pixel convention

TEST(RgbePixel, OneIsCode128_128_128_129) {
    uint8_t c[4];
    rgbe_detail::encode_pixel(1.0f, 1.0f, 1.0f, c);
    EXPECT_EQ(c[0], 128);
    EXPECT_EQ(c[1], 128);
    EXPECT_EQ(c[2], 128);
    EXPECT_EQ(c[3], 129);
    float v[3];
    rgbe_detail::decode_pixel(c, v);
    // Ward's +0.5: the middle of the bin [1, 1 + 1/128).
    EXPECT_FLOAT_EQ(v[0], 128.5f / 128.0f);
}

TEST(RgbePixel, BlackAndInvalidValues) {
    uint8_t c[4];
    rgbe_detail::encode_pixel(0.0f, 0.0f, 0.0f, c);
    EXPECT_EQ(c[3], 0);
    rgbe_detail::encode_pixel(-1.0f, std::nanf(""), -0.0f, c);
    EXPECT_EQ(c[0] | c[1] | c[2] | c[3], 0);
    rgbe_detail::encode_pixel(1e-39f, 0.0f, 0.0f, c);  // below 2^-128: black
    EXPECT_EQ(c[3], 0);
    rgbe_detail::encode_pixel(INFINITY, 1.0f, 0.0f, c);  // clamped to the largest value
    EXPECT_EQ(c[3], 255);
    EXPECT_EQ(c[0], 255);
    const uint8_t black[4] = {200, 100, 50, 0};
    float v[3];
    rgbe_detail::decode_pixel(black, v);
    EXPECT_EQ(v[0], 0.0f);
    EXPECT_EQ(v[2], 0.0f);
}

TEST(RgbePixel, RoundTripWithinHalfAMantissaStepOverManyExponents) {
    Rng rng(20240601);
    for (int i = 0; i < 200000; ++i) {
        float in[3];
        for (float& v : in) {
            // log-uniform over 2^-120 .. 2^120, plus some exact zeros
            v = rng.uniform_double() < 0.05
                    ? 0.0f
                    : static_cast<float>(std::exp2(uni(rng, -120.0, 120.0)));
        }
        uint8_t c[4];
        rgbe_detail::encode_pixel(in[0], in[1], in[2], c);
        const float m = std::max(in[0], std::max(in[1], in[2]));
        if (m == 0.0f) {
            ASSERT_EQ(c[3], 0);
            continue;
        }
        int e = 0;
        std::frexp(static_cast<double>(m), &e);
        ASSERT_EQ(c[3], e + 128) << m;
        ASSERT_GE(std::max(c[0], std::max(c[1], c[2])), 128);
        float out[3];
        rgbe_detail::decode_pixel(c, out);
        const double half_step = std::ldexp(0.5, c[3] - 136);
        for (int k = 0; k < 3; ++k) {
            ASSERT_LE(std::abs(static_cast<double>(out[k]) - in[k]), half_step * (1 + 1e-6))
                << "value " << in[k] << " code " << int(c[k]) << "," << int(c[3]);
        }
    }
}

TEST(RgbePixel, FastEncodeMatchesFrexpFormulation) {
    Rng rng(7);
    for (int i = 0; i < 100000; ++i) {
        const float r = static_cast<float>(std::exp2(uni(rng, -126.0, 126.0)));
        const float g = r * rng.uniform_float();
        const float b = r * rng.uniform_float();
        uint8_t fast[4], ref[4];
        rgbe_detail::encode_pixel(r, g, b, fast);
        rgbe_detail::encode_pixel_small(r, g, b, r, ref);  // double frexp path
        ASSERT_EQ(std::memcmp(fast, ref, 4), 0) << r << " " << g << " " << b;
    }
}

// ---------------------------------------------------------------------------------------------
// Round trips through files

Image random_image(int w, int h, uint64_t seed, double lo_exp = -20, double hi_exp = 20) {
    Rng rng(seed);
    Image im(w, h, 3);
    for (float& v : im.data()) {
        v = static_cast<float>(std::exp2(uni(rng, lo_exp, hi_exp)));
    }
    return im;
}

// Each channel within half a mantissa step of the written value; with an EXPOSURE `gain` the
// file holds value * gain, so the step is that of the scaled pixel, divided by the gain.
void expect_within_quantisation(const Image& in, const Image& out, double gain = 1.0) {
    ASSERT_EQ(in.width(), out.width());
    ASSERT_EQ(in.height(), out.height());
    for (int y = 0; y < in.height(); ++y) {
        for (int x = 0; x < in.width(); ++x) {
            const float* a = in.pixel(x, y);
            const float* b = out.pixel(x, y);
            const double m = std::max(a[0], std::max(a[1], a[2])) * gain;
            int e = 0;
            std::frexp(m, &e);
            const double half_step = std::ldexp(0.5, e - 8) / gain;  // 2^(E-137), E = e + 128
            for (int c = 0; c < 3; ++c) {
                ASSERT_LE(std::abs(double(a[c]) - b[c]), half_step * (1 + 1e-5))
                    << "x=" << x << " y=" << y << " c=" << c;
            }
        }
    }
}

TEST(RgbeRoundTrip, RleAndFlatWidths) {
    for (int w : {1, 5, 7, 8, 9, 100, 32767, 32768, 40000}) {
        const int h = w > 1000 ? 2 : 5;
        Image in = random_image(w, h, 100 + w);
        // Stretches of equal values so the encoder emits runs too.
        for (int x = 0; x < w / 3; ++x) {
            std::copy(in.pixel(0, 0), in.pixel(0, 0) + 3, in.pixel(x, 0));
        }
        auto bytes = encode_rgbe(in);
        ASSERT_TRUE(bytes.ok()) << bytes.error();
        std::string_view s(*bytes);
        const size_t data = s.find("+X " + std::to_string(w) + "\n");
        ASSERT_NE(data, std::string::npos);
        const uint8_t* first = reinterpret_cast<const uint8_t*>(s.data()) + data +
                               ("+X " + std::to_string(w) + "\n").size();
        const bool rle = w >= 8 && w <= 32767;
        EXPECT_EQ(first[0] == 2 && first[1] == 2, rle) << "width " << w;
        auto out = decode_rgbe(
            std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()),
            "w.hdr");
        ASSERT_TRUE(out.ok()) << out.error();
        expect_within_quantisation(in, *out);
    }
}

TEST(RgbeRoundTrip, WriteReadFileAndNoTemporariesLeft) {
    test::TempDir dir;
    Image in = random_image(64, 33, 5, -60, 60);
    in.metadata().add(kMetaHeaderLine, "# a comment");
    in.metadata().add(kMetaHeaderLine, "pfilt -x 64 -y 33");
    const std::string path = dir.file("out.hdr");
    auto w = write_rgbe(path, in);
    ASSERT_TRUE(w.ok()) << w.error();
    EXPECT_EQ(dir.entry_count(), 1u);
    auto out = read_rgbe(path);
    ASSERT_TRUE(out.ok()) << out.error();
    expect_within_quantisation(in, *out);
    EXPECT_EQ(out->metadata().find_all(kMetaHeaderLine),
              (std::vector<std::string>{"# a comment", "pfilt -x 64 -y 33"}));
    ASSERT_NE(out->metadata().find(kMetaSoftware), nullptr);
    EXPECT_EQ(*out->metadata().find(kMetaSoftware), std::string("libhdr ") + version_string());
}

TEST(RgbeRoundTrip, FailedWriteLeavesTargetUntouched) {
    test::TempDir dir;
    const std::string path = dir.file("keep.hdr");
    ASSERT_TRUE(write_rgbe(path, random_image(9, 3, 8)).ok());
    const auto before = std::filesystem::file_size(path);
    Image bad(9, 3, 3, 1.0f);
    bad.metadata().set(kMetaPrimaries, "not numbers");
    auto r = write_rgbe(path, bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(std::filesystem::file_size(path), before);
    EXPECT_EQ(dir.entry_count(), 1u);
    auto missing_dir = write_rgbe(dir.file("no/such/dir/x.hdr"), random_image(9, 3, 8));
    ASSERT_FALSE(missing_dir.ok());
    EXPECT_EQ(missing_dir.error().code, ErrorCode::kIoError);
    EXPECT_NE(missing_dir.error().message.find("x.hdr"), std::string::npos);
}

TEST(RgbeRead, LargeExposureAndSmallExponentRoundOnce) {
    // EXPOSURE 1e6 and exponents 1..24: (M + 0.5) 2^(E - 136) / 1e6 is a subnormal float, and
    // so is a float step 2^(E - 136) / 1e6, which keeps only a few bits (rgbe_fuzz found a
    // channel 2.3 % off). Each channel must be the double value rounded once to float, the
    // larger exponents too, and the row reader must give the same floats.
    const int w = 24;
    std::vector<Code> line(w);
    for (int x = 0; x < w; ++x) {
        line[x] = {static_cast<uint8_t>(128 + 5 * x),
                   static_cast<uint8_t>(255 - 3 * x),
                   131,
                   static_cast<uint8_t>(x == w - 1 ? 200 : 1 + x)};
    }
    Bytes b = header("#?RADIANCE\nEXPOSURE=1000000\nFORMAT=32-bit_rle_rgbe\n", "-Y 1 +X 24");
    put_new_rle(b, line);
    auto im = decode(b);
    ASSERT_TRUE(im.ok()) << im.error();
    for (int x = 0; x < w; ++x) {
        const Code& k = line[x];
        EXPECT_EQ(im->at(x, 0, 0), static_cast<float>(expected_channel(k.r, k.e) / 1e6)) << x;
        EXPECT_EQ(im->at(x, 0, 1), static_cast<float>(expected_channel(k.g, k.e) / 1e6)) << x;
        EXPECT_EQ(im->at(x, 0, 2), static_cast<float>(expected_channel(k.b, k.e) / 1e6)) << x;
    }
    test::TempDir dir;
    const std::string path = dir.file("tiny.hdr");
    {
        std::ofstream out(path, std::ios::binary);
        out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    }
    auto reader = RgbeRowReader::open(path);
    ASSERT_TRUE(reader.ok()) << reader.error();
    std::vector<float> row(3 * w);
    ASSERT_TRUE(reader->read_rows(row).ok());
    for (int i = 0; i < 3 * w; ++i) {
        EXPECT_EQ(row[i], im->data()[i]) << i;
    }
}

TEST(RgbeRoundTrip, ExposureIsWrittenBackAndPixelsPreserved) {
    // A file with EXPOSURE=3: read divides it out, write multiplies it back in, so the second
    // read gives the same pixels and exposure, and the codes in the file are unchanged.
    const int w = 16, h = 4;
    auto codes = test_codes(w, h, 3);
    Bytes b =
        header("#?RADIANCE\nEXPOSURE=1.5\nEXPOSURE= 2\nFORMAT=32-bit_rle_rgbe\n", "-Y 4 +X 16");
    for (int y = 0; y < h; ++y) {
        put_new_rle(b, std::vector<Code>(codes.begin() + y * w, codes.begin() + (y + 1) * w));
    }
    auto first = decode(b);
    ASSERT_TRUE(first.ok()) << first.error();
    EXPECT_EQ(first->metadata().get_double(kMetaExposure), 3.0);
    for (int x = 0; x < w; ++x) {
        EXPECT_FLOAT_EQ(first->at(x, 0, 0),
                        static_cast<float>(expected_channel(codes[x].r, codes[x].e) / 3.0));
    }
    auto again = encode_rgbe(*first);
    ASSERT_TRUE(again.ok()) << again.error();
    EXPECT_NE(again->find("EXPOSURE=3\n"), std::string::npos);
    auto second = decode_rgbe(
        std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(again->data()), again->size()),
        "again.hdr");
    ASSERT_TRUE(second.ok()) << second.error();
    EXPECT_EQ(second->metadata().get_double(kMetaExposure), 3.0);
    EXPECT_EQ(test::max_rel_diff(*first, *second), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Header forms

std::vector<Code> row_of(const std::vector<Code>& codes, int w, int y) {
    return std::vector<Code>(codes.begin() + static_cast<ptrdiff_t>(y) * w,
                             codes.begin() + static_cast<ptrdiff_t>(y + 1) * w);
}

// A file with header `head` (lines ending in "\n" or "\r\n", without the blank line), resolution
// "-Y h +X w" and new-style RLE scanlines of `codes`.
Bytes standard_file(std::string_view head,
                    const std::vector<Code>& codes,
                    int w,
                    int h,
                    std::string_view eol = "\n") {
    Bytes b;
    append(b, head);
    append(b, eol);
    append(b, "-Y " + std::to_string(h) + " +X " + std::to_string(w));
    append(b, eol);
    for (int y = 0; y < h; ++y) {
        put_new_rle(b, row_of(codes, w, y));
    }
    return b;
}

TEST(RgbeHeader, ProgramTypesNoneAndAbsentFormat) {
    const int w = 9, h = 3;
    auto codes = test_codes(w, h, 1);
    for (std::string head : {"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n",
                             "#?RGBE\n",
                             "#?SOMEPROGRAM\nFORMAT=32-bit_rle_rgbe\n",
                             "FORMAT=32-bit_rle_rgbe\n",
                             "",
                             "# only a comment\n"}) {
        auto im = decode(standard_file(head, codes, w, h));
        ASSERT_TRUE(im.ok()) << "header '" << head << "': " << im.error();
        expect_image_equals_codes(*im, codes, w, h);
    }
}

TEST(RgbeHeader, FormatWithSpaces) {
    const int w = 9, h = 2;
    auto codes = test_codes(w, h, 2);
    for (std::string line : {"FORMAT= 32-bit_rle_rgbe",
                             "FORMAT =32-bit_rle_rgbe",
                             "FORMAT\t=\t32-bit_rle_rgbe  ",
                             "FORMAT=32-bit_rle_rgbe \t"}) {
        auto im = decode(standard_file("#?RADIANCE\n" + line + "\n", codes, w, h));
        ASSERT_TRUE(im.ok()) << "'" << line << "': " << im.error();
        expect_image_equals_codes(*im, codes, w, h);
        EXPECT_TRUE(im->metadata().find_all(kMetaHeaderLine).empty());
    }
}

TEST(RgbeHeader, CrlfLineEnds) {
    const int w = 12, h = 4;
    auto codes = test_codes(w, h, 3);
    auto im = decode(
        standard_file("#?RADIANCE\r\n# made on Windows\r\nEXPOSURE=2\r\nFORMAT=32-bit_rle_rgbe\r\n",
                      codes,
                      w,
                      h,
                      "\r\n"));
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->metadata().find_all(kMetaHeaderLine),
              std::vector<std::string>{"# made on Windows"});
    EXPECT_EQ(im->metadata().get_double(kMetaExposure), 2.0);
    EXPECT_EQ(im->at(3, 2, 1), static_cast<float>(expected_channel(codes[27].g, codes[27].e) / 2));
}

TEST(RgbeHeader, LongLinesAndManyLinesAreKept) {
    const int w = 8, h = 2;
    auto codes = test_codes(w, h, 4);
    std::string head = "#?RADIANCE\n";
    const std::string long_line = "# " + std::string(70000, 'x');
    head += long_line + "\n";
    std::vector<std::string> expected{long_line};
    for (int i = 0; i < 5000; ++i) {
        expected.push_back("rpict -x 512 -y 512 pass " + std::to_string(i));
        head += expected.back() + "\n";
    }
    head += "GAMMA=1\nFORMAT=32-bit_rle_rgbe\n";
    expected.push_back("GAMMA=1");
    auto im = decode(standard_file(head, codes, w, h));
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->metadata().find_all(kMetaHeaderLine), expected);
    expect_image_equals_codes(*im, codes, w, h);
}

TEST(RgbeHeader, KnownKeysAreCumulativeAndKept) {
    const int w = 8, h = 1;
    auto codes = test_codes(w, h, 5);
    auto im =
        decode(standard_file("#?RADIANCE\n"
                             "EXPOSURE=0.5\n"
                             "COLORCORR=1 2 0.5\n"
                             "COLORCORR= 2 2 2\n"
                             "PIXASPECT=2\n"
                             "PIXASPECT=0.25\n"
                             "PRIMARIES=0.640 0.330 0.300 0.600 0.150 0.060 0.3127 0.3290\n"
                             "VIEW= -vtv -vp 0 0 0\n"
                             "VIEW=-vh 45 -vv 30\n"
                             "SOFTWARE=rpict 5.4\n"
                             "EXPOSURE=8\n"
                             "FORMAT=32-bit_rle_rgbe\n",
                             codes,
                             w,
                             h));
    ASSERT_TRUE(im.ok()) << im.error();
    const Metadata& md = im->metadata();
    EXPECT_EQ(md.get_double(kMetaExposure), 4.0);
    EXPECT_EQ(*md.find(kMetaColorCorr), "2 4 1");
    EXPECT_EQ(md.get_double(kMetaPixAspect), 0.5);
    EXPECT_EQ(*md.find(kMetaPrimaries), "0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329");
    EXPECT_EQ(*md.find(kMetaView), "-vtv -vp 0 0 0 -vh 45 -vv 30");
    EXPECT_EQ(*md.find(kMetaSoftware), "rpict 5.4");
    EXPECT_TRUE(md.find_all(kMetaHeaderLine).empty());
    // EXPOSURE is divided out; COLORCORR is not applied.
    EXPECT_EQ(im->at(0, 0, 0), static_cast<float>(expected_channel(codes[0].r, codes[0].e) / 4));

    // Written back: the same keys, then read again to the same values.
    auto bytes = encode_rgbe(*im);
    ASSERT_TRUE(bytes.ok()) << bytes.error();
    auto again = decode(Bytes(bytes->begin(), bytes->end()));
    ASSERT_TRUE(again.ok()) << again.error();
    for (std::string_view key :
         {kMetaExposure, kMetaColorCorr, kMetaPixAspect, kMetaPrimaries, kMetaView}) {
        ASSERT_NE(again->metadata().find(key), nullptr) << key;
        EXPECT_EQ(*again->metadata().find(key), *md.find(key)) << key;
    }
    EXPECT_EQ(*again->metadata().find(kMetaSoftware), std::string("libhdr ") + version_string());
    EXPECT_EQ(again->metadata().find_all(kMetaHeaderLine),
              std::vector<std::string>{"SOFTWARE=rpict 5.4"});
    EXPECT_EQ(test::max_rel_diff(*im, *again), 0.0);
}

TEST(RgbeHeader, DegeneratePrimariesAreKeptAsAHeaderLine) {
    // Photoshop writes "PRIMARIES=0 0 0 0 0 0 0 0" (see shared/data/probes/studio_small_03_1k).
    const int w = 8, h = 1;
    auto codes = test_codes(w, h, 6);
    auto im = decode(standard_file(
        "#?RADIANCE\nPRIMARIES=0 0 0 0 0 0 0 0\nFORMAT=32-bit_rle_rgbe\n", codes, w, h));
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->metadata().find(kMetaPrimaries), nullptr);
    EXPECT_EQ(im->metadata().find_all(kMetaHeaderLine),
              std::vector<std::string>{"PRIMARIES=0 0 0 0 0 0 0 0"});
}

TEST(RgbeHeader, WriterRejectsBadMetadata) {
    Image im(8, 2, 3, 1.0f);
    im.metadata().add(kMetaHeaderLine, "two\nlines");
    auto r = encode_rgbe(im);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    Image im2(8, 2, 3, 1.0f);
    im2.metadata().set(kMetaExposure, "-1");
    auto r2 = encode_rgbe(im2);
    ASSERT_FALSE(r2.ok());
    EXPECT_EQ(r2.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r2.error().message.find("exposure"), std::string::npos);
    test::TempDir dir;
    auto r3 = write_rgbe(dir.file("x.hdr"), Image(4, 4, 1));
    ASSERT_FALSE(r3.ok());
    EXPECT_EQ(r3.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(r3.error().message.find("x.hdr"), std::string::npos);
    EXPECT_EQ(dir.entry_count(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Orientations: each of the eight resolution lines, built from a known displayed image.

struct OrientationCase {
    const char* name;
    bool y_major;
    // (scanline s, pixel p) -> displayed (x, y), y = 0 the top row, written out per case from
    // Radiance's conventions (X right, Y up; first axis = scanline-to-scanline).
    std::function<std::pair<int, int>(int s, int p, int w, int h)> map;
};

const std::vector<OrientationCase>& orientation_cases() {
    static const std::vector<OrientationCase> cases = {
        {"-Y %H +X %W",
         true,
         [](int s, int p, int, int) {
             return std::pair{p, s};
         }},
        {"-Y %H -X %W",
         true,
         [](int s, int p, int w, int) {
             return std::pair{w - 1 - p, s};
         }},
        {"+Y %H +X %W",
         true,
         [](int s, int p, int, int h) {
             return std::pair{p, h - 1 - s};
         }},
        {"+Y %H -X %W",
         true,
         [](int s, int p, int w, int h) {
             return std::pair{w - 1 - p, h - 1 - s};
         }},
        {"+X %W -Y %H",
         false,
         [](int s, int p, int, int) {
             return std::pair{s, p};
         }},
        {"+X %W +Y %H",
         false,
         [](int s, int p, int, int h) {
             return std::pair{s, h - 1 - p};
         }},
        {"-X %W +Y %H",
         false,
         [](int s, int p, int w, int h) {
             return std::pair{w - 1 - s, h - 1 - p};
         }},
        {"-X %W -Y %H",
         false,
         [](int s, int p, int w, int) {
             return std::pair{w - 1 - s, p};
         }},
    };
    return cases;
}

std::string fill_res(std::string pattern, int w, int h) {
    pattern.replace(pattern.find("%H"), 2, std::to_string(h));
    pattern.replace(pattern.find("%W"), 2, std::to_string(w));
    return pattern;
}

TEST(RgbeOrientation, AllEightInTrueOrientation) {
    // Sizes where rows, columns or both are long enough for new-style RLE, or neither.
    for (auto [w, h] : {std::pair{11, 9}, std::pair{13, 5}, std::pair{5, 13}, std::pair{3, 4}}) {
        const auto display = test_codes(w, h, 1000 + w * h);
        for (const OrientationCase& oc : orientation_cases()) {
            const int nscan = oc.y_major ? h : w;
            const int len = oc.y_major ? w : h;
            Bytes b = header("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", fill_res(oc.name, w, h));
            for (int s = 0; s < nscan; ++s) {
                std::vector<Code> line(len);
                for (int p = 0; p < len; ++p) {
                    auto [x, y] = oc.map(s, p, w, h);
                    line[p] = display[static_cast<size_t>(y) * w + x];
                }
                if (len >= 8) {
                    put_new_rle(b, line);
                } else {
                    put_flat(b, line);
                }
            }
            SCOPED_TRACE(fill_res(oc.name, w, h));
            auto im = decode(b);
            ASSERT_TRUE(im.ok()) << im.error();
            expect_image_equals_codes(*im, display, w, h);
        }
    }
}

TEST(RgbeOrientation, PlusYMeansBottomRowFirst) {
    // A concrete check of the convention, independent of the table above: in "+Y 2 +X 1" the
    // first scanline is the bottom row (Radiance's Y axis points up).
    Bytes b = header("", "+Y 2 +X 1");
    put_flat(b, {{255, 0, 0, 129}});  // bottom: red
    put_flat(b, {{0, 0, 255, 129}});  // top: blue
    auto im = decode(b);
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_GT(im->at(0, 0, 2), 1.0f);  // top row is blue
    EXPECT_GT(im->at(0, 1, 0), 1.0f);  // bottom row is red
    // "+X 2 -Y 1": two scanlines, each a column; the first is the left one.
    Bytes c = header("", "+X 2 -Y 1");
    put_flat(c, {{255, 0, 0, 129}});
    put_flat(c, {{0, 0, 255, 129}});
    auto im2 = decode(c);
    ASSERT_TRUE(im2.ok()) << im2.error();
    ASSERT_EQ(im2->width(), 2);
    ASSERT_EQ(im2->height(), 1);
    EXPECT_GT(im2->at(0, 0, 0), 1.0f);
    EXPECT_GT(im2->at(1, 0, 2), 1.0f);
}

// ---------------------------------------------------------------------------------------------
// Scanline kinds

TEST(RgbeScanlines, FlatInRleRangeWidth) {
    const int w = 20, h = 3;
    auto codes = test_codes(w, h, 9);
    // A flat first pixel starting with 2 that is not an RLE marker: (2, g != 2, ...) and
    // (2, 2, b >= 128, ...), which Radiance reads as pixels.
    codes[0] = {2, 200, 50, 130};
    codes[w] = {2, 2, 200, 131};
    Bytes b = header("", "-Y 3 +X 20");
    for (int y = 0; y < h; ++y) {
        put_flat(b, row_of(codes, w, y));
    }
    auto im = decode(b);
    ASSERT_TRUE(im.ok()) << im.error();
    expect_image_equals_codes(*im, codes, w, h);
}

std::vector<Code> runny_line(int len, uint64_t seed) {
    // Stretches of repeated pixels of length 1 .. 700, so that old-style counts need one or two
    // markers (700 = 188 + 2 * 256).
    Rng rng(seed);
    std::vector<Code> line;
    auto base = test_codes(len, 1, seed);
    size_t i = 0;
    while (static_cast<int>(line.size()) < len) {
        const int rep =
            std::min<int>(len - static_cast<int>(line.size()),
                          rng.uniform_double() < 0.3 ? uni_int(rng, 250, 700) : uni_int(rng, 1, 3));
        for (int k = 0; k < rep; ++k) {
            line.push_back(base[i % base.size()]);
        }
        ++i;
    }
    return line;
}

TEST(RgbeScanlines, OldStyleRleIncludingMultiByteCounts) {
    for (int w : {5, 1000, 40000}) {
        const int h = 3;
        std::vector<Code> codes;
        Bytes b = header("#?RADIANCE\n", "-Y 3 +X " + std::to_string(w));
        for (int y = 0; y < h; ++y) {
            auto line = runny_line(w, 77 + y + w);
            put_old_rle(b, line);
            codes.insert(codes.end(), line.begin(), line.end());
        }
        SCOPED_TRACE(w);
        auto im = decode(b);
        ASSERT_TRUE(im.ok()) << im.error();
        expect_image_equals_codes(*im, codes, w, h);
    }
}

TEST(RgbeScanlines, ExplicitMultiMarkerCount) {
    // 1 + 0 + 2 * 256 = 513 pixels from one pixel and two markers: 1 1 1 0, 1 1 1 2.
    Bytes b = header("", "-Y 1 +X 513");
    b.insert(b.end(), {10, 20, 30, 140, 1, 1, 1, 0, 1, 1, 1, 2});
    auto im = decode(b);
    ASSERT_TRUE(im.ok()) << im.error();
    for (int x = 0; x < 513; ++x) {
        ASSERT_EQ(im->at(x, 0, 2), static_cast<float>(expected_channel(30, 140)));
    }
}

TEST(RgbeScanlines, MixedKindsInOneFile) {
    const int w = 600, h = 6;
    std::vector<Code> codes;
    Bytes b = header("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", "-Y 6 +X 600");
    for (int y = 0; y < h; ++y) {
        auto line = runny_line(w, 500 + y);
        switch (y % 3) {
            case 0:
                put_new_rle(b, line);
                break;
            case 1:
                put_old_rle(b, line);
                break;
            default:
                put_flat(b, line);
                break;
        }
        codes.insert(codes.end(), line.begin(), line.end());
    }
    auto im = decode(b);
    ASSERT_TRUE(im.ok()) << im.error();
    expect_image_equals_codes(*im, codes, w, h);
}

TEST(RgbeScanlines, TrailingBytesAfterTheLastScanlineAreIgnored) {
    const int w = 8, h = 2;
    auto codes = test_codes(w, h, 12);
    Bytes b = standard_file("", codes, w, h);
    append(b, "trailing junk");
    auto im = decode(b);
    ASSERT_TRUE(im.ok()) << im.error();
    expect_image_equals_codes(*im, codes, w, h);
}

// ---------------------------------------------------------------------------------------------
// XYZE

// XYZ of a colour of luminance Y at chromaticity (x, y).
std::array<float, 3> xyz_of(double x, double y, double lum) {
    return {static_cast<float>(x / y * lum),
            static_cast<float>(lum),
            static_cast<float>((1 - x - y) / y * lum)};
}

Bytes xyze_file(std::string_view head, const std::vector<std::array<float, 3>>& xyz) {
    Bytes b = header(std::string("#?RADIANCE\nFORMAT=32-bit_rle_xyze\n") + std::string(head),
                     "-Y 1 +X " + std::to_string(xyz.size()));
    for (const auto& v : xyz) {
        uint8_t c[4];
        rgbe_detail::encode_pixel(v[0], v[1], v[2], c);
        b.insert(b.end(), c, c + 4);
    }
    return b;
}

TEST(RgbeXyze, StandardPrimariesWhiteAndPrimaries) {
    // Radiance's standard primaries: R (0.640, 0.330), G (0.290, 0.600), B (0.150, 0.060),
    // white E (1/3, 1/3). E white maps to R = G = B; each primary to its own channel only.
    // Pixels are divided by 179 lm/W (photometric XYZ -> radiometric RGB).
    auto im = decode(xyze_file("",
                               {xyz_of(1.0 / 3, 1.0 / 3, 179.0),
                                xyz_of(0.640, 0.330, 179.0),
                                xyz_of(0.290, 0.600, 179.0),
                                xyz_of(0.150, 0.060, 179.0)}));
    ASSERT_TRUE(im.ok()) << im.error();
    const double q = 1.0 / 64;  // RGBE quantisation (the XYZ codes carry ~1/256 relative error)
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(im->at(0, 0, c), 1.0, q) << c;
    }
    for (int prim = 0; prim < 3; ++prim) {
        const float* p = im->pixel(1 + prim, 0);
        // Y = bright(rgb) with Radiance's weights for these primaries (CIE_rf, CIE_gf, CIE_bf).
        const float lum = 0.2651f * p[0] + 0.6701f * p[1] + 0.0648f * p[2];
        EXPECT_NEAR(lum, 1.0, 2 * q) << "primary " << prim;
        // The XYZ code is quantised relative to its largest component (Z = 13x Y for blue), and
        // a slightly negative channel is then clipped towards grey: allow 2% of the primary.
        for (int c = 0; c < 3; ++c) {
            if (c != prim) {
                EXPECT_LT(p[c], 0.02 * p[prim]) << "primary " << prim << " channel " << c;
                EXPECT_GE(p[c], 0.0f);
            }
        }
    }
    EXPECT_EQ(im->metadata().get_double(kMetaExposure), 179.0);
    EXPECT_EQ(*im->metadata().find(kMetaPrimaries),
              "0.64 0.33 0.29 0.6 0.15 0.06 0.3333333333333333 0.3333333333333333");
}

TEST(RgbeXyze, FilePrimariesExposureAndWhiteBalance) {
    // Rec.709 primaries with the D65 white: ra_xyze -r white-balances from E to D65 (von Kries,
    // sharp space), so the E white comes out R = G = B, and the Rec.709 green primary's XYZ,
    // adapted the other way first, is not pure; we check the white, the exposure and the
    // primaries' luminance order instead.
    const std::string prims = "PRIMARIES=0.64 0.33 0.30 0.60 0.15 0.06 0.3127 0.3290\n";
    auto im = decode(xyze_file(prims + "EXPOSURE=2\n", {xyz_of(1.0 / 3, 1.0 / 3, 358.0)}));
    ASSERT_TRUE(im.ok()) << im.error();
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(im->at(0, 0, c), 1.0, 1.0 / 64) << c;  // 358 / (2 * 179)
    }
    EXPECT_EQ(im->metadata().get_double(kMetaExposure), 358.0);
    EXPECT_EQ(*im->metadata().find(kMetaPrimaries), "0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329");
}

TEST(RgbeXyze, OutOfGamutColoursAreDesaturatedNotNegative) {
    // Pure Y (0, 1, 0) lies outside every RGB gamut: ra_xyze's clipgamut moves it towards the
    // grey of equal brightness until no channel is negative, keeping the brightness.
    auto im = decode(xyze_file("", {{0.0f, 179.0f, 0.0f}, {0.0f, 0.0f, 179.0f}}));
    ASSERT_TRUE(im.ok()) << im.error();
    for (int x = 0; x < 2; ++x) {
        const float* p = im->pixel(x, 0);
        EXPECT_GE(std::min(p[0], std::min(p[1], p[2])), 0.0f);
        EXPECT_LT(std::min(p[0], std::min(p[1], p[2])), 1e-6f);  // clipped onto the face
    }
    const float* p = im->pixel(0, 0);
    EXPECT_NEAR(0.2651f * p[0] + 0.6701f * p[1] + 0.0648f * p[2], 1.0, 1.0 / 64);
}

TEST(RgbeXyze, ReadWriteReadKeepsPixelsAndExposure) {
    // Written back as RGBE with EXPOSURE=179 * file exposure, i.e. the pixel values
    // `ra_xyze -r` would store; read again, the same radiance comes out.
    std::vector<std::array<float, 3>> xyz;
    for (int i = 0; i < 16; ++i) {
        xyz.push_back(xyz_of(0.25 + 0.01 * i, 0.3 + 0.005 * i, 10.0 + 40.0 * i));
    }
    auto first = decode(xyze_file("EXPOSURE=0.5\n", xyz));
    ASSERT_TRUE(first.ok()) << first.error();
    EXPECT_EQ(first->metadata().get_double(kMetaExposure), 89.5);
    auto bytes = encode_rgbe(*first);
    ASSERT_TRUE(bytes.ok()) << bytes.error();
    EXPECT_NE(bytes->find("EXPOSURE=89.5\n"), std::string::npos);
    EXPECT_NE(bytes->find("FORMAT=32-bit_rle_rgbe\n"), std::string::npos);
    auto second = decode(Bytes(bytes->begin(), bytes->end()));
    ASSERT_TRUE(second.ok()) << second.error();
    expect_within_quantisation(*first, *second, 89.5);
    EXPECT_EQ(*second->metadata().find(kMetaPrimaries), *first->metadata().find(kMetaPrimaries));
}

TEST(RgbeCorrupt, ImplausibleExposureProduct) {
    const int w = 8, h = 1;
    auto codes = test_codes(w, h, 14);
    auto im = decode(standard_file("EXPOSURE=1e20\nEXPOSURE=1e20\n", codes, w, h), "e.hdr");
    ASSERT_FALSE(im.ok());
    EXPECT_EQ(im.error().code, ErrorCode::kCorruptData);
    EXPECT_NE(im.error().message.find("e.hdr: implausible EXPOSURE"), std::string::npos)
        << im.error();
}

TEST(RgbeCorrupt, XyzeExposureWhoseReadValueLeavesTheRange) {
    // An XYZE file's exposure is read as 179 times its own; 1e29 would come back as 1.79e31,
    // which no file we write or read may hold, so the file is refused (1e27 is read).
    const std::vector<std::array<float, 3>> xyz = {{1.0f, 1.0f, 1.0f}};
    auto far = decode(xyze_file("EXPOSURE=1e29\n", xyz), "x.hdr");
    ASSERT_FALSE(far.ok());
    EXPECT_EQ(far.error().code, ErrorCode::kCorruptData);
    EXPECT_NE(far.error().message.find("x.hdr: implausible EXPOSURE"), std::string::npos)
        << far.error();
    auto near = decode(xyze_file("EXPOSURE=1e27\n", xyz), "x.hdr");
    ASSERT_TRUE(near.ok()) << near.error();
    auto bytes = encode_rgbe(*near);
    ASSERT_TRUE(bytes.ok()) << bytes.error();
    EXPECT_TRUE(decode(Bytes(bytes->begin(), bytes->end())).ok());
}

TEST(RgbeWrite, RefusesHeaderValuesTheReaderWouldRefuse) {
    for (std::string_view key : {kMetaExposure, kMetaPixAspect}) {
        Image im(2, 2, 3, 0.5f);
        im.metadata().set(key, "1e31");
        auto bytes = encode_rgbe(im);
        ASSERT_FALSE(bytes.ok()) << key;
        EXPECT_EQ(bytes.error().code, ErrorCode::kInvalidData);
        EXPECT_NE(bytes.error().message.find("1e31"), std::string::npos) << bytes.error();
    }
    Image im(2, 2, 3, 0.5f);
    im.metadata().set(kMetaColorCorr, "1 1e-31 1");
    EXPECT_FALSE(encode_rgbe(im).ok());
}

// ---------------------------------------------------------------------------------------------
// Stored fixtures (tests/data/io, made by make_rgbe_fixtures.py: pixel (x, y) has the code
// code(x / 4, y) below, whatever the file's orientation and scanline kinds).

Code fixture_code(int u, int y) {
    return {static_cast<uint8_t>(128 + (u * 7 + y * 13) % 128),
            static_cast<uint8_t>((u * 3 + y * 5) % 256),
            static_cast<uint8_t>((u * 11 + y) % 256),
            static_cast<uint8_t>(120 + (u + y) % 16)};
}

TEST(RgbeFixtures, EveryStoredValidFileDecodesToItsImage) {
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(test::test_data("io/rgbe"))) {
        const std::string path = entry.path().string();
        SCOPED_TRACE(path);
        auto im = read_rgbe(path);
        ASSERT_TRUE(im.ok()) << im.error();
        std::vector<Code> codes;
        for (int y = 0; y < im->height(); ++y) {
            for (int x = 0; x < im->width(); ++x) {
                codes.push_back(fixture_code(x / 4, y));
            }
        }
        const std::string stem = entry.path().stem().string();
        const std::string size = stem.substr(stem.rfind('_') + 1);
        EXPECT_EQ(std::to_string(im->width()) + "x" + std::to_string(im->height()), size);
        expect_image_equals_codes(*im, codes, im->width(), im->height());
        ++count;
    }
    EXPECT_GE(count, 11);
}

struct CorruptCase {
    const char* file;
    ErrorCode code;
    const char* fault;  // a fragment the message must contain
};

TEST(RgbeCorrupt, EachRegressionFileGivesItsError) {
    const CorruptCase cases[] = {
        {"empty.hdr", ErrorCode::kCorruptData, "empty file"},
        {"png_renamed.hdr", ErrorCode::kCorruptData, "not a Radiance picture: a PNG file"},
        {"missing_header_end.hdr", ErrorCode::kCorruptData, "missing header end"},
        {"no_resolution_line.hdr", ErrorCode::kCorruptData, "no resolution line"},
        {"unknown_format.hdr", ErrorCode::kUnsupported, "unknown FORMAT '32-bit_rle_cmyk'"},
        {"bad_resolution.hdr", ErrorCode::kCorruptData, "bad resolution line '-Y four +X 16'"},
        {"negative_resolution.hdr", ErrorCode::kCorruptData, "size -4 is not positive"},
        {"zero_resolution.hdr", ErrorCode::kCorruptData, "size 0 is not positive"},
        {"absurd_resolution.hdr",
         ErrorCode::kCorruptData,
         "resolution 100000x100000 needs at least 400000 bytes"},
        {"huge_resolution.hdr", ErrorCode::kCorruptData, "absurd resolution"},
        {"truncated.hdr", ErrorCode::kCorruptData, "truncated"},
        {"truncated_flat.hdr", ErrorCode::kCorruptData, "scanline 2 of 3: truncated"},
        {"rle_run_overrun.hdr",
         ErrorCode::kCorruptData,
         "scanline 0 of 1: RLE run overruns the scanline"},
        {"rle_literal_overrun.hdr", ErrorCode::kCorruptData, "RLE run overruns the scanline"},
        {"scanline_length_mismatch.hdr",
         ErrorCode::kCorruptData,
         "RLE scanline length 20 disagrees with the scanline length 16"},
        {"zero_length_run.hdr", ErrorCode::kCorruptData, "zero-length RLE run"},
        {"old_rle_overrun.hdr", ErrorCode::kCorruptData, "old-style RLE run overruns"},
        {"old_rle_no_previous_pixel.hdr", ErrorCode::kCorruptData, "marker before any pixel"},
        {"old_rle_bomb.hdr", ErrorCode::kUnsupported, "exceeds the limit"},
        {"bad_exposure.hdr", ErrorCode::kCorruptData, "bad EXPOSURE value 'bright'"},
    };
    // Any other .hdr dropped into corrupt/ (by another module's tests too) must fail cleanly.
    for (const auto& entry : std::filesystem::directory_iterator(test::test_data("io/corrupt"))) {
        if (entry.path().extension() != ".hdr") {
            continue;
        }
        auto im = read_rgbe(entry.path().string());
        ASSERT_FALSE(im.ok()) << entry.path() << " decoded";
        EXPECT_EQ(im.error().message.rfind(entry.path().string() + ": ", 0), 0u) << im.error();
    }
    for (const CorruptCase& c : cases) {
        const std::string path = test::test_data(std::string("io/corrupt/") + c.file);
        ASSERT_TRUE(std::filesystem::exists(path)) << path;
        auto im = read_rgbe(path);
        ASSERT_FALSE(im.ok()) << c.file << " decoded";
        EXPECT_EQ(im.error().code, c.code) << c.file << ": " << im.error();
        EXPECT_EQ(im.error().message.rfind(path + ": ", 0), 0u)
            << "message does not start with the file name: " << im.error();
        EXPECT_NE(im.error().message.find(c.fault), std::string::npos)
            << c.file << ": " << im.error();
    }
}

TEST(RgbeCorrupt, EveryPrefixOfAValidFileFailsCleanly) {
    // Truncation at every byte: never a crash (ASan/UBSan run this), always an error naming the
    // file, except the complete file.
    const std::string path = test::test_data("io/rgbe/mixed_kinds_24x6.hdr");
    std::ifstream in(path, std::ios::binary);
    Bytes all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(all.size(), 100u);
    for (size_t n = 0; n < all.size(); ++n) {
        auto im = decode(Bytes(all.begin(), all.begin() + static_cast<ptrdiff_t>(n)), "cut.hdr");
        ASSERT_FALSE(im.ok()) << "prefix of " << n << " bytes decoded";
        ASSERT_EQ(im.error().message.rfind("cut.hdr: ", 0), 0u) << im.error();
    }
    EXPECT_TRUE(decode(all).ok());
}

TEST(RgbeCorrupt, MaxPixelsOptionBoundsTheAllocation) {
    const int w = 64, h = 64;
    auto codes = test_codes(w, h, 13);
    Bytes b = standard_file("", codes, w, h);
    RgbeReadOptions small;
    small.max_pixels = 4095;
    auto im = decode_rgbe(std::span<const uint8_t>(b.data(), b.size()), "big.hdr", small);
    ASSERT_FALSE(im.ok());
    EXPECT_EQ(im.error().code, ErrorCode::kUnsupported);
    small.max_pixels = 4096;
    EXPECT_TRUE(decode_rgbe(std::span<const uint8_t>(b.data(), b.size()), "big.hdr", small).ok());
}

TEST(RgbeCorrupt, MissingFileIsAnIoError) {
    auto im = read_rgbe("/nonexistent/dir/x.hdr");
    ASSERT_FALSE(im.ok());
    EXPECT_EQ(im.error().code, ErrorCode::kIoError);
    EXPECT_NE(im.error().message.find("/nonexistent/dir/x.hdr"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Real files, cross-checked against OpenCV (which decodes M * 2^(E-136), without the +0.5).

void expect_matches_opencv(const std::string& path, const Image& im) {
    cv::Mat cvim = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    ASSERT_FALSE(cvim.empty()) << path;
    ASSERT_EQ(cvim.type(), CV_32FC3);
    ASSERT_EQ(cvim.cols, im.width());
    ASSERT_EQ(cvim.rows, im.height());
    for (int y = 0; y < im.height(); ++y) {
        const cv::Vec3f* row = cvim.ptr<cv::Vec3f>(y);
        for (int x = 0; x < im.width(); ++x) {
            const float* p = im.pixel(x, y);
            const float ocv[3] = {row[x][2], row[x][1], row[x][0]};  // BGR
            if (p[0] == 0 && p[1] == 0 && p[2] == 0) {
                ASSERT_EQ(ocv[0] + ocv[1] + ocv[2], 0.0f) << "x=" << x << " y=" << y;
                continue;
            }
            // OpenCV gives M * step, we give (M + 0.5) * step, step = 2^(E-136) shared by the
            // three channels: recover step and check both decodes of every channel exactly.
            const double step = 2.0 * (double(p[0]) - ocv[0]);
            int e = 0;
            ASSERT_EQ(std::frexp(step, &e), 0.5)
                << "step not a power of two at x=" << x << " y=" << y;
            for (int c = 0; c < 3; ++c) {
                const double m = ocv[c] / step;
                ASSERT_EQ(m, std::floor(m)) << "x=" << x << " y=" << y;
                ASSERT_LE(m, 255.0);
                ASSERT_EQ(double(p[c]), (m + 0.5) * step) << "x=" << x << " y=" << y;
            }
        }
    }
}

double max_channel(const Image& im) {
    float m = 0;
    for (float v : im.data()) {
        m = std::max(m, v);
    }
    return m;
}

double min_channel(const Image& im) {
    float m = INFINITY;
    for (float v : im.data()) {
        m = std::min(m, v);
    }
    return m;
}

TEST(RgbeRealFiles, GraceLatLong) {
    // shared/data/hdr/README.txt: 256x128, max 3504, min 0, EXPOSURE=1, stb comment line.
    const std::string path = test::shared_data("hdr/grace.hdr");
    auto im = read_rgbe(path);
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->width(), 256);
    EXPECT_EQ(im->height(), 128);
    EXPECT_NEAR(max_channel(*im), 3504, 3504 * 0.005);
    EXPECT_EQ(min_channel(*im), 0.0);
    EXPECT_EQ(im->metadata().get_double(kMetaExposure), 1.0);
    EXPECT_EQ(im->metadata().find_all(kMetaHeaderLine),
              std::vector<std::string>{"# Written by stb_image_write.h"});
    expect_matches_opencv(path, *im);
}

TEST(RgbeRealFiles, UffiziLatLong) {
    const std::string path = test::shared_data("hdr/uffizi.hdr");
    auto im = read_rgbe(path);
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->width(), 256);
    EXPECT_EQ(im->height(), 128);
    EXPECT_NEAR(max_channel(*im), 15.9, 0.1);
    EXPECT_EQ(min_channel(*im), 0.0);
    expect_matches_opencv(path, *im);
}

TEST(RgbeRealFiles, GraceProbeAngularMap) {
    // shared/data/probes/README.txt: 1000x1000, HDR Shop header, max luminance ~518.6.
    const std::string path = test::shared_data("probes/grace_probe.hdr");
    auto im = read_rgbe(path);
    ASSERT_TRUE(im.ok()) << im.error();
    EXPECT_EQ(im->width(), 1000);
    EXPECT_EQ(im->height(), 1000);
    double max_lum = 0;
    for (int y = 0; y < im->height(); ++y) {
        for (int x = 0; x < im->width(); ++x) {
            const float* p = im->pixel(x, y);
            max_lum = std::max<double>(max_lum, luminance_rec709(p[0], p[1], p[2]));
        }
    }
    EXPECT_NEAR(max_lum, 518.6, 518.6 * 0.01);
    EXPECT_EQ(im->metadata().find_all(kMetaHeaderLine),
              std::vector<std::string>{"# Made with 100% pure HDR Shop"});
    expect_matches_opencv(path, *im);
}

TEST(RgbeRealFiles, OurOutputReadsInOpenCV) {
    test::TempDir dir;
    Image in = random_image(300, 20, 11, -10, 10);
    const std::string path = dir.file("ours.hdr");
    ASSERT_TRUE(write_rgbe(path, in).ok());
    auto ours = read_rgbe(path);
    ASSERT_TRUE(ours.ok());
    expect_matches_opencv(path, *ours);
}

}  // namespace
}  // namespace hdr::io
