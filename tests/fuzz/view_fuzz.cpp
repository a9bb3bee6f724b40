// SPDX-License-Identifier: MIT
// libFuzzer target: the Radiance VIEW= option parser of the Ward histogram operator
// (tonemap/ward_human.cpp view_geometry, which reads the `view` metadata of a .hdr file).
// Input: two bytes of picture size, then the view text. When it parses: the field of view is
// finite and within (0, 360] x (0, 180], the foveal grid lies within the picture, and the
// geometry written back as "-vt<type> -vh H -vv V" parses to the same geometry.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz_support.h"
#include "text_format.h"
#include "tonemap/ward_impl.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 2) {
        return 0;
    }
    const int width = 1 + data[0] * 8;  // 1 .. 2041
    const int height = 1 + data[1] * 8;
    const std::string view(reinterpret_cast<const char*>(data + 2), size - 2);
    auto g = hdr::tonemap::detail::view_geometry(width, height, &view, std::nullopt);
    if (!g.ok()) {
        if (g.error().code != hdr::ErrorCode::kInvalidData ||
            g.error().message.find("VIEW") == std::string::npos) {
            hdr::fuzz::fail("view_geometry failed without naming the VIEW: " + g.error().message);
        }
        return 0;
    }
    if (!(g->fov_h > 0.0 && g->fov_h <= 360.0 && g->fov_v > 0.0 && g->fov_v <= 180.0)) {
        hdr::fuzz::fail("view_geometry returned a field of view outside (0, 360] x (0, 180]: " +
                        hdr::fuzz::exact_decimal(g->fov_h) + " x " +
                        hdr::fuzz::exact_decimal(g->fov_v));
    }
    if (g->fvx < 1 || g->fvx > width || g->fvy < 1 || g->fvy > height) {
        hdr::fuzz::fail("view_geometry returned a foveal grid of " + std::to_string(g->fvx) + "x" +
                        std::to_string(g->fvy) + " for a " + std::to_string(width) + "x" +
                        std::to_string(height) + " picture");
    }
    if (g->source != "VIEW metadata") {
        return 0;
    }
    const std::string text = std::string("-vt") + g->type + " -vh " +
                             hdr::fuzz::exact_decimal(g->fov_h) + " -vv " +
                             hdr::fuzz::exact_decimal(g->fov_v);
    auto again = hdr::tonemap::detail::view_geometry(width, height, &text, std::nullopt);
    if (!again.ok() || again->fov_h != g->fov_h || again->fov_v != g->fov_v ||
        again->perspective != g->perspective || again->type != g->type || again->fvx != g->fvx ||
        again->fvy != g->fvy) {
        hdr::fuzz::fail("the view '" + text + "' written from a parsed view parses differently");
    }
    return 0;
}
