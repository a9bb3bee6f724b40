// SPDX-License-Identifier: MIT
// Exposure metadata (exiv2) and relative exposure values.

#include "hdr/io/exif.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace hdr::io {
namespace {

std::string stack(const std::string& rel) {
    return test::shared_data("stacks/" + rel);
}

TEST(ExposureInfo, CanonCompactKeepsIsoInTheMakerNote) {
    // Canon S45: no Exif.Photo.ISOSpeedRatings; ISO 50 only in Exif.CanonSi.ISOSpeed (raw 128).
    auto info = read_exposure_info(stack("canon_s45/img01.jpg"));
    ASSERT_TRUE(info.ok()) << info.error();
    EXPECT_DOUBLE_EQ(*info->exposure_time, 13.0);
    EXPECT_DOUBLE_EQ(*info->f_number, 2.8);
    ASSERT_TRUE(info->iso.has_value());
    EXPECT_DOUBLE_EQ(*info->iso, 50.0);
    EXPECT_EQ(info->iso_tag, "Exif.CanonSi.ISOSpeed");
    auto last = read_exposure_info(stack("canon_s45/img13.jpg"));
    ASSERT_TRUE(last.ok());
    EXPECT_DOUBLE_EQ(*last->exposure_time, 0.001);
}

TEST(ExposureInfo, CanonS45RelativeExposuresAreTheShutterTimes) {
    // Constant f/2.8 and ISO 50: e_k = t_k (times.txt of the stack, read from EXIF).
    const std::vector<double> times = {
        13, 10, 4, 3.2, 1, 0.8, 0.3, 0.25, 1.0 / 60, 0.0125, 0.003125, 0.0025, 0.001};
    std::vector<std::string> paths;
    std::vector<ExposureInfo> infos;
    for (int i = 1; i <= 13; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "canon_s45/img%02d.jpg", i);
        paths.push_back(stack(name));
        auto info = read_exposure_info(paths.back());
        ASSERT_TRUE(info.ok()) << info.error();
        infos.push_back(*info);
    }
    std::vector<std::string> notes;
    auto e = relative_exposures(paths, infos, &notes);
    ASSERT_TRUE(e.ok()) << e.error();
    for (size_t k = 0; k < times.size(); ++k) {
        EXPECT_NEAR((*e)[k], times[k], 1e-9 * times[k]) << paths[k];
    }
    EXPECT_TRUE(notes.empty());
}

TEST(ExposureInfo, NikonIsoChangesEnterTheExposureValueAndEqualExposuresAreData) {
    // Nikon D90: 4 s @ ISO 2500 and 2 s @ ISO 5000 are the same exposure (stack README). Two
    // frames sharing an exposure average noise: accepted (issue #20/#17; it was an error).
    std::vector<std::string> paths;
    std::vector<ExposureInfo> infos;
    for (const char* n : {"0011.JPG", "0012.JPG", "0013.JPG", "0014.JPG", "0015.JPG"}) {
        paths.push_back(stack(std::string("nikon_d90_night/") + n));
        auto info = read_exposure_info(paths.back());
        ASSERT_TRUE(info.ok()) << info.error();
        infos.push_back(*info);
    }
    EXPECT_DOUBLE_EQ(*infos[0].iso, 2500);
    EXPECT_DOUBLE_EQ(*infos[4].iso, 6400);
    EXPECT_DOUBLE_EQ(*infos[0].f_number, 16);
    auto e = relative_exposures(paths, infos);
    ASSERT_TRUE(e.ok()) << e.error();
    // 4 s · 2500/2500 = 4; 2 s · 5000/2500 = 4; 1 s · 6400/2500 = 2.56; 1.28; 0.64.
    const double want[] = {4.0, 4.0, 2.56, 1.28, 0.64};
    for (size_t k = 0; k < 5; ++k) {
        EXPECT_NEAR((*e)[k], want[k], 1e-12) << paths[k];
    }
}

TEST(ExposureValues, OnlyAStackWhoseExposuresAreAllEqualIsAnError) {
    const std::vector<std::string> paths = {"a.jpg", "b.jpg", "c.jpg"};
    EXPECT_TRUE(check_exposure_values(paths, std::vector<double>{1, 1, 2}).ok());
    EXPECT_TRUE(check_exposure_values(paths, std::vector<double>{0.5, 2, 0.5}).ok());
    auto all = check_exposure_values(paths, std::vector<double>{0.25, 0.25, 0.25});
    ASSERT_FALSE(all.ok());
    EXPECT_EQ(all.error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(all.error().message.rfind("a.jpg: all 3 frames have the same exposure value", 0), 0u)
        << all.error().message;
    // Within 0.1% counts as equal (1/250 s written as 0.004 and as 1/250.2 by another tool).
    EXPECT_FALSE(check_exposure_values(paths, std::vector<double>{0.004, 0.004, 1 / 250.2}).ok());
    auto bad = check_exposure_values(paths, std::vector<double>{1, -1, 2});
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().message.rfind("b.jpg: exposure value must be positive", 0), 0u);
    // A single frame is not this function's business (the merge asks for two).
    EXPECT_TRUE(
        check_exposure_values(std::vector<std::string>{"a.jpg"}, std::vector<double>{1}).ok());
}

TEST(ExposureInfo, BrokenMakerNoteIsSkippedAndMissingIsoIsNoted) {
    // St. Louis Arch: a malformed Canon maker note (exiv2: "Directory Canon with 5632 entries
    // considered invalid") and no ISO anywhere.
    std::vector<std::string> paths = {stack("stlouis_arch/StLouisArchMultExpEV-4.72.jpeg"),
                                      stack("stlouis_arch/StLouisArchMultExpEV+4.09.jpeg")};
    std::vector<ExposureInfo> infos;
    for (const std::string& p : paths) {
        auto info = read_exposure_info(p);
        ASSERT_TRUE(info.ok()) << info.error();
        EXPECT_FALSE(info->iso.has_value());
        infos.push_back(*info);
    }
    std::vector<std::string> notes;
    auto e = relative_exposures(paths, infos, &notes);
    ASSERT_TRUE(e.ok()) << e.error();
    EXPECT_NEAR((*e)[0], 1.0 / 30, 1e-12);
    EXPECT_NEAR((*e)[1], 15.0, 1e-12);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("ISO"), std::string::npos);
}

TEST(ExposureInfoBadInput, NoExifIsAnErrorNamingTheFile) {
    const std::string png = stack("memorial/memorial0061.png");
    auto info = read_exposure_info(png);
    ASSERT_TRUE(info.ok()) << info.error();
    EXPECT_FALSE(info->exposure_time.has_value());
    std::vector<std::string> paths = {png};
    std::vector<ExposureInfo> infos = {*info};
    auto e = relative_exposures(paths, infos);
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().message.rfind(png + ": no exposure time", 0), 0u) << e.error().message;
}

TEST(ExposureInfoBadInput, UnreadableFiles) {
    test::TempDir dir;
    auto missing = read_exposure_info(dir.file("nope.jpg"));
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::kIoError);
    EXPECT_NE(missing.error().message.find("nope.jpg"), std::string::npos);
    // A text file named .jpg says so (exiv2 alone said "Failed to read input data").
    std::ofstream(dir.file("junk.jpg")) << "this is not a jpeg";
    auto junk = read_exposure_info(dir.file("junk.jpg"));
    ASSERT_FALSE(junk.ok());
    EXPECT_EQ(junk.error().code, ErrorCode::kCorruptData);
    EXPECT_EQ(junk.error().message,
              dir.file("junk.jpg") + ": not a JPEG file: a text file (starts 'this is not a jp')");
    // A PNG named .jpg: named by its content.
    std::ifstream png(stack("memorial/memorial0061.png"), std::ios::binary);
    std::ofstream(dir.file("png.jpg"), std::ios::binary) << png.rdbuf();
    auto renamed = read_exposure_info(dir.file("png.jpg"));
    ASSERT_FALSE(renamed.ok());
    EXPECT_NE(renamed.error().message.find("png.jpg: not a JPEG file: content looks like PNG"),
              std::string::npos)
        << renamed.error().message;
}

TEST(ExposureInfoBadInput, PartialOrContradictoryMetadata) {
    std::vector<std::string> paths = {"a.jpg", "b.jpg"};
    ExposureInfo a;
    a.exposure_time = 0.5;
    a.iso = 100;
    ExposureInfo b;
    b.exposure_time = 0.25;
    std::vector<ExposureInfo> infos = {a, b};
    auto e = relative_exposures(paths, infos);
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().message.rfind("b.jpg: no ISO", 0), 0u) << e.error().message;
    // ShutterSpeedValue 5 (1/32 s) against ExposureTime 1/4 s: 3 stops apart.
    b.iso = 100;
    b.shutter_speed_apex = 5.0;
    infos = {a, b};
    e = relative_exposures(paths, infos);
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().message.rfind("b.jpg: contradictory", 0), 0u) << e.error().message;
    b.shutter_speed_apex = 2.0;  // 1/4 s: consistent
    infos = {a, b};
    EXPECT_TRUE(relative_exposures(paths, infos).ok());
}

TEST(Seconds, DecimalsAndFractions) {
    EXPECT_DOUBLE_EQ(*parse_seconds("0.004"), 0.004);
    EXPECT_DOUBLE_EQ(*parse_seconds("1/250"), 0.004);
    EXPECT_DOUBLE_EQ(*parse_seconds("2.5"), 2.5);
    EXPECT_DOUBLE_EQ(*parse_seconds("30"), 30.0);
    for (const char* bad :
         {"", "0", "-1", "1/0", "abc", "1/", "/4", "1/2/3", "inf", "nan", "2 s"}) {
        EXPECT_FALSE(parse_seconds(bad).ok()) << bad;
    }
}

}  // namespace
}  // namespace hdr::io
