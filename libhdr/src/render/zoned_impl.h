// SPDX-License-Identifier: MIT
#pragma once

// Zoned similarity (RenderParams::zoned_similarity, SlabParams::zoned_similarity; private):
// the body's medium is exact within a distance D of its boundary and the similarity-theory
// medium (Medium::similarity) deeper. For the convex shapes of scene.h the set of points at
// least D inside is the same kind of shape shrunk by D (the distance to the boundary from
// inside is the least distance to a face, a cap or the side, so {depth >= D} is the shape with
// every face moved in by D), so the deep zone is one convex shape and a ray meets it in one
// interval: a free flight is a piecewise-homogeneous medium of at most three pieces (exact,
// similarity, exact), sampled exactly (path_tracer.cpp).

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "hdr/render/scene.h"

namespace hdr::render::detail {

/// Distance from `x` to the boundary of `shape` when x is inside (the depth below the
/// surface); <= 0 outside. Sphere: R − |q|; box: the least distance to a face; cylinder: the
/// lesser of the side (R − radial distance) and the caps; slab: to the nearer face.
inline float depth_below_surface(const Shape& shape, const Eigen::Vector3f& x) {
    const Eigen::Vector3f q = x - shape.center;
    switch (shape.kind) {
        case ShapeKind::kSphere:
            return shape.radius - q.norm();
        case ShapeKind::kBox:
            return (shape.half_extent - q.cwiseAbs()).minCoeff();
        case ShapeKind::kSlab:
            return shape.half_extent.y() - std::abs(q.y());
        case ShapeKind::kCylinder:
            return std::min(shape.half_extent.y() - std::abs(q.y()),
                            shape.radius - std::sqrt(q.x() * q.x() + q.z() * q.z()));
    }
    return 0.0f;
}

/// The points of `shape` at depth >= `d` (d >= 0): the shape shrunk by d, or nullopt when
/// none is that deep (then the zoned medium is the exact one everywhere).
inline std::optional<Shape> inset_shape(const Shape& shape, float d) {
    Shape s = shape;
    switch (shape.kind) {
        case ShapeKind::kSphere:
            s.radius -= d;
            if (!(s.radius > 0.0f)) {
                return std::nullopt;
            }
            break;
        case ShapeKind::kBox:
            s.half_extent.array() -= d;
            if (!(s.half_extent.minCoeff() > 0.0f)) {
                return std::nullopt;
            }
            break;
        case ShapeKind::kSlab:
            s.half_extent.y() -= d;
            if (!(s.half_extent.y() > 0.0f)) {
                return std::nullopt;
            }
            break;
        case ShapeKind::kCylinder:
            s.radius -= d;
            s.half_extent.y() -= d;
            if (!(s.radius > 0.0f && s.half_extent.y() > 0.0f)) {
                return std::nullopt;
            }
            break;
    }
    return s;
}

}  // namespace hdr::render::detail
