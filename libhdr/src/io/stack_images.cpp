// SPDX-License-Identifier: MIT
// read_stack_images (hdr/io/stack_file.h), apart from the stack and manifest parsers in
// stack_file.cpp: it alone decodes frames (ldr_read.cpp, OpenCV imgcodecs), and the CLIs'
// shared --manifest/--shard code reaches those parsers from every tool, tone-map included,
// which must not load imgcodecs at start-up (issue #19).
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include "hdr/io/ldr.h"
#include "hdr/io/stack_file.h"

namespace hdr::io {

Result<std::vector<CodeImage>> read_stack_images(std::span<const std::string> paths) {
    const size_t n = paths.size();
    std::vector<std::optional<Result<CodeImage>>> read(n);
    tbb::parallel_for(size_t{0}, n, [&](size_t k) { read[k].emplace(read_ldr(paths[k])); });
    std::vector<CodeImage> frames;
    frames.reserve(n);
    for (size_t k = 0; k < n; ++k) {
        if (!read[k]->ok()) {
            return read[k]->error();
        }
        frames.push_back(std::move(*read[k]).value());
        const CodeImage& f = frames.back();
        const CodeImage& f0 = frames.front();
        auto mismatch = [&](const std::string& what, const std::string& first) {
            return make_error(
                ErrorCode::kInvalidData, paths[k], what + ", but " + paths[0] + " is " + first);
        };
        if (f.width != f0.width || f.height != f0.height) {
            return mismatch(std::to_string(f.width) + "x" + std::to_string(f.height),
                            std::to_string(f0.width) + "x" + std::to_string(f0.height));
        }
        if (f.channels != f0.channels) {
            return mismatch(std::to_string(f.channels) + " channel(s)",
                            std::to_string(f0.channels));
        }
        if (f.bits != f0.bits) {
            return mismatch(std::to_string(f.bits) + "-bit", std::to_string(f0.bits) + "-bit");
        }
        read[k].reset();
    }
    return frames;
}

}  // namespace hdr::io
