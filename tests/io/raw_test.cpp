// SPDX-License-Identifier: MIT
// Camera raw files through LibRaw (hdr/io/raw.h), on synthetic DNGs written by
// support/dng_writer with known black and white levels, exposure tags, white balance and data.

#include "hdr/io/raw.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/rng.h"

#include "support/dng_writer.h"
#include "support/test_support.h"

namespace hdr::io {
namespace {

/// A flat scene: every pixel camera RGB `rgb` (fractions of the white level at exposure 1).
Image flat(int w, int h, std::array<float, 3> rgb) {
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < 3; ++c) {
                img.at(x, y, c) = rgb[static_cast<size_t>(c)];
            }
        }
    }
    return img;
}

/// One noise-free frame of `scene` at exposure time t (ISO 100).
test::DngFrame frame_of(const Image& scene, double t, int iso = 100) {
    test::RawBracketParams p;
    p.times = {t};
    p.isos = {iso};
    p.full_well = 0;
    p.read_noise = 0;
    return test::make_raw_bracket(scene, p)[0];
}

std::string write(const test::TempDir& dir, const std::string& name, const test::DngFrame& f) {
    const std::string path = dir.file(name);
    const std::string err = test::write_dng(path, f);
    EXPECT_EQ(err, "") << path;
    return path;
}

TEST(RawRead, BlackWhiteAndExposureComeFromTheFile) {
    test::TempDir dir;
    test::DngFrame f = frame_of(flat(32, 24, {0.2f, 0.4f, 0.1f}), 1.0 / 8, 400);
    f.black_level = 512;
    f.white_level = 15000;
    f.f_number = 5.6;
    f.as_shot_neutral = {0.5, 1.0, 0.8};
    // Re-expose with the new levels (the generator used its defaults).
    for (uint16_t& v : f.cfa) {
        v = static_cast<uint16_t>(std::lround(512 + (v - 256.0) / (16383 - 256) * (15000 - 512)));
    }
    const std::string path = write(dir, "a.dng", f);
    auto info = read_raw_info(path);
    ASSERT_TRUE(info.ok()) << info.error();
    EXPECT_EQ(info->black, (std::array<double, 3>{512, 512, 512}));
    EXPECT_EQ(info->white, 15000);
    ASSERT_TRUE(info->exposure.exposure_time && info->exposure.iso && info->exposure.f_number);
    EXPECT_NEAR(*info->exposure.exposure_time, 0.125, 1e-9);
    EXPECT_EQ(*info->exposure.iso, 400);
    EXPECT_NEAR(*info->exposure.f_number, 5.6, 1e-6);
    EXPECT_EQ(info->cfa, "RGGB");
    EXPECT_EQ(info->width, 32);
    EXPECT_EQ(info->height, 24);
    ASSERT_TRUE(info->has_as_shot);
    EXPECT_NEAR(info->as_shot[0], 2.0, 1e-5);  // 1 / AsShotNeutral, G = 1
    EXPECT_NEAR(info->as_shot[2], 1.25, 1e-5);

    // The data: (raw - black) / (white - black) per channel; a flat field demosaics exactly.
    // X = rgb * t * ISO/100 = rgb * 0.5.
    auto raw = read_raw(path);
    ASSERT_TRUE(raw.ok()) << raw.error();
    EXPECT_EQ(raw->camera.width, 32);
    EXPECT_EQ(raw->camera.bits, 16);
    const double expect[3] = {0.1, 0.2, 0.05};
    for (int c = 0; c < 3; ++c) {
        const double v = raw->camera.at(16, 12, c) / 65535.0;
        // One raw step is 1/14488 of the range; rounding in the generator and in LibRaw's
        // scaling stays within 1.5 steps.
        EXPECT_NEAR(v, expect[c], 1.5 / (15000 - 512)) << "channel " << c;
    }
    EXPECT_EQ(raw->info.clipped_sites, 0u);
    EXPECT_EQ(std::count(raw->clipped.begin(), raw->clipped.end(), uint8_t{1}), 0);
}

TEST(RawRead, ClippedSitesMarkTheirOwnColourWithinTheRadius) {
    test::TempDir dir;
    test::DngFrame f = frame_of(flat(40, 40, {0.3f, 0.3f, 0.3f}), 1.0);
    // One red site (even x and y) at the white level, one blue site (odd x and y) elsewhere.
    f.cfa[static_cast<size_t>(20) * 40 + 20] = static_cast<uint16_t>(f.white_level);
    f.cfa[static_cast<size_t>(7) * 40 + 31] = static_cast<uint16_t>(f.white_level);
    const std::string path = write(dir, "clip.dng", f);
    RawReadParams p;
    p.clip_radius = 3;
    auto raw = read_raw(path, p);
    ASSERT_TRUE(raw.ok()) << raw.error();
    EXPECT_EQ(raw->info.clipped_sites, 2u);
    auto mask = [&](int x, int y, int c) {
        return raw->clipped[(static_cast<size_t>(y) * 40 + x) * 3 + static_cast<size_t>(c)];
    };
    int red = 0;
    int green = 0;
    int blue = 0;
    for (int y = 0; y < 40; ++y) {
        for (int x = 0; x < 40; ++x) {
            const bool near_red = std::abs(x - 20) <= 3 && std::abs(y - 20) <= 3;
            const bool near_blue = std::abs(x - 31) <= 3 && std::abs(y - 7) <= 3;
            EXPECT_EQ(mask(x, y, 0), near_red ? 1 : 0) << x << "," << y;
            EXPECT_EQ(mask(x, y, 2), near_blue ? 1 : 0) << x << "," << y;
            red += mask(x, y, 0);
            green += mask(x, y, 1);
            blue += mask(x, y, 2);
        }
    }
    EXPECT_EQ(red, 49);
    EXPECT_EQ(blue, 49);
    EXPECT_EQ(green, 0);  // no green site clipped: green keeps full weight
}

TEST(RawRead, WhiteStaysWhiteThroughAsShotBalanceAndRgbCam) {
    // A surface of the camera's white (camera RGB proportional to AsShotNeutral) comes out
    // neutral in Rec.709 with the as-shot balance: rgb_cam's rows sum to 1.
    test::TempDir dir;
    const std::array<double, 3> neutral = {0.5, 1.0, 0.6};
    test::DngFrame f = frame_of(flat(32, 32, {0.25f, 0.5f, 0.3f}), 1.0);
    f.as_shot_neutral = neutral;
    const std::string path = write(dir, "white.dng", f);
    auto img = read_raw_rec709(path);
    ASSERT_TRUE(img.ok()) << img.error();
    const float* px = img->pixel(16, 16);
    EXPECT_NEAR(px[0], 0.5, 2e-4);
    EXPECT_NEAR(px[1], 0.5, 2e-4);
    EXPECT_NEAR(px[2], 0.5, 2e-4);
    // Without balance the same pixel is coloured: the matrix alone does not neutralise it.
    auto none = read_raw_rec709(path, *parse_white_balance("none"));
    ASSERT_TRUE(none.ok());
    EXPECT_GT(std::abs(none->pixel(16, 16)[0] - none->pixel(16, 16)[1]), 0.05);
    auto info = read_raw_info(path);
    ASSERT_TRUE(info.ok());
    for (int i = 0; i < 3; ++i) {
        const double row =
            info->rgb_cam[3 * i] + info->rgb_cam[3 * i + 1] + info->rgb_cam[3 * i + 2];
        EXPECT_NEAR(row, 1.0, 1e-4) << "rgb_cam row " << i;
    }
}

TEST(RawRead, WhiteBalanceNames) {
    EXPECT_EQ(parse_white_balance("as-shot")->mode, WhiteBalanceMode::kAsShot);
    EXPECT_EQ(parse_white_balance("daylight")->mode, WhiteBalanceMode::kDaylight);
    EXPECT_EQ(parse_white_balance("none")->mode, WhiteBalanceMode::kNone);
    auto custom = parse_white_balance("2,2,3");
    ASSERT_TRUE(custom.ok());
    EXPECT_EQ(custom->multipliers, (std::array<double, 3>{1.0, 1.0, 1.5}));
    for (const char* bad : {"auto", "1,2", "1,0,2", "1,x,2", "1,2,3,4", ""}) {
        auto r = parse_white_balance(bad);
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
        EXPECT_NE(r.error().message.find("as-shot, daylight, none"), std::string::npos);
    }
    RawInfo no_wb;
    auto r = white_balance_multipliers(no_wb, {});
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("no as-shot white balance"), std::string::npos);
    EXPECT_TRUE(parse_demosaic("ahd").ok());
    EXPECT_FALSE(parse_demosaic("bilinear").ok());
}

TEST(RawRead, BadFilesGiveErrorsNamingTheFile) {
    test::TempDir dir;
    const std::string text = dir.file("notes.dng");
    std::ofstream(text) << "this is not a raw file\n";
    test::expect_error(read_raw(text), ErrorCode::kUnsupported, text, "not a raw file");
    test::expect_error(read_raw_info(text), ErrorCode::kUnsupported, text);
    const std::string missing = dir.file("missing.nef");
    test::expect_error(read_raw(missing), ErrorCode::kIoError, missing, "no such file");

    // A DNG cut in the middle of its image data, and one cut inside its header.
    const std::string whole =
        write(dir, "whole.dng", frame_of(flat(64, 64, {0.2f, 0.2f, 0.2f}), 1));
    const auto size = std::filesystem::file_size(whole);
    for (const uintmax_t keep : {size / 2, uintmax_t{100}}) {
        const std::string cut = dir.file("cut" + std::to_string(keep) + ".dng");
        std::filesystem::copy_file(whole, cut);
        std::filesystem::resize_file(cut, keep);
        auto r = read_raw(cut);
        ASSERT_FALSE(r.ok()) << "a truncated DNG (" << keep << " bytes) was read";
        EXPECT_NE(r.error().message.find(cut), std::string::npos) << r.error();
        EXPECT_TRUE(r.error().code == ErrorCode::kCorruptData ||
                    r.error().code == ErrorCode::kUnsupported)
            << r.error();
    }
    RawReadParams bad;
    bad.clip_fraction = 0;
    EXPECT_EQ(read_raw(whole, bad).error().code, ErrorCode::kInvalidArgument);
}

TEST(RawRead, DamagedDngsGiveResultsNotCrashes) {
    // LibRaw is a parser of untrusted files: no libFuzzer target of ours (it is a library's
    // parser), but read_raw must return on damage, never crash or hang. 48 copies of a DNG
    // with 1-8 bytes overwritten (half of them in the header and IFDs, where the damage
    // changes sizes, offsets and tag types), and 16 cut at random lengths: each read returns
    // either an image of the stated size or an error naming the file.
    test::TempDir dir;
    const std::string whole =
        write(dir, "whole.dng", frame_of(flat(48, 32, {0.2f, 0.3f, 0.4f}), 1));
    std::string bytes;
    {
        std::ifstream in(whole, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    ASSERT_GT(bytes.size(), 1000u);
    Rng rng(17);
    int ok = 0;
    for (int i = 0; i < 64; ++i) {
        std::string b = bytes;
        if (i < 48) {
            const int n = 1 + static_cast<int>(rng.uniform_u32(8));
            for (int j = 0; j < n; ++j) {
                const uint32_t span = i % 2 == 0 ? static_cast<uint32_t>(b.size())
                                                 : std::min<uint32_t>(512, b.size());
                // Odd cases hit the header or the IFDs (libtiff writes them after the data, so
                // the last 512 bytes too).
                const size_t at = i % 2 == 0 || j % 2 == 0 ? rng.uniform_u32(span)
                                                           : b.size() - 1 - rng.uniform_u32(512);
                b[at] = static_cast<char>(rng.uniform_u32(256));
            }
        } else {
            b.resize(rng.uniform_u32(static_cast<uint32_t>(b.size())));
        }
        const std::string path = dir.file("damaged" + std::to_string(i) + ".dng");
        std::ofstream(path, std::ios::binary) << b;
        auto r = read_raw(path);
        if (r.ok()) {
            ++ok;
            EXPECT_EQ(r->camera.data.size(),
                      static_cast<size_t>(r->camera.width) * r->camera.height * 3);
            EXPECT_EQ(r->clipped.size(), r->camera.data.size());
        } else {
            EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error();
        }
        std::filesystem::remove(path);
    }
    std::printf("damaged DNGs: %d of 64 still decoded\n", ok);
}

TEST(RawRead, ExtensionsAreRecognised) {
    for (const char* p : {"a.dng", "b.CR2", "c.cr3", "d.NEF", "e.arw", "f.RAF", "g.orf"}) {
        EXPECT_TRUE(is_raw_extension(p)) << p;
    }
    for (const char* p : {"a.jpg", "b.tif", "c.hdr", "dng", "d.dng.txt"}) {
        EXPECT_FALSE(is_raw_extension(p)) << p;
    }
}

}  // namespace
}  // namespace hdr::io
