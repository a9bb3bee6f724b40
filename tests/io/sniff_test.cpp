// SPDX-License-Identifier: MIT
// File signatures (libhdr/src/io/sniff_impl.h): the one table behind io::format_from_content
// and the RGBE reader's "not a Radiance picture: a TIFF file". The reader once kept a copy of
// its own in which "MM\0*" was cut at the NUL and the TIFF, OpenEXR and PFM names could never
// be reached (their first bytes are printable, so the file went on as a text header).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"
#include "hdr/io/rgbe.h"

#include "io/sniff_impl.h"

namespace hdr::io {
namespace {

struct Signature {
    std::string bytes;  // the signature and a few bytes of what would follow it
    FileFormat format;
    const char* rgbe_names_it;  // how the RGBE reader names it, or nullptr for Radiance
};

std::vector<Signature> signatures() {
    using namespace std::string_literals;  // "..."s keeps embedded NULs
    return {
        {"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n"s, FileFormat::kRgbe, nullptr},
        {"\x76\x2f\x31\x01\x02\x00\x00\x00"s, FileFormat::kExr, "an OpenEXR file"},
        {"PF\n4 4\n-1.0\n"s, FileFormat::kPfm, "a PFM file"},
        {"Pf 4 4 -1.0\n"s, FileFormat::kPfm, "a PFM file"},
        {"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR"s, FileFormat::kPng, "a PNG file"},
        {"\xff\xd8\xff\xe0\x00\x10JFIF"s, FileFormat::kJpeg, "a JPEG file"},
        {"II*\0\x08\x00\x00\x00"s, FileFormat::kTiff, "a TIFF file"},
        {"MM\0*\x00\x00\x00\x08"s, FileFormat::kTiff, "a TIFF file"},
    };
}

Result<Image> decode(const std::string& bytes) {
    return decode_rgbe(
        std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()),
        "x.hdr");
}

TEST(Sniff, EachSignatureIsIdentified) {
    for (const Signature& s : signatures()) {
        SCOPED_TRACE(to_string(s.format));
        EXPECT_EQ(detail::sniff_format(s.bytes), s.format);
        EXPECT_EQ(format_from_content(s.bytes), s.format);
    }
}

TEST(Sniff, NearMissesAreNotSignatures) {
    using namespace std::string_literals;
    for (const std::string& s : {"MM"s,  // the cut "MM\0*" matched this
                                 "MMAP=1\n"s,
                                 "II*x"s,
                                 "II"s,
                                 "PFX"s,
                                 "PF"s,
                                 "#"s,
                                 "\x76\x2f\x31"s,
                                 "\x89PNG"s,
                                 "FORMAT=32-bit_rle_rgbe\n"s,
                                 ""s}) {
        EXPECT_EQ(detail::sniff_format(s), std::nullopt) << s;
    }
}

TEST(Sniff, TheRgbeReaderNamesEveryOtherFormat) {
    for (const Signature& s : signatures()) {
        SCOPED_TRACE(to_string(s.format));
        Result<Image> im = decode(s.bytes);
        ASSERT_FALSE(im.ok());
        EXPECT_EQ(im.error().code, ErrorCode::kCorruptData);
        const std::string not_radiance = "x.hdr: not a Radiance picture: ";
        if (s.rgbe_names_it == nullptr) {
            // A Radiance header with no end: read as one, and failing as one.
            EXPECT_EQ(im.error().message.find(not_radiance), std::string::npos) << im.error();
        } else {
            EXPECT_EQ(im.error().message, not_radiance + s.rgbe_names_it);
        }
    }
    // Binary data that is no known format is still named by its first byte.
    Result<Image> im = decode(std::string("\x01\x02\x03\x04", 4));
    ASSERT_FALSE(im.ok());
    EXPECT_EQ(im.error().message, "x.hdr: not a Radiance picture: binary data (first byte 0x01)");
}

}  // namespace
}  // namespace hdr::io
