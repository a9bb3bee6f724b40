// SPDX-License-Identifier: MIT
#pragma once

/// Integer code values as a camera or display file stores them (8- or 16-bit), before any
/// linearisation: the input of camera response recovery and exposure merging.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace hdr {

struct CodeImage {
    int width = 0;
    int height = 0;
    int channels = 0;            ///< 1 (grey) or 3 (RGB order, always)
    int bits = 8;                ///< 8 or 16
    std::vector<uint16_t> data;  ///< width * height * channels values, interleaved, row-major

    int levels() const { return 1 << bits; }

    uint16_t at(int x, int y, int c) const {
        return data[(static_cast<size_t>(y) * width + x) * channels + c];
    }

    size_t pixel_count() const { return static_cast<size_t>(width) * height; }
};

/// A frame's code values in memory the caller owns, read in place (no copy): the form the
/// merge takes when frames come from elsewhere, e.g. a NumPy uint8 array or an 8-bit decoder's
/// buffer, which a CodeImage would first have to widen to 16-bit storage. Exactly one of
/// `codes8` (values stored as bytes; `bits` must be 8) and `codes16` is set; both point at
/// width·height·channels values, interleaved, row-major.
struct CodeView {
    int width = 0;
    int height = 0;
    int channels = 0;
    int bits = 8;
    const uint8_t* codes8 = nullptr;
    const uint16_t* codes16 = nullptr;
    size_t size = 0;  ///< the number of values the pointer covers

    int levels() const { return 1 << bits; }

    size_t pixel_count() const { return static_cast<size_t>(width) * height; }

    uint16_t at(int x, int y, int c) const {
        const size_t i = (static_cast<size_t>(y) * width + x) * channels + c;
        return codes8 ? codes8[i] : codes16[i];
    }

    /// The codes copied into 16-bit storage (empty data for a view without codes).
    CodeImage copy() const {
        CodeImage c;
        c.width = width;
        c.height = height;
        c.channels = channels;
        c.bits = bits;
        if (codes8) {
            c.data.assign(codes8, codes8 + size);
        } else if (codes16) {
            c.data.assign(codes16, codes16 + size);
        }
        return c;
    }

    /// A view of `image` (which must outlive it).
    static CodeView of(const CodeImage& image) {
        return {image.width,
                image.height,
                image.channels,
                image.bits,
                nullptr,
                image.data.data(),
                image.data.size()};
    }
};

/// A decoded frame in the storage its codes need: 8-bit codes as bytes (`bytes`, `size`
/// values), half a CodeImage's 16-bit storage, or else a CodeImage (`wide`). What
/// io::read_stack_frames gives the merge: a JPEG stack takes half the memory, and half the
/// fresh pages the kernel must zero (what that saves: docs/measurements.md #17, "(session 6)
/// whole merge"). Read it through view().
struct CodeFrame {
    int width = 0;
    int height = 0;
    int channels = 0;
    int bits = 8;
    std::unique_ptr<uint8_t[]> bytes;  ///< the codes as bytes (bits == 8), or null
    size_t size = 0;                   ///< the number of values in `bytes`
    CodeImage wide;                    ///< the codes when `bytes` is null

    size_t pixel_count() const { return static_cast<size_t>(width) * height; }

    CodeView view() const {
        if (!bytes) {
            return CodeView::of(wide);
        }
        return {width, height, channels, bits, bytes.get(), nullptr, size};
    }

    /// The codes in 16-bit storage (a copy of the bytes, or `wide` moved out); the frame is
    /// left empty.
    CodeImage take_wide() {
        if (!bytes) {
            return std::move(wide);
        }
        CodeImage c = view().copy();
        bytes.reset();
        size = 0;
        return c;
    }
};

}  // namespace hdr
