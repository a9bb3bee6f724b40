// SPDX-License-Identifier: MIT
#pragma once

// Synthetic stacks of a scene in which things move, for the deghosting tests ("data generated
// by", as synthetic_stack.h): a static radiance map (the background) with objects composited
// at a different place in each frame, and objects that appear in one frame only, each frame
// then photographed by synthetic_stack.h's camera. Returned beside the stack: the same stack
// without the objects (its static pixels are bit-identical, noise included, because each
// frame's noise is drawn in raster order from Rng(seed, frame)), the radiance each frame saw,
// and where the objects were.
//
// make_synthetic_stack scales exposure so that the median luminance of its input lands on
// `mid_exposure`; objects would move that median and so the exposure of the static pixels. To
// keep one scale for every frame, each frame's radiance is rendered with (height + 1) extra rows
// of the background's median luminance below it (which fixes the median), then cropped back.

#include <array>
#include <cstdint>
#include <vector>

#include "hdr/core/image.h"

#include "support/synthetic_stack.h"

namespace hdr::test {

/// A textured disc: radiance rgb · (1 + 0.3 sin(0.5 x) sin(0.4 y)) inside radius (anti-aliased
/// over one pixel), at (cx, cy) + (j − centre)·(vx, vy) in frame j (centre: the middle frame).
struct MovingObject {
    double cx = 0, cy = 0;  ///< pixels, in the middle frame
    double radius = 10;     ///< pixels
    double vx = 0, vy = 0;  ///< pixels per frame
    /// Radiance, as a multiple of the background's median luminance, per channel.
    std::array<double, 3> rgb = {1, 1, 1};
    int only_frame = -1;  ///< >= 0: the object is in that frame alone
};

struct MovingStack {
    SyntheticStack stack;       ///< frames with the objects
    SyntheticStack still;       ///< the same frames without them
    std::vector<Image> scenes;  ///< the radiance frame j saw (background + objects)
    /// Per frame, per pixel: 1 where an object covers the pixel (coverage > 0) in that frame.
    std::vector<std::vector<uint8_t>> footprint;
    /// Per pixel: 1 where an object covers it in any frame (the union of the footprints).
    std::vector<uint8_t> moving;
};

/// Builds the stack from `background` (3 channels, values > 0) and `objects` with the camera
/// `camera` (its stop_offsets or frames/stops give the frame count). Deterministic.
MovingStack make_moving_stack(const Image& background,
                              const std::vector<MovingObject>& objects,
                              const SyntheticStackParams& camera);

}  // namespace hdr::test
