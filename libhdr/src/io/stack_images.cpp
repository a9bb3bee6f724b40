// SPDX-License-Identifier: MIT
// read_stack_images and read_stack_frames (hdr/io/stack_file.h), apart from the stack and manifest
// parsers in stack_file.cpp: it alone decodes frames (ldr_read.cpp, OpenCV imgcodecs), and the
// CLIs' shared --manifest/--shard code reaches those parsers from every tool, tone-map included,
// which must not load imgcodecs at start-up (issue #19).
#include <algorithm>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include "hdr/io/ldr.h"
#include "hdr/io/stack_file.h"

#include "io/ldr_frame_impl.h"

namespace hdr::io {

namespace {

/// Frame k's shape against frame 0's (read_stack_images' errors).
template <typename Frame>
Result<void> check_like_first(const Frame& f,
                              const Frame& f0,
                              const std::string& path,
                              const std::string& first_path) {
    auto mismatch = [&](const std::string& what, const std::string& first) {
        return make_error(
            ErrorCode::kInvalidData, path, what + ", but " + first_path + " is " + first);
    };
    if (f.width != f0.width || f.height != f0.height) {
        return mismatch(std::to_string(f.width) + "x" + std::to_string(f.height),
                        std::to_string(f0.width) + "x" + std::to_string(f0.height));
    }
    if (f.channels != f0.channels) {
        return mismatch(std::to_string(f.channels) + " channel(s)", std::to_string(f0.channels));
    }
    if (f.bits != f0.bits) {
        return mismatch(std::to_string(f.bits) + "-bit", std::to_string(f0.bits) + "-bit");
    }
    return {};
}

/// Every path read by `read` on oneTBB's threads, then checked in order: the first error (a
/// file's own, or its shape against the first frame's) is the one reported.
template <typename Frame, typename Read>
Result<std::vector<Frame>> read_all(std::span<const std::string> paths, Read read) {
    const size_t n = paths.size();
    std::vector<std::optional<Result<Frame>>> got(n);
    tbb::parallel_for(size_t{0}, n, [&](size_t k) { got[k].emplace(read(paths[k])); });
    std::vector<Frame> frames;
    frames.reserve(n);
    for (size_t k = 0; k < n; ++k) {
        if (!got[k]->ok()) {
            return got[k]->error();
        }
        frames.push_back(std::move(*got[k]).value());
        HDR_RETURN_IF_ERROR(check_like_first(frames.back(), frames.front(), paths[k], paths[0]));
        got[k].reset();
    }
    return frames;
}

}  // namespace

Result<std::vector<CodeImage>> read_stack_images(std::span<const std::string> paths) {
    return read_all<CodeImage>(paths, [](const std::string& p) { return read_ldr(p); });
}

Result<std::vector<CodeFrame>> read_stack_frames(std::span<const std::string> paths) {
    HDR_ASSIGN_OR_RETURN(
        std::vector<CodeFrame> frames,
        read_all<CodeFrame>(paths, [](const std::string& p) { return detail::read_ldr_frame(p); }));
    const bool all_bytes = std::all_of(
        frames.begin(), frames.end(), [](const CodeFrame& f) { return f.bytes != nullptr; });
    if (!all_bytes) {
        // One storage for the whole stack, so that the merge reads every frame alike.
        for (CodeFrame& f : frames) {
            if (f.bytes) {
                f.wide = f.take_wide();
            }
        }
    }
    return frames;
}

}  // namespace hdr::io
