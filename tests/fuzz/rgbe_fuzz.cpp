// SPDX-License-Identifier: MIT
// libFuzzer target: decode arbitrary bytes as a Radiance picture; when that succeeds, check the
// round trips on the pixels, not only the size:
//   d1 = decode(bytes), d2 = decode(encode(d1)), d3 = decode(encode(d2));
//   d2 is d1 quantised to RGBE: |d2 - d1| <= max_c |d1| * 2^-7 + 2^-127 per pixel (encode_rgbe
//   keeps the largest channel's mantissa in 128..255, so a step is at most 2^-7 of it; below
//   2^-128 a pixel is written black; a pixel whose largest channel times the file's EXPOSURE
//   reaches RGBE's top, 2^127, is clamped as encode_rgbe documents, and not compared: an XYZE
//   file near the top converts to RGB values beyond it, found by this target);
//   d3 == d2 exactly where d2 is a normal float (a decoded picture is a fixed point: its
//   mantissas re-encode unchanged), which is the header's "read -> write -> read gives the same
//   pixel values". Not below FLT_MIN: (M + 0.5) 2^(E-136) of a small E is a subnormal float that
//   cannot hold the mantissa's bits, so there d3 only lies within the bound of d2 (found by
//   this target: 1.80543294e-41 re-read as 1.79534359e-41).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "hdr/core/metadata.h"
#include "hdr/io/rgbe.h"

#include "fuzz_support.h"

namespace {

hdr::Image round_trip(const hdr::Image& image, const hdr::io::RgbeReadOptions& options) {
    auto bytes = hdr::io::encode_rgbe(image);
    if (!bytes.ok()) {
        hdr::fuzz::fail("encode_rgbe refused what decode_rgbe returned: " + bytes.error().message);
    }
    auto again = hdr::io::decode_rgbe(
        std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(bytes->data()), bytes->size()),
        "fuzz-again.hdr",
        options);
    if (!again.ok()) {
        hdr::fuzz::fail("we wrote an RGBE file we cannot read back: " + again.error().message);
    }
    return std::move(again).value();
}

/// Aborts unless `b` has a's shape and each sample within the RGBE quantisation bound of a's.
void require_quantised(const hdr::Image& a, const hdr::Image& b, const char* what) {
    if (b.width() != a.width() || b.height() != a.height() || b.channels() != 3) {
        hdr::fuzz::fail(std::string(what) + " changed the image's shape");
    }
    const double exposure = a.metadata().get_double(hdr::kMetaExposure).value_or(1.0);
    const double top = std::ldexp(255.0 / 256.0, 127);  // the largest encodable channel
    for (size_t p = 0; p < a.pixel_count(); ++p) {
        const float* x = a.data().data() + 3 * p;
        const float* y = b.data().data() + 3 * p;
        const double largest = std::max({x[0], x[1], x[2]});
        if (largest * exposure >= top) {
            continue;  // clamped by the encoder
        }
        // Below 2^-128 (after EXPOSURE) a pixel is written black.
        const double bound = largest * std::ldexp(1.0, -7) + std::ldexp(1.0, -127) / exposure;
        for (int c = 0; c < 3; ++c) {
            if (!(std::abs(double(x[c]) - double(y[c])) <= bound)) {
                hdr::fuzz::fail(std::string(what) + " moved pixel " + std::to_string(p) +
                                " channel " + std::to_string(c) + " from " +
                                hdr::fuzz::exact(x[c]) + " to " + hdr::fuzz::exact(y[c]) +
                                " (exposure " + hdr::fuzz::exact(exposure) +
                                "), beyond the quantisation bound");
            }
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    hdr::io::RgbeReadOptions options;
    options.max_pixels = size_t{1} << 22;  // keep each input within the fuzzer's RSS limit
    auto image = hdr::io::decode_rgbe(std::span<const uint8_t>(data, size), "fuzz.hdr", options);
    if (!image.ok()) {
        return 0;
    }
    const hdr::Image& d1 = *image;
    // +inf is possible: dividing a large channel by a small EXPOSURE can overflow float (an
    // XYZE pixel at E = 255 with EXPOSURE=0.125, found by this target); NaN and negatives not.
    for (float v : d1.data()) {
        if (std::isnan(v) || v < 0.0f) {
            hdr::fuzz::fail("decode_rgbe returned a sample that is negative or NaN");
        }
    }
    const hdr::Image d2 = round_trip(d1, options);
    if (d2.width() != d1.width() || d2.height() != d1.height() || d2.channels() != 3) {
        hdr::fuzz::fail("RGBE round trip changed the image's shape");
    }
    require_quantised(d1, d2, "RGBE round trip");
    const hdr::Image d3 = round_trip(d2, options);
    require_quantised(d2, d3, "RGBE re-encoding a decoded picture");
    for (size_t i = 0; i < d2.data().size(); ++i) {
        if (std::abs(d2.data()[i]) >= std::numeric_limits<float>::min() &&
            !hdr::fuzz::same_sample(d2.data()[i], d3.data()[i])) {
            hdr::fuzz::fail("RGBE re-encoding a decoded picture changed sample " +
                            std::to_string(i) + " from " + std::to_string(d2.data()[i]) + " to " +
                            std::to_string(d3.data()[i]));
        }
    }
    return 0;
}
