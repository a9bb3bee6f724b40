// SPDX-License-Identifier: MIT
#pragma once

// What the libFuzzer targets share: a scratch file for readers that take a path, a loud abort
// naming the broken property, and exact pixel comparison for round trips.

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "hdr/core/image.h"

namespace hdr::fuzz {

/// Prints what broke and aborts, so libFuzzer saves the input as a crash artifact.
[[noreturn]] inline void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz property broken: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

/// A per-process file in $TMPDIR (the runner points it at its own scratch directory), removed
/// at exit. Readers that take a path read the fuzz input from here.
class ScratchFile {
public:
    explicit ScratchFile(const std::string& name) {
        const char* tmp = std::getenv("TMPDIR");
        path_ = (std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                 ("hdr-fuzz-" + std::to_string(::getpid()) + "-" + name))
                    .string();
    }

    ~ScratchFile() {
        std::error_code ec;
        std::filesystem::remove(path_, ec);
    }

    ScratchFile(const ScratchFile&) = delete;
    ScratchFile& operator=(const ScratchFile&) = delete;

    /// Replaces the file's content with `size` bytes at `data`.
    const std::string& write(const uint8_t* data, size_t size) const {
        std::ofstream out(path_, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
        out.close();
        if (!out) {
            fail("cannot write the scratch file " + path_);
        }
        return path_;
    }

    const std::string& path() const { return path_; }

private:
    std::string path_;
};

/// Equal samples: the same bits, or NaN on both sides (a NaN's payload need not survive).
/// `v` with every digit that tells two doubles apart (std::to_string prints 1e-40 as 0.000000).
inline std::string exact(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

inline bool same_sample(float a, float b) {
    return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b) ||
           (std::isnan(a) && std::isnan(b));
}

/// Aborts unless `a` and `b` have the same shape and the same samples (same_sample), naming
/// `what` and the first differing sample.
inline void require_same_pixels(const Image& a, const Image& b, const std::string& what) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels()) {
        fail(what + ": shape " + std::to_string(a.width()) + "x" + std::to_string(a.height()) +
             "x" + std::to_string(a.channels()) + " became " + std::to_string(b.width()) + "x" +
             std::to_string(b.height()) + "x" + std::to_string(b.channels()));
    }
    const auto da = a.data();
    const auto db = b.data();
    for (size_t i = 0; i < da.size(); ++i) {
        if (!same_sample(da[i], db[i])) {
            char buf[160];
            std::snprintf(buf,
                          sizeof buf,
                          ": sample %zu (pixel %zu, channel %zu) %.9g became %.9g",
                          i,
                          i / static_cast<size_t>(a.channels()),
                          i % static_cast<size_t>(a.channels()),
                          double(da[i]),
                          double(db[i]));
            fail(what + buf);
        }
    }
}

}  // namespace hdr::fuzz
