// SPDX-License-Identifier: MIT
#pragma once

// Private to libhdr/src/io: the one table of file signatures. io::format_from_content (the
// dispatcher's check that an extension does not lie) and the RGBE reader (which names what a
// file that is not a Radiance picture is) both use it. Header-only so that the RGBE fuzz
// target, built from the RGBE sources alone, gets it too.

#include <cctype>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "hdr/io/image_io.h"

namespace hdr::io::detail {

/// The format whose signature starts `head` (the first bytes of a file; 8 are enough), or
/// nullopt. Signatures: PNG 89 'PNG' 0d 0a 1a 0a, JPEG ff d8 ff, TIFF "II*\0" or "MM\0*",
/// OpenEXR 76 2f 31 01, PFM "PF" or "Pf" followed by whitespace, Radiance "#?".
inline std::optional<FileFormat> sniff_format(std::string_view head) {
    auto starts = [&](std::string_view magic) { return head.substr(0, magic.size()) == magic; };
    // Lengths spelled out: a literal holding a NUL would otherwise be cut there.
    if (starts(std::string_view("\x89PNG\r\n\x1a\n", 8))) {
        return FileFormat::kPng;
    }
    if (starts(std::string_view("\xff\xd8\xff", 3))) {
        return FileFormat::kJpeg;
    }
    if (starts(std::string_view("II*\0", 4)) || starts(std::string_view("MM\0*", 4))) {
        return FileFormat::kTiff;
    }
    if (starts(std::string_view("\x76\x2f\x31\x01", 4))) {
        return FileFormat::kExr;
    }
    if ((starts("PF") || starts("Pf")) && head.size() > 2 &&
        std::isspace(static_cast<unsigned char>(head[2]))) {
        return FileFormat::kPfm;
    }
    if (starts("#?")) {
        return FileFormat::kRgbe;
    }
    return std::nullopt;
}

/// "a JPEG file", "an OpenEXR file", ...: for "x.jpg: not a JPEG file: ..." messages.
inline std::string a_file_of_format(FileFormat f) {
    const std::string name = to_string(f);
    return (f == FileFormat::kExr ? "an " : "a ") + name + " file";
}

/// What the first bytes of a file say it is, for "not a JPEG file: ..." messages: "content
/// looks like PNG", "a text file (starts 'hello wor')" or "unknown binary content (first byte
/// 0x00)"; "an empty file" for no bytes.
inline std::string describe_content(std::string_view head) {
    if (head.empty()) {
        return "an empty file";
    }
    if (const std::optional<FileFormat> f = sniff_format(head)) {
        return std::string("content looks like ") + to_string(*f);
    }
    std::string text;
    bool printable = true;
    for (const char ch : head.substr(0, 16)) {
        const auto u = static_cast<unsigned char>(ch);
        if (ch == '\n' || ch == '\r' || ch == '\t') {
            text += ' ';
        } else if (u >= 0x20 && u < 0x7f) {
            text += ch;
        } else if (u < 0x80) {
            printable = false;  // control bytes; UTF-8 lead/continuation bytes count as text
            break;
        } else {
            text += '?';
        }
    }
    if (printable) {
        return "a text file (starts '" + text + "')";
    }
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned char>(head[0]));
    return std::string("unknown binary content (first byte ") + hex + ")";
}

}  // namespace hdr::io::detail
