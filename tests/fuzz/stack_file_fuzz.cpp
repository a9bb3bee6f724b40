// SPDX-License-Identifier: MIT
// libFuzzer target: parse arbitrary text as a stack file (hdr::io::parse_stack, what
// `hdr-merge --stack FILE` reads). When it parses, every entry must be usable (an exposure
// time that is finite and > 0, a 1-based line number that increases) and the entries written
// back as text (each image quoted, each time as an exact decimal) must parse to the same
// entries: same images, same times bit for bit.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hdr/io/stack_file.h"

#include "fuzz_support.h"
#include "text_format.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto entries = hdr::io::parse_stack(text, "fuzz.txt", "");
    if (!entries.ok()) {
        if (entries.error().message.rfind("fuzz.txt", 0) != 0) {
            hdr::fuzz::fail("parse_stack error does not name the file: " + entries.error().message);
        }
        return 0;
    }
    std::string again;
    int last_line = 0;
    for (const hdr::io::StackEntry& e : *entries) {
        if (!(std::isfinite(e.seconds) && e.seconds > 0.0) || e.line <= last_line) {
            hdr::fuzz::fail("parse_stack returned an entry with a bad time or line number");
        }
        last_line = e.line;
        std::string field;
        if (!hdr::fuzz::quote_field(e.image, &field)) {
            hdr::fuzz::fail("parse_stack returned an image name no line can hold: " + e.image);
        }
        again += field + " " + hdr::fuzz::exact_decimal(e.seconds) + "\n";
    }
    auto reparsed = hdr::io::parse_stack(again, "fuzz-again.txt", "");
    if (!reparsed.ok()) {
        hdr::fuzz::fail("the stack written back does not parse: " + reparsed.error().message);
    }
    if (reparsed->size() != entries->size()) {
        hdr::fuzz::fail("the stack written back has a different number of entries");
    }
    for (size_t i = 0; i < entries->size(); ++i) {
        const hdr::io::StackEntry& a = (*entries)[i];
        const hdr::io::StackEntry& b = (*reparsed)[i];
        if (a.image != b.image || a.seconds != b.seconds || b.line != static_cast<int>(i) + 1) {
            hdr::fuzz::fail("stack entry " + std::to_string(i) + " changed in the round trip");
        }
    }
    return 0;
}
