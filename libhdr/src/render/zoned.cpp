// SPDX-License-Identifier: MIT
// Zoned similarity's set-up (path_tracer_impl.h, zoned_impl.h): the deep zone's medium and
// shape for a depth given in transport mean free paths.
#include <cmath>
#include <memory>

#include "path_tracer_impl.h"
#include "zoned_impl.h"

namespace hdr::render::detail {

void set_zoned_similarity(TraceContext* ctx, double d_tmfp) {
    ctx->deep_medium.reset();
    const double d = d_tmfp * ctx->medium->max_transport_mean_free_path();
    // d = +inf, or deeper than the body's half size: no deep zone, the exact medium.
    if (!(d < 1e30)) {
        return;
    }
    const std::optional<Shape> inner = inset_shape(ctx->scene->body.shape, static_cast<float>(d));
    if (!inner) {
        return;
    }
    ctx->zone_inner = *inner;
    ctx->deep_medium = std::make_shared<const Medium>(ctx->medium->similarity());
}

}  // namespace hdr::render::detail
