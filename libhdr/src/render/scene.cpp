// SPDX-License-Identifier: MIT
#include "hdr/render/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace hdr::render {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Clips [t0, t1] by the slab lo <= o + t d <= hi along one axis; records the normals.
bool clip_axis(float o,
               float d,
               float lo,
               float hi,
               int axis,
               float* t0,
               float* t1,
               Eigen::Vector3f* n0,
               Eigen::Vector3f* n1) {
    if (std::abs(d) < 1e-12f) {
        return o >= lo && o <= hi;
    }
    float inv = 1.0f / d;
    float ta = (lo - o) * inv;
    float tb = (hi - o) * inv;
    float sa = -1.0f;  // normal sign at ta (the lo face points to −axis)
    if (ta > tb) {
        std::swap(ta, tb);
        sa = 1.0f;
    }
    if (ta > *t0) {
        *t0 = ta;
        *n0 = Eigen::Vector3f::Zero();
        (*n0)[axis] = sa;
    }
    if (tb < *t1) {
        *t1 = tb;
        *n1 = Eigen::Vector3f::Zero();
        (*n1)[axis] = -sa;
    }
    return *t0 <= *t1;
}

}  // namespace

bool Shape::intersect(const Eigen::Vector3f& o,
                      const Eigen::Vector3f& d,
                      float* t0,
                      float* t1,
                      Eigen::Vector3f* n0,
                      Eigen::Vector3f* n1) const {
    const Eigen::Vector3f p = o - center;
    *t0 = -kInf;
    *t1 = kInf;
    switch (kind) {
        case ShapeKind::kSphere: {
            // Stable quadratic (pbrt-v4 §6.8.5 style: b' = p·d, discriminant via |p − (p·d)d|).
            float b = p.dot(d);
            Eigen::Vector3f q = p - b * d;
            float disc = radius * radius - q.squaredNorm();
            if (disc < 0.0f) {
                return false;
            }
            float s = std::sqrt(disc);
            *t0 = -b - s;
            *t1 = -b + s;
            *n0 = (p + *t0 * d) / radius;
            *n1 = (p + *t1 * d) / radius;
            return true;
        }
        case ShapeKind::kBox:
            for (int a = 0; a < 3; ++a) {
                if (!clip_axis(p[a], d[a], -half_extent[a], half_extent[a], a, t0, t1, n0, n1)) {
                    return false;
                }
            }
            return true;
        case ShapeKind::kSlab:
            return clip_axis(p.y(), d.y(), -half_extent.y(), half_extent.y(), 1, t0, t1, n0, n1);
        case ShapeKind::kCylinder: {
            float a = d.x() * d.x() + d.z() * d.z();
            float c = p.x() * p.x() + p.z() * p.z() - radius * radius;
            if (a < 1e-12f) {
                if (c > 0.0f) {
                    return false;
                }
            } else {
                float b = p.x() * d.x() + p.z() * d.z();
                // Discriminant from the perpendicular miss distance, for precision.
                float qx = p.x() - b / a * d.x();
                float qz = p.z() - b / a * d.z();
                float disc = a * (radius * radius - (qx * qx + qz * qz));
                if (disc < 0.0f) {
                    return false;
                }
                float s = std::sqrt(disc);
                *t0 = (-b - s) / a;
                *t1 = (-b + s) / a;
                Eigen::Vector3f h0 = p + *t0 * d;
                Eigen::Vector3f h1 = p + *t1 * d;
                *n0 = Eigen::Vector3f(h0.x(), 0.0f, h0.z()) / radius;
                *n1 = Eigen::Vector3f(h1.x(), 0.0f, h1.z()) / radius;
            }
            return clip_axis(p.y(), d.y(), -half_extent.y(), half_extent.y(), 1, t0, t1, n0, n1);
        }
    }
    return false;
}

// The hull's and cavity's vertical extent: the body's bottom y_b − base to its top y_t + rim,
// and y_b to well above the hull (its top face must not coincide with the rim's plane, so the
// cavity is open).
Shape Body::wall_hull() const {
    HDR_CHECK(wall.has_value()) << "wall_hull of a body without a wall";
    Shape s = shape;
    const float lo = shape.center.y() - shape.half_extent.y() - wall->base;
    const float hi = shape.center.y() + shape.half_extent.y() + wall->rim;
    s.center.y() = 0.5f * (lo + hi);
    s.half_extent.y() = 0.5f * (hi - lo);
    s.radius += wall->thickness;
    s.half_extent.x() += wall->thickness;
    s.half_extent.z() += wall->thickness;
    return s;
}

Shape Body::wall_cavity() const {
    HDR_CHECK(wall.has_value()) << "wall_cavity of a body without a wall";
    Shape s = shape;
    const float lo = shape.center.y() - shape.half_extent.y();
    const float hi = shape.center.y() + shape.half_extent.y() + wall->rim + wall->base +
                     wall->thickness + shape.half_extent.y();
    s.center.y() = 0.5f * (lo + hi);
    s.half_extent.y() = 0.5f * (hi - lo);
    return s;
}

Region Body::region_at(const Eigen::Vector3f& p) const {
    if (shape.contains(p)) {
        return Region::kBody;
    }
    if (wall && wall_hull().contains(p) && !wall_cavity().contains(p)) {
        return Region::kWall;
    }
    return Region::kOutside;
}

float Body::index(Region r) const {
    switch (r) {
        case Region::kOutside:
            return 1.0f;
        case Region::kWall:
            return wall ? wall->ior : 1.0f;
        case Region::kBody:
            return ior;
    }
    return 1.0f;
}

// The candidates are the entry and exit points of the three convex shapes (body, hull,
// cavity) beyond t_min, in order; the region is constant between two consecutive ones, and is
// found at the midpoint of each interval (beyond the last, the ray is outside all three).
bool Body::next_crossing(const Eigen::Vector3f& o,
                         const Eigen::Vector3f& d,
                         Region from,
                         float t_min,
                         Crossing* c) const {
    struct Candidate {
        float t;
        Eigen::Vector3f n;
    };

    std::array<Candidate, 6> cand;
    int k = 0;
    auto add = [&](const Shape& s) {
        float t0, t1;
        Eigen::Vector3f n0, n1;
        if (!s.intersect(o, d, &t0, &t1, &n0, &n1)) {
            return;
        }
        if (t0 > t_min) {
            cand[k++] = {t0, n0};
        }
        if (t1 > t_min && t1 > t0) {
            cand[k++] = {t1, n1};
        }
    };
    add(shape);
    float tol = 0.0f;
    if (wall) {
        add(wall_hull());
        add(wall_cavity());
        tol = 1e-3f * std::min(wall->thickness, wall->base);
    }
    for (int i = 1; i < k; ++i) {  // insertion sort of at most six
        for (int j = i; j > 0 && cand[j].t < cand[j - 1].t; --j) {
            std::swap(cand[j], cand[j - 1]);
        }
    }
    for (int i = 0; i < k;) {
        int j = i + 1;
        while (j < k && cand[j].t - cand[i].t <= tol) {
            ++j;
        }
        const Region beyond =
            j < k ? region_at(o + (0.5f * (cand[i].t + cand[j].t)) * d) : Region::kOutside;
        if (beyond != from) {
            *c = {cand[i].t, cand[i].n, beyond};
            return true;
        }
        i = j;
    }
    return false;
}

Result<void> Scene::validate() const {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "scene", what);
    };
    if (!environment) {
        return bad("no environment (light probe)");
    }
    if (!body.medium) {
        return bad("no medium");
    }
    if (!(body.ior > 0.0f) || !std::isfinite(body.ior)) {
        return bad("refractive index must be > 0");
    }
    if (!(camera.vfov_deg > 0.0f && camera.vfov_deg < 180.0f)) {
        return bad("camera field of view must be in (0, 180) degrees");
    }
    if ((camera.target - camera.eye).norm() <= 0.0f) {
        return bad("camera eye and target coincide");
    }
    if (!(body.shape.radius > 0.0f) || !(body.shape.half_extent.minCoeff() > 0.0f)) {
        return bad("shape dimensions must be > 0");
    }
    if (!(environment_scale >= 0.0f)) {
        return bad("environment scale must be >= 0");
    }
    if (body.wall) {
        const GlassWall& w = *body.wall;
        if (body.shape.kind != ShapeKind::kCylinder && body.shape.kind != ShapeKind::kBox) {
            return bad("a glass wall needs a cylinder (a tumbler) or box (a tank) body");
        }
        if (!(w.thickness > 0.0f) || !(w.base > 0.0f) || !(w.rim >= 0.0f) ||
            !std::isfinite(w.thickness + w.base + w.rim)) {
            return bad("glass wall thickness and base must be > 0 and its rim >= 0");
        }
        if (!(w.ior > 0.0f) || !std::isfinite(w.ior)) {
            return bad("glass refractive index must be > 0");
        }
        const Shape hull = body.wall_hull();
        if (floor && hull.center.y() - hull.half_extent.y() < floor->y) {
            return bad("the glass's base reaches below the table top");
        }
    }
    return {};
}

Result<SceneKind> parse_scene_kind(const std::string& name) {
    if (name == "milk-glass")
        return SceneKind::kMilkGlass;
    if (name == "sphere")
        return SceneKind::kSphere;
    if (name == "box")
        return SceneKind::kBox;
    if (name == "slab")
        return SceneKind::kSlab;
    return make_error(ErrorCode::kInvalidArgument,
                      "",
                      "unknown scene '" + name + "' (valid: milk-glass, sphere, box, slab)");
}

Scene make_builtin_scene(SceneKind kind,
                         std::shared_ptr<const Medium> medium,
                         float ior,
                         std::shared_ptr<const LightProbe> environment,
                         float aspect,
                         const std::optional<GlassWall>& wall) {
    Scene s;
    s.body.medium = std::move(medium);
    s.body.ior = ior;
    s.body.wall = wall;
    s.environment = std::move(environment);
    Floor table;
    table.y = 0.0f;
    table.half_size = 300.0f;
    table.albedo = {0.45f, 0.36f, 0.28f};  // light wood
    s.floor = table;
    // A small gap between body and table keeps the two surfaces from sharing a plane.
    constexpr float kGap = 0.01f;
    Shape& sh = s.body.shape;
    switch (kind) {
        case SceneKind::kMilkGlass:
            sh.kind = ShapeKind::kCylinder;
            sh.radius = 35.0f;
            sh.half_extent = Eigen::Vector3f(35.0f, 45.0f, 35.0f);
            sh.center = Eigen::Vector3f(0.0f, 45.0f + kGap, 0.0f);
            s.camera.eye = Eigen::Vector3f(0.0f, 120.0f, 260.0f);
            s.camera.target = Eigen::Vector3f(0.0f, 38.0f, 0.0f);
            s.camera.vfov_deg = 30.0f;
            break;
        case SceneKind::kSphere:
            sh.kind = ShapeKind::kSphere;
            sh.radius = 30.0f;
            sh.center = Eigen::Vector3f(0.0f, 30.0f + 5.0f, 0.0f);
            s.camera.eye = Eigen::Vector3f(0.0f, 90.0f, 220.0f);
            s.camera.target = Eigen::Vector3f(0.0f, 30.0f, 0.0f);
            s.camera.vfov_deg = 30.0f;
            break;
        case SceneKind::kBox:
            sh.kind = ShapeKind::kBox;
            sh.half_extent = Eigen::Vector3f(30.0f, 30.0f, 30.0f);
            sh.center = Eigen::Vector3f(0.0f, 30.0f + kGap, 0.0f);
            s.camera.eye = Eigen::Vector3f(120.0f, 130.0f, 200.0f);
            s.camera.target = Eigen::Vector3f(0.0f, 28.0f, 0.0f);
            s.camera.vfov_deg = 30.0f;
            break;
        case SceneKind::kSlab:
            sh.kind = ShapeKind::kBox;
            sh.half_extent = Eigen::Vector3f(100.0f, 10.0f, 100.0f);
            sh.center = Eigen::Vector3f(0.0f, 10.0f + kGap, 0.0f);
            s.camera.eye = Eigen::Vector3f(0.0f, 250.0f, 250.0f);
            s.camera.target = Eigen::Vector3f(0.0f, 10.0f, 0.0f);
            s.camera.vfov_deg = 45.0f;
            break;
    }
    if (wall && kind != SceneKind::kSphere) {
        // The glass stands on the table (its base below the medium) and rises above it: the
        // camera aims at the glass's middle.
        sh.center.y() += wall->base;
        s.camera.target.y() += 0.5f * (wall->base + wall->rim);
    }
    if (aspect < 1.0f) {
        // Keep the horizontal framing for portrait images.
        float half =
            std::atan(std::tan(s.camera.vfov_deg * std::numbers::pi_v<float> / 360.0f) / aspect);
        s.camera.vfov_deg = std::min(150.0f, 2.0f * half * 180.0f / std::numbers::pi_v<float>);
    }
    return s;
}

LightProbe builtin_sky() {
    constexpr int kW = 256;
    constexpr int kH = 128;
    Image im(kW, kH, 3);
    const Eigen::Vector3f key = Eigen::Vector3f(-0.6f, 0.7f, 0.45f).normalized();
    const Eigen::Vector3f rim = Eigen::Vector3f(0.55f, 0.35f, -0.75f).normalized();
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            Eigen::Vector3f d;
            image_to_direction(
                ProbeMapping::kLatLong, Eigen::Vector2f((x + 0.5f) / kW, (y + 0.5f) / kH), &d);
            std::array<float, 3> c;
            if (d.y() >= 0.0f) {
                float t = std::pow(d.y(), 0.6f);
                c = {1.0f - 0.75f * t, 1.0f - 0.55f * t, 1.0f - 0.1f * t};
            } else {
                float t = std::min(1.0f, -d.y() * 4.0f);
                c = {0.9f - 0.6f * t, 0.85f - 0.6f * t, 0.8f - 0.6f * t};
            }
            // Soft area lights: smooth caps of ~31° (key) and ~21° (rim) radius. (They were
            // 18° and 12° at 3× the radiance, the same power: a light that small is reached
            // from inside milk behind glass mostly by rare phase-sampled exits through Mie's
            // forward peak, which refractive NEE cannot help; the larger caps cut the render
            // noise ~25 % at equal cost, bench_render --noise.)
            auto cap = [&](const Eigen::Vector3f& axis, float cos_radius) {
                float m = d.dot(axis);
                float e = (m - cos_radius) / (1.0f - cos_radius);
                return std::clamp(e * 3.0f, 0.0f, 1.0f);
            };
            float k = 8.1f * cap(key, std::cos(0.55f));
            float r = 2.7f * cap(rim, std::cos(0.36f));
            c[0] += k * 1.0f + r * 0.9f;
            c[1] += k * 0.95f + r * 0.95f;
            c[2] += k * 0.88f + r * 1.0f;
            for (int ch = 0; ch < 3; ++ch) {
                im.at(x, y, ch) = std::max(c[ch], 0.05f);
            }
        }
    }
    return std::move(LightProbe::create(im, ProbeMapping::kLatLong, "built-in sky")).value();
}

}  // namespace hdr::render
