// SPDX-License-Identifier: MIT
// Stack files (IMAGE SECONDS per line), batch manifests and shards.

#include "hdr/io/stack_file.h"

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace hdr::io {
namespace {

TEST(StackFile, ParsesTimesCommentsQuotesAndRelativePaths) {
    const char* text =
        "# a bracket\n"
        "a.jpg 1/250\n"
        "\n"
        "  sub/b.jpg   0.5   # trailing comment\r\n"
        "\"with space.jpg\" 2\n"
        "/abs/c.png 4\n";
    auto r = parse_stack(text, "dir/s.txt", "dir");
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_EQ(r->size(), 4u);
    EXPECT_EQ((*r)[0].image, "dir/a.jpg");
    EXPECT_DOUBLE_EQ((*r)[0].seconds, 0.004);
    EXPECT_EQ((*r)[0].line, 2);
    EXPECT_EQ((*r)[1].image, "dir/sub/b.jpg");
    EXPECT_EQ((*r)[1].line, 4);
    EXPECT_EQ((*r)[2].image, "dir/with space.jpg");
    EXPECT_EQ((*r)[3].image, "/abs/c.png");
}

TEST(StackFile, ErrorsNameFileAndLine) {
    struct Case {
        const char* text;
        const char* want;
    };

    for (const Case& c :
         {Case{"a.jpg 1\nb.jpg\n",
               "s.txt:2: expected 'IMAGE SECONDS [F_NUMBER [ISO]]', got 1 field"},
          Case{"a.jpg 1\nb.jpg 1/0\n", "s.txt:2: bad exposure time '1/0'"},
          Case{"a.jpg 1 2.8 50 7 8\n", "s.txt:1: expected"},
          Case{"a.jpg 1 2.8\nb.jpg 2\n", "s.txt:2: 2 fields, but the first"},
          Case{"a.jpg 1 f/2.8\n", "s.txt:1: bad F_NUMBER 'f/2.8'"},
          Case{"a.jpg 1 2.8 0\n", "s.txt:1: bad ISO '0'"},
          Case{"a.jpg 1 2.8 50\nb.jpg 2 2.8 unknown\n", "s.txt:2: no ISO, but line 1 has one"},
          Case{"a.jpg 250 2.8 50 0\nb.jpg 0 2.8 50 0\n", "s.txt:2: bad inverse exposure time '0'"},
          Case{"a.jpg 250 2.8 50 1\n", "s.txt:1: neutral-density field '1'"},
          Case{"\"a.jpg 1\n", "s.txt:1: unterminated quote"},
          Case{"# nothing\n", "s.txt: no images"}}) {
        auto r = parse_stack(c.text, "s.txt", "");
        ASSERT_FALSE(r.ok()) << c.text;
        EXPECT_EQ(r.error().code, ErrorCode::kCorruptData);
        EXPECT_EQ(r.error().message.rfind(c.want, 0), 0u) << r.error().message;
    }
    auto missing = read_stack_file("/nonexistent/stack.txt");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::kIoError);
    EXPECT_NE(missing.error().message.find("/nonexistent/stack.txt"), std::string::npos);
}

TEST(StackFile, ReadsFromDiskRelativeToTheFile) {
    test::TempDir dir;
    std::ofstream(dir.file("s.txt")) << "x.png 1/8\ny.png 1/2\n";
    std::ofstream(dir.file("x.png")) << "";
    std::ofstream(dir.file("y.png")) << "";
    auto r = read_stack_file(dir.file("s.txt"));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ((*r)[1].image, dir.file("y.png"));
    EXPECT_DOUBLE_EQ((*r)[1].seconds, 0.5);
}

TEST(StackFile, AMissingImageIsNamedWithTheStackFileAndLine) {
    test::TempDir dir;
    std::ofstream(dir.file("s.txt")) << "# two frames\nx.png 1/8\nsub/gone.png 1/2\n";
    std::ofstream(dir.file("x.png")) << "";
    auto r = read_stack_file(dir.file("s.txt"));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kIoError);
    EXPECT_EQ(r.error().message,
              dir.file("s.txt") + ":3: gone.png: no such file (looked for " +
                  dir.file("sub/gone.png") + ")");
}

TEST(StackFile, ApertureAndIsoColumnsAsInTheSharedStacks) {
    // The Canon S45's times.txt: FILE SECONDS F_NUMBER ISO, a '#' header line.
    auto canon = read_stack_file(test::shared_data("stacks/canon_s45/times.txt"));
    ASSERT_TRUE(canon.ok()) << canon.error();
    ASSERT_EQ(canon->size(), 13u);
    EXPECT_DOUBLE_EQ((*canon)[0].seconds, 13.0);
    EXPECT_DOUBLE_EQ(*(*canon)[0].f_number, 2.8);
    EXPECT_DOUBLE_EQ(*(*canon)[12].iso, 50.0);
    // The Nikon D90's: ISO changes, so the exposure value is t·ISO/N², relative to frame 1,
    // and two frames share one.
    auto nikon = read_stack_file(test::shared_data("stacks/nikon_d90_night/times.txt"));
    ASSERT_TRUE(nikon.ok()) << nikon.error();
    std::vector<std::string> paths;
    for (const StackEntry& e : *nikon) {
        paths.push_back(e.image);
    }
    auto e = relative_exposures(paths, stack_exposure_infos(*nikon));
    ASSERT_TRUE(e.ok()) << e.error();
    const double want[] = {4.0, 4.0, 2.56, 1.28, 0.64};
    for (size_t k = 0; k < 5; ++k) {
        EXPECT_NEAR((*e)[k], want[k], 1e-12) << paths[k];
    }
    // St. Louis: ISO "unknown" on every line is "not recorded", held constant.
    auto arch = read_stack_file(test::shared_data("stacks/stlouis_arch/times.txt"));
    ASSERT_TRUE(arch.ok()) << arch.error();
    EXPECT_FALSE((*arch)[0].iso.has_value());
    EXPECT_DOUBLE_EQ(*(*arch)[3].f_number, 2.7);
}

TEST(StackFile, PfstoolsHdrgenFilesGiveInverseTimes) {
    // jpeg2hdrgen's lines: FILE 1/SECONDS F_NUMBER ISO ND (pfsinhdrgen's input); five fields
    // on every line, or a .hdrgen name.
    const char* text =
        "img08.jpg 4 2.8 50 0\n"
        "img09.jpg 60 2.8 50 0\n"
        "img12.jpg 400 2.8 100 0\n";
    auto r = parse_stack(text, "sample.hdrgen", "");
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_EQ(r->size(), 3u);
    EXPECT_DOUBLE_EQ((*r)[0].seconds, 0.25);
    EXPECT_DOUBLE_EQ((*r)[2].seconds, 0.0025);
    EXPECT_DOUBLE_EQ(*(*r)[2].iso, 100.0);
    auto same = parse_stack(text, "list.txt", "");  // recognised by its five fields
    ASSERT_TRUE(same.ok()) << same.error();
    EXPECT_DOUBLE_EQ((*same)[1].seconds, 1.0 / 60);
    std::vector<std::string> paths = {"a", "b", "c"};
    auto e = relative_exposures(paths, stack_exposure_infos(*r));
    ASSERT_TRUE(e.ok()) << e.error();
    EXPECT_NEAR((*e)[2], 0.0025 * 2.0, 1e-15);  // ISO 100 against frame 1's 50
    auto wrong = parse_stack("a.jpg 4 2.8 50\n", "x.hdrgen", "");
    ASSERT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.error().message.rfind("x.hdrgen:1: expected 'IMAGE INVERSE_SECONDS", 0), 0u)
        << wrong.error().message;
}

TEST(Manifest, StacksOrImagesPerLine) {
    const char* text =
        "# batch\n"
        "out/1.exr stacks/1.txt\n"
        "out/2.hdr raw/a.jpg raw/b.jpg\n"
        "out/3.exr stacks/3.hdrgen\n";
    auto r = parse_manifest(text, "m.txt", "base");
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_EQ(r->size(), 3u);
    EXPECT_EQ((*r)[2].stack, "base/stacks/3.hdrgen");
    EXPECT_EQ((*r)[0].output, "base/out/1.exr");
    EXPECT_EQ((*r)[0].stack, "base/stacks/1.txt");
    EXPECT_TRUE((*r)[0].images.empty());
    EXPECT_EQ((*r)[1].images, (std::vector<std::string>{"base/raw/a.jpg", "base/raw/b.jpg"}));
    EXPECT_EQ((*r)[1].line, 3);
    for (const char* bad : {"out.exr\n", "o.exr a.txt b.jpg\n", "o.exr a.jpg\no.exr b.jpg\n", ""}) {
        auto e = parse_manifest(bad, "m.txt", "");
        ASSERT_FALSE(e.ok()) << bad;
        EXPECT_EQ(e.error().message.rfind("m.txt", 0), 0u);
    }
}

TEST(Manifest, ParsesShards) {
    auto s = parse_shard("3/16");
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_EQ(s->index, 3);
    EXPECT_EQ(s->count, 16);
    for (const char* bad : {"", "3", "16/16", "-1/4", "1/0", "1/2x", "a/b", "1 /2", "1/2/3"}) {
        auto e = parse_shard(bad);
        ASSERT_FALSE(e.ok()) << bad;
        EXPECT_NE(e.error().message.find(std::string("'") + bad + "'"), std::string::npos);
    }
}

TEST(Manifest, ShardsPartitionTheEntries) {
    std::vector<ManifestEntry> all(10);
    for (int i = 0; i < 10; ++i) {
        all[static_cast<size_t>(i)].output = std::to_string(i);
    }
    std::vector<std::string> seen;
    for (int s = 0; s < 3; ++s) {
        for (const ManifestEntry& e : shard(all, s, 3)) {
            seen.push_back(e.output);
        }
    }
    std::sort(seen.begin(), seen.end());
    ASSERT_EQ(seen.size(), 10u);
    EXPECT_EQ(std::unique(seen.begin(), seen.end()), seen.end());
    EXPECT_EQ(shard(all, 1, 3).size(), 3u);  // 1, 4, 7
    EXPECT_EQ(shard(all, 1, 3)[2].output, "7");
}

}  // namespace
}  // namespace hdr::io
