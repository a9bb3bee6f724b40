// SPDX-License-Identifier: MIT
// Inputs found by the libFuzzer targets of tests/fuzz, each kept as a test that failed before
// its fix (the inputs themselves also seed the fuzzers: tests/fuzz/corpus, tests/data/io).

#include <chrono>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "hdr/core/metadata.h"
#include "hdr/io/exr.h"
#include "hdr/io/rgbe.h"

#include "support/test_support.h"

namespace hdr::io {
namespace {

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::span<const uint8_t> bytes_of(const std::string& s) {
    return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// rgbe_fuzz: a header line ending in several CRs was kept with all but one of them, and then
// encode_rgbe refused to write it back ("header line holds a line break"), so a file we read
// could not be converted. Now trailing CRs are line-end noise (stripped), CRs inside a line are
// kept, and the picture round-trips.
TEST(FuzzRegression, RgbeHeaderLinesWithCarriageReturnsRoundTrip) {
    std::string file =
        "#?RADIANCE\nFO\r\rRMAT=x\r\r\r\n# made\ron Windows\r\nFORMAT=32-bit_rle_rgbe\n\n";
    file += "-Y 1 +X 2\n";
    file += std::string("\x80\x40\x20\x81\x90\x20\x30\x82", 8);
    auto im = decode_rgbe(bytes_of(file), "cr.hdr");
    ASSERT_TRUE(im.ok()) << im.error();
    const std::vector<std::string> lines = {"FO\r\rRMAT=x", "# made\ron Windows"};
    EXPECT_EQ(im->metadata().find_all(kMetaHeaderLine), lines);
    auto encoded = encode_rgbe(*im);
    ASSERT_TRUE(encoded.ok()) << encoded.error();
    auto again = decode_rgbe(bytes_of(*encoded), "cr-again.hdr");
    ASSERT_TRUE(again.ok()) << again.error();
    EXPECT_EQ(again->metadata().find_all(kMetaHeaderLine), lines);
    EXPECT_EQ(test::max_abs_diff(*im, *again), 0.0);
    // A line that would still break the header is refused: an LF, or a CR at its end.
    for (const char* bad : {"two\nlines", "ends in CR\r"}) {
        Image copy = *im;
        copy.metadata().add(kMetaHeaderLine, bad);
        EXPECT_EQ(encode_rgbe(copy).error().code, ErrorCode::kInvalidData) << bad;
    }
}

// exr_fuzz: OpenEXR 3.1 allocates a header attribute's value from its declared size; this
// 659-byte file (a mutated tiled seed) misleads its header walk into an attribute of 1.75 GB (a
// 26 s allocation under ASan, a fuzzer timeout). read_exr now walks the header first and
// rejects sizes that do not fit the file or disagree with the value (here the channel list's).
TEST(FuzzRegression, ExrAttributeSizesAreCheckedBeforeOpenExrAllocates) {
    const std::string path = test::test_data("io/corrupt/exr_attribute_size_bomb.exr");
    const auto t0 = std::chrono::steady_clock::now();
    auto im = read_exr(path);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    test::expect_error(im, ErrorCode::kCorruptData, path, "header attribute 'channels' (chlist)");
    EXPECT_LT(seconds, 5.0);  // generous: the check reads a few hundred bytes

    // A valid file whose string attribute 'owner' is patched to claim 2 GB.
    std::string bytes = read_bytes(test::source_path("tests/fuzz/corpus/exr/attributes_5x3.exr"));
    ASSERT_TRUE(read_exr(test::source_path("tests/fuzz/corpus/exr/attributes_5x3.exr")).ok());
    const size_t at = bytes.find(std::string("owner\0string\0", 13));
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at + 13, 4, std::string("\xff\xff\xff\x7f", 4));
    test::TempDir dir;
    const std::string bomb = dir.file("owner_bomb.exr");
    std::ofstream(bomb, std::ios::binary) << bytes;
    test::expect_error(read_exr(bomb), ErrorCode::kCorruptData, bomb, "claims 2147483647 bytes");
    // And a fixed-size attribute whose declared size disagrees with its type.
    bytes = read_bytes(test::source_path("tests/fuzz/corpus/exr/attributes_5x3.exr"));
    const size_t lo = bytes.find(std::string("lineOrder\0lineOrder\0", 20));
    ASSERT_NE(lo, std::string::npos);
    bytes[lo + 20] = 2;
    const std::string odd = dir.file("line_order_size.exr");
    std::ofstream(odd, std::ios::binary) << bytes;
    test::expect_error(read_exr(odd), ErrorCode::kCorruptData, odd, "the type has 1");
}

}  // namespace
}  // namespace hdr::io
