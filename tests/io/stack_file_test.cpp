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

    for (const Case& c : {Case{"a.jpg 1\nb.jpg\n", "s.txt:2: expected 'IMAGE SECONDS'"},
                          Case{"a.jpg 1\nb.jpg 1/0\n", "s.txt:2: bad exposure time '1/0'"},
                          Case{"a.jpg 1 2.8\n", "s.txt:1: expected"},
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
    auto r = read_stack_file(dir.file("s.txt"));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ((*r)[1].image, dir.file("y.png"));
    EXPECT_DOUBLE_EQ((*r)[1].seconds, 0.5);
}

TEST(Manifest, StacksOrImagesPerLine) {
    const char* text =
        "# batch\n"
        "out/1.exr stacks/1.txt\n"
        "out/2.hdr raw/a.jpg raw/b.jpg\n";
    auto r = parse_manifest(text, "m.txt", "base");
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_EQ(r->size(), 2u);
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
