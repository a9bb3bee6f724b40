// SPDX-License-Identifier: MIT
#pragma once

/// What the medium renderer draws: one medium-filled convex body with a smooth dielectric (or
/// index-matched) boundary, optionally held in a glass wall (a tumbler or a tank: nested
/// dielectrics), an optional diffuse table top, a light probe, and a pinhole camera; plus the
/// built-in scenes of `hdr-render` (milk glass, sphere, box, slab).
///
/// Use this for: building a scene to hand to `render()`. Not for: general geometry (meshes,
/// media nested other than in one glass wall, textured surfaces are out of scope).
///
/// Frame: +Y up (the light probe's frame, see light_probe.h), lengths in scene units (mm for
/// the built-in scenes, matching media coefficients in mm⁻¹).

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "hdr/core/error.h"
#include "hdr/render/light_probe.h"
#include "hdr/render/medium.h"

namespace hdr::render {

enum class ShapeKind {
    kSphere,    ///< centre, radius
    kBox,       ///< centre, half_extent (axis-aligned)
    kCylinder,  ///< centre, radius, half_extent.y() half height; axis +Y, capped
    kSlab,      ///< the layer centre.y() − half_extent.y() <= y <= centre.y() + half_extent.y()
};

/// A convex shape. `intersect` returns the entry/exit parameters of a ray.
struct Shape {
    ShapeKind kind = ShapeKind::kSphere;
    Eigen::Vector3f center = Eigen::Vector3f::Zero();
    float radius = 1.0f;
    Eigen::Vector3f half_extent = Eigen::Vector3f::Ones();

    /// Ray o + t d (d unit) against the shape: the interval [t0, t1] inside it and the outward
    /// normals there. False if the ray's line misses it (or the interval is empty).
    bool intersect(const Eigen::Vector3f& o,
                   const Eigen::Vector3f& d,
                   float* t0,
                   float* t1,
                   Eigen::Vector3f* n0,
                   Eigen::Vector3f* n1) const;

    /// True if `p` is strictly inside. With convexity this lets the renderer skip the exit
    /// intersection for a free-flight segment that ends inside (both ends inside).
    bool contains(const Eigen::Vector3f& p) const {
        const Eigen::Vector3f q = p - center;
        switch (kind) {
            case ShapeKind::kSphere:
                return q.squaredNorm() < radius * radius;
            case ShapeKind::kBox:
                return (q.cwiseAbs().array() < half_extent.array()).all();
            case ShapeKind::kSlab:
                return std::abs(q.y()) < half_extent.y();
            case ShapeKind::kCylinder:
                return q.x() * q.x() + q.z() * q.z() < radius * radius &&
                       std::abs(q.y()) < half_extent.y();
        }
        return false;
    }
};

/// A glass wall holding the body's medium: the container of a liquid, open at the top. The
/// body's shape is the liquid (its top face the free surface, in contact with air); the glass
/// lines its sides (`thickness`) and bottom (`base`) and rises `rim` above the liquid. For a
/// cylinder body this is a tumbler; for a box, a tank. The glass is clear (non-absorbing,
/// non-scattering) with a smooth surface, so light meets Fresnel reflection and total internal
/// reflection at air/glass, glass/medium (relative index Body::ior / ior) and the free
/// surface (medium/air). Simplified against a real tumbler: straight sides, sharp edges (no
/// rounded rim or heel), no meniscus; edges round on a real glass over ~1 mm and the rim's
/// rounding would only move highlights.
struct GlassWall {
    float thickness = 2.5f;  ///< side wall, scene units (mm), > 0
    float base = 6.0f;       ///< the bottom's thickness, > 0
    float rim = 15.0f;       ///< height of the wall above the liquid's surface, >= 0
    float ior = 1.5f;        ///< the glass's refractive index (air = 1), > 0
};

/// Which medium a point is in: air (outside everything, and the glass's empty upper part),
/// the glass wall, or the body's medium.
enum class Region { kOutside, kWall, kBody };

/// A boundary a ray crosses (Body::next_crossing).
struct Crossing {
    float t = 0.0f;  ///< ray parameter of the crossing
    Eigen::Vector3f normal =
        Eigen::Vector3f::UnitY();  ///< unit normal of the surface (either side)
    Region to = Region::kOutside;  ///< the region beyond it
};

/// The medium-filled body. `ior` is the medium's refractive index relative to the outside air
/// (1 = index matched: no refraction, no reflection; with a wall, the glass/medium interface
/// still refracts with relative index ior / wall->ior).
struct Body {
    Shape shape;
    std::shared_ptr<const Medium> medium;
    float ior = 1.0f;
    std::optional<GlassWall> wall;  ///< none: the medium's boundary faces air everywhere

    /// With a wall: the glass's outer hull (the body's shape grown by `thickness` sideways,
    /// `base` down and `rim` up) and its cavity (the body's cross-section from the body's
    /// bottom to above the hull: the glass is hull minus cavity, the cavity's air the part not
    /// filled). Only for a wall (HDR_CHECK).
    Shape wall_hull() const;
    Shape wall_cavity() const;

    /// The region containing p (points on a surface go to either side).
    Region region_at(const Eigen::Vector3f& p) const;

    /// Refractive index of a region: 1, the wall's, the medium's.
    float index(Region r) const;

    /// The first surface the ray o + t d (|d| = 1), t > t_min, crosses out of region `from`
    /// (the ray is in `from` just after t_min), with the region beyond; false if it meets none
    /// (it leaves to the environment). Crossings of surfaces that coincide (the body's side and
    /// bottom against the glass) within 1e-3 of the wall's thickness count as one.
    bool next_crossing(const Eigen::Vector3f& o,
                       const Eigen::Vector3f& d,
                       Region from,
                       float t_min,
                       Crossing* c) const;
};

/// An opaque Lambertian square at height y, |x − cx|, |z − cz| <= half_size, lit from above.
struct Floor {
    float y = 0.0f;
    float cx = 0.0f, cz = 0.0f;
    float half_size = 1.0f;
    std::array<float, 3> albedo{0.5f, 0.5f, 0.5f};  ///< linear RGB, in [0, 1]
};

/// A pinhole camera.
struct Camera {
    Eigen::Vector3f eye{0.0f, 0.0f, 5.0f};
    Eigen::Vector3f target{0.0f, 0.0f, 0.0f};
    Eigen::Vector3f up{0.0f, 1.0f, 0.0f};
    float vfov_deg = 40.0f;  ///< vertical field of view, degrees, in (0, 180)
};

struct Scene {
    Body body;
    std::optional<Floor> floor;
    std::shared_ptr<const LightProbe> environment;  ///< required
    float environment_scale = 1.0f;                 ///< multiplies the probe's radiance
    Camera camera;

    /// Errors (kInvalidArgument): no environment or medium, ior <= 0, bad camera or shape; a
    /// wall with a non-positive thickness, base or index, a negative rim, on a body that is not
    /// a cylinder or box, or whose base reaches below the table top.
    Result<void> validate() const;
};

enum class SceneKind { kMilkGlass, kSphere, kBox, kSlab };

/// Parses "milk-glass", "sphere", "box", "slab"; unknown names are an error listing these.
Result<SceneKind> parse_scene_kind(const std::string& name);

/// A built-in scene holding `medium` (refractive index `ior`), lit by `environment`, framed
/// for an image of aspect width/height `aspect`. milk-glass: a cylinder of liquid 70 mm across
/// and 90 mm high standing on a 600 mm table top; sphere: a 60 mm ball just above the table;
/// box: a 60 mm cube on it; slab: a 200 × 20 × 200 mm block seen from above at 45°.
/// `wall`: the medium held in a glass (milk-glass: a tumbler, 70 mm inside, the milk 90 mm
/// deep; box and slab: a tank), which then stands on the table with the medium raised by its
/// base and the camera aimed at the glass's middle; Scene::validate refuses it for the sphere.
Scene make_builtin_scene(SceneKind kind,
                         std::shared_ptr<const Medium> medium,
                         float ior,
                         std::shared_ptr<const LightProbe> environment,
                         float aspect,
                         const std::optional<GlassWall>& wall = std::nullopt);

/// The built-in environment used when no probe is given: an analytic sky (a lat-long map,
/// 256 × 128): a blue-to-white gradient sky, a warm-grey ground, and a large soft key light
/// up and to the left of the camera (a ~31° cap), a weaker rim light behind on the right.
/// Radiance in [0.05, ~9].
LightProbe builtin_sky();

}  // namespace hdr::render
