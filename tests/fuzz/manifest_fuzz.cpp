// SPDX-License-Identifier: MIT
// libFuzzer target: parse arbitrary text as a batch manifest (hdr::io::parse_manifest, what
// `hdr-merge --manifest FILE` reads). When it parses: each entry has exactly one of a stack
// file or images, outputs are unique, and the entries written back as text parse to the same
// entries; every shard split (1..5 shards) covers each entry exactly once, in order.

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <string_view>

#include "hdr/io/stack_file.h"

#include "fuzz_support.h"
#include "text_format.h"

namespace {

bool same(const hdr::io::ManifestEntry& a, const hdr::io::ManifestEntry& b) {
    return a.output == b.output && a.stack == b.stack && a.images == b.images;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto entries = hdr::io::parse_manifest(text, "fuzz.manifest", "");
    if (!entries.ok()) {
        if (entries.error().message.rfind("fuzz.manifest", 0) != 0) {
            hdr::fuzz::fail("parse_manifest error does not name the file: " +
                            entries.error().message);
        }
        return 0;
    }
    std::set<std::string> outputs;
    std::string again;
    for (const hdr::io::ManifestEntry& e : *entries) {
        if (e.stack.empty() == e.images.empty()) {
            hdr::fuzz::fail("a manifest entry has both (or neither) a stack file and images");
        }
        if (!outputs.insert(e.output).second) {
            hdr::fuzz::fail("parse_manifest returned the output '" + e.output + "' twice");
        }
        std::string field;
        bool ok = hdr::fuzz::quote_field(e.output, &field);
        again += field;
        for (const std::string& input : e.stack.empty() ? e.images : std::vector{e.stack}) {
            ok = ok && hdr::fuzz::quote_field(input, &field);
            again += " " + field;
        }
        if (!ok) {
            hdr::fuzz::fail("parse_manifest returned a path no line can hold");
        }
        again += "\n";
    }
    auto reparsed = hdr::io::parse_manifest(again, "fuzz-again.manifest", "");
    if (!reparsed.ok()) {
        hdr::fuzz::fail("the manifest written back does not parse: " + reparsed.error().message);
    }
    if (reparsed->size() != entries->size()) {
        hdr::fuzz::fail("the manifest written back has a different number of entries");
    }
    for (size_t i = 0; i < entries->size(); ++i) {
        if (!same((*entries)[i], (*reparsed)[i])) {
            hdr::fuzz::fail("manifest entry " + std::to_string(i) + " changed in the round trip");
        }
    }
    for (int count = 1; count <= 5; ++count) {
        size_t seen = 0;
        for (int index = 0; index < count; ++index) {
            const auto part = hdr::io::shard(*entries, index, count);
            for (size_t k = 0; k < part.size(); ++k) {
                const size_t i = static_cast<size_t>(index) + k * static_cast<size_t>(count);
                if (i >= entries->size() || !same(part[k], (*entries)[i])) {
                    hdr::fuzz::fail("shard " + std::to_string(index) + "/" + std::to_string(count) +
                                    " is not every count-th entry");
                }
            }
            seen += part.size();
        }
        if (seen != entries->size()) {
            hdr::fuzz::fail("the shards of " + std::to_string(count) +
                            " do not cover the manifest");
        }
    }
    return 0;
}
