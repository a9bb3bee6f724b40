// SPDX-License-Identifier: MIT
// Zoned similarity (RenderParams::zoned_similarity, SlabParams::zoned_similarity): the depth
// below the surface and the deep zone's shape for each shape kind; D → ∞ is the exact
// estimator (the same numbers), D = 0 plain similarity; zones of one medium change nothing
// (the piecewise free flight is exact); NEE through the boundary from either zone keeps the
// furnace at 1; a thick slab's R within the README table's bound.

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/rng.h"
#include "hdr/render/renderer.h"

#include "../../libhdr/src/render/zoned_impl.h"

namespace hdr::render {
namespace {

constexpr double kInfDepth = std::numeric_limits<double>::infinity();

TEST(Zoned, DepthBelowSurfaceAndDeepZonePerShape) {
    std::vector<Shape> shapes(4);
    shapes[0].kind = ShapeKind::kSphere;
    shapes[0].radius = 1.5f;
    shapes[1].kind = ShapeKind::kBox;
    shapes[1].half_extent = Eigen::Vector3f(1.0f, 0.6f, 0.8f);
    shapes[2].kind = ShapeKind::kCylinder;
    shapes[2].radius = 0.9f;
    shapes[2].half_extent = Eigen::Vector3f(1.0f, 1.2f, 1.0f);
    shapes[3].kind = ShapeKind::kSlab;
    shapes[3].half_extent = Eigen::Vector3f(1.0f, 0.7f, 1.0f);
    for (Shape& s : shapes) {
        s.center = Eigen::Vector3f(0.3f, -0.2f, 0.1f);
    }
    Rng rng(7, 0);
    for (const Shape& s : shapes) {
        const int kind = static_cast<int>(s.kind);
        for (float d : {0.0f, 0.2f, 0.5f}) {
            auto inner = detail::inset_shape(s, d);
            ASSERT_TRUE(inner.has_value()) << kind << " " << d;
            int inside = 0;
            for (int i = 0; i < 4000; ++i) {
                const Eigen::Vector3f x =
                    s.center + Eigen::Vector3f(3.2f * rng.uniform_float() - 1.6f,
                                               3.2f * rng.uniform_float() - 1.6f,
                                               3.2f * rng.uniform_float() - 1.6f);
                const float depth = detail::depth_below_surface(s, x);
                // Inside exactly when the depth is positive; in the deep zone when it is > d.
                if (std::abs(depth) > 1e-5f) {
                    ASSERT_EQ(s.contains(x), depth > 0.0f) << kind;
                }
                if (std::abs(depth - d) > 1e-5f) {
                    ASSERT_EQ(inner->contains(x), depth > d) << kind << " " << d;
                }
                inside += depth > d;
            }
            EXPECT_GT(inside, 5) << kind << " " << d;
        }
        // The distance along a ray from a point to the boundary is at least its depth, and
        // equals it along the nearest face's normal (here checked for the face below).
        const Eigen::Vector3f x = s.center + Eigen::Vector3f(0.05f, -0.1f, 0.02f);
        float t0, t1;
        Eigen::Vector3f n0, n1;
        const float depth = detail::depth_below_surface(s, x);
        for (int i = 0; i < 200; ++i) {
            const float z = 2.0f * rng.uniform_float() - 1.0f;
            const float phi = 6.2831853f * rng.uniform_float();
            const float r = std::sqrt(1.0f - z * z);
            const Eigen::Vector3f w(r * std::cos(phi), z, r * std::sin(phi));
            ASSERT_TRUE(s.intersect(x, w, &t0, &t1, &n0, &n1));
            EXPECT_GE(t1, depth - 1e-5f) << kind;
        }
        // Nothing is deeper than the half size: no deep zone (the exact medium everywhere).
        EXPECT_FALSE(detail::inset_shape(s, 1.6f).has_value()) << kind;
    }
    EXPECT_NEAR(detail::depth_below_surface(shapes[0], shapes[0].center), 1.5f, 1e-6f);
    EXPECT_NEAR(detail::depth_below_surface(shapes[1], shapes[1].center), 0.6f, 1e-6f);
    EXPECT_NEAR(detail::depth_below_surface(shapes[2], shapes[2].center), 0.9f, 1e-6f);
    EXPECT_NEAR(detail::depth_below_surface(shapes[3], shapes[3].center), 0.7f, 1e-6f);
}

TEST(Zoned, TransportMeanFreePathIsTheLongestOverTheGrid) {
    auto m = Medium::create_hg({450, 650}, {40, 20}, {0.1f, 0.5f}, {0.9f, 0.8f});
    ASSERT_TRUE(m.ok());
    // 1 / (40 · 0.1 + 0.1) = 0.2439, 1 / (20 · 0.2 + 0.5) = 0.2222.
    EXPECT_NEAR(m->max_transport_mean_free_path(), 1.0 / 4.1, 1e-6);
}

SlabParams thick_slab() {
    SlabParams p;
    p.albedo = 0.999;
    p.tau = 100.0;
    p.g = 0.92;
    p.n_rel = 1.345;
    p.spp = 3000;
    p.seed = 5;
    return p;
}

TEST(Zoned, InfiniteDepthIsTheExactEstimator) {
    SlabParams p = thick_slab();
    auto exact = estimate_slab(p);
    ASSERT_TRUE(exact.ok());
    // ℓ* = 1 / (0.999 · 0.08 + 0.001) = 12.4: half the slab is 4.0 ℓ*.
    for (double d : {kInfDepth, 4.1}) {
        p.zoned_similarity = d;
        auto z = estimate_slab(p);
        ASSERT_TRUE(z.ok());
        EXPECT_EQ(z->reflectance, exact->reflectance) << d;
        EXPECT_EQ(z->transmittance, exact->transmittance) << d;
        EXPECT_EQ(z->report.vertices, exact->report.vertices) << d;
    }
    p.zoned_similarity = 1.0;  // a deep zone: fewer events per path
    auto z = estimate_slab(p);
    ASSERT_TRUE(z.ok());
    EXPECT_LT(z->report.mean_depth(), 0.6 * exact->report.mean_depth());
}

TEST(Zoned, ZeroDepthIsPlainSimilarity) {
    SlabParams p = thick_slab();
    p.similarity = true;
    auto sim = estimate_slab(p);
    ASSERT_TRUE(sim.ok());
    p.similarity = false;
    p.zoned_similarity = 0.0;
    auto z = estimate_slab(p);
    ASSERT_TRUE(z.ok());
    EXPECT_NEAR(z->reflectance,
                sim->reflectance,
                3 * std::hypot(z->reflectance_se, sim->reflectance_se) + 1e-6);
    EXPECT_NEAR(z->transmittance,
                sim->transmittance,
                3 * std::hypot(z->transmittance_se, sim->transmittance_se) + 1e-6);
    EXPECT_NEAR(z->report.mean_depth(), sim->report.mean_depth(), 0.05 * sim->report.mean_depth());
}

TEST(Zoned, ThickSlabWithinTheTableBound) {
    // The README table's bound at the default depth (kDefaultZonedDepth): |ΔR| within 1 %
    // (plus the difference's 3 standard errors); exact and zoned paths share their random
    // numbers until they first enter the deep zone.
    SlabParams p = thick_slab();
    p.tau = 300.0;  // 12 ℓ* on each side of the middle: a deep zone 8 ℓ* thick at D = 4
    p.spp = 8000;
    auto exact = estimate_slab(p);
    ASSERT_TRUE(exact.ok());
    p.zoned_similarity = kDefaultZonedDepth;
    auto z = estimate_slab(p);
    ASSERT_TRUE(z.ok());
    EXPECT_LE(std::abs(z->reflectance - exact->reflectance),
              0.01 * exact->reflectance + 3 * std::hypot(z->reflectance_se, exact->reflectance_se))
        << z->reflectance << " vs " << exact->reflectance;
    EXPECT_LT(z->report.mean_depth(), exact->report.mean_depth());
    // Plain similarity misses it (the thin exact layer is what the zones keep).
    p.zoned_similarity.reset();
    p.similarity = true;
    p.tau = 10.0;
    auto sim = estimate_slab(p);
    p.similarity = false;
    auto exact10 = estimate_slab(p);
    ASSERT_TRUE(sim.ok() && exact10.ok());
    EXPECT_GT(std::abs(sim->reflectance / exact10->reflectance - 1), 0.05);
}

TEST(Zoned, RejectsBadDepths) {
    SlabParams p = thick_slab();
    p.zoned_similarity = -1.0;
    EXPECT_FALSE(estimate_slab(p).ok());
    p.zoned_similarity = std::nan("");
    EXPECT_FALSE(estimate_slab(p).ok());
    p.zoned_similarity = 1.0;
    p.similarity = true;
    EXPECT_FALSE(estimate_slab(p).ok());
    RenderParams r;
    r.zoned_similarity = -0.5;
    EXPECT_FALSE(r.validate().ok());
    r.zoned_similarity = 0.0;
    EXPECT_TRUE(r.validate().ok());
}

Scene zoned_scene(ShapeKind kind, float ior, std::shared_ptr<const Medium> medium) {
    Scene s;
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    s.body.medium = std::move(medium);
    s.body.ior = ior;
    s.body.shape.kind = kind;
    s.body.shape.radius = 1.0f;
    s.body.shape.half_extent = Eigen::Vector3f(1.0f, 0.8f, 0.6f);
    s.camera.eye = Eigen::Vector3f(0.5f, 1.0f, 4.0f);
    s.camera.target = Eigen::Vector3f::Zero();
    s.camera.vfov_deg = 35.0f;
    return s;
}

double image_mean(const Image& im) {
    double s = 0;
    for (float v : im.data()) {
        s += v;
    }
    return s / im.data().size();
}

TEST(Zoned, RenderWithInfiniteDepthIsBitIdentical) {
    auto m = std::make_shared<const Medium>(Medium::grey(6.0f, 0.3f, 0.7f));
    Scene s = zoned_scene(ShapeKind::kCylinder, 1.33f, m);
    RenderParams p;
    p.width = p.height = 12;
    p.spp = 4;
    auto exact = render(s, p);
    p.zoned_similarity = kInfDepth;
    auto z = render(s, p);
    ASSERT_TRUE(exact.ok() && z.ok());
    ASSERT_EQ(exact->image.data().size(), z->image.data().size());
    for (size_t i = 0; i < z->image.data().size(); ++i) {
        ASSERT_EQ(exact->image.data()[i], z->image.data()[i]) << i;
    }
}

TEST(Zoned, ZonesOfOneMediumChangeNothing) {
    // An isotropic chromatic medium is its own similarity medium, so the zoned medium is the
    // exact one: the piecewise flights (exact, deep, exact pieces, each wavelength with its own
    // optical depth) and the zoned transmittance of NEE must reproduce the exact image.
    auto m = Medium::create_hg({400, 550, 700}, {9, 5, 3}, {0.2f, 0.4f, 0.9f}, {0, 0, 0});
    ASSERT_TRUE(m.ok());
    auto medium = std::make_shared<const Medium>(std::move(*m));
    for (ShapeKind kind : {ShapeKind::kSphere, ShapeKind::kBox, ShapeKind::kCylinder}) {
        Scene s = zoned_scene(kind, 1.4f, medium);
        RenderParams p;
        p.width = p.height = 12;
        p.spp = 32;
        auto exact = render(s, p);
        p.zoned_similarity = 1.0;  // ℓ* = 1 / 3.9: the deep zone starts 0.26 inside
        auto z = render(s, p);
        ASSERT_TRUE(exact.ok() && z.ok());
        // The same random numbers (one per flight either way): the images differ only where
        // float rounding of the pieces' sums moved an event, far below the noise.
        const double a = image_mean(exact->image), b = image_mean(z->image);
        EXPECT_NEAR(b, a, 0.003 * a) << static_cast<int>(kind);
        EXPECT_NEAR(static_cast<double>(z->report.vertices),
                    static_cast<double>(exact->report.vertices),
                    0.003 * exact->report.vertices)
            << static_cast<int>(kind);
    }
}

TEST(Zoned, FurnaceStaysWhiteWithNeeFromBothZones) {
    // Albedo 1 in a uniform environment renders 1 whatever the medium, here with refractive
    // NEE through the boundary from vertices in the exact zone and (ℓ* = 1/42, D = 2: the
    // deep zone starts 0.048 inside, within NEE's reach of 8/60 = 0.13) in the deep zone, with
    // their zone's phase and the zoned transmittance: a wrong MIS weight or transmittance
    // would show as lost or invented energy.
    auto m = std::make_shared<const Medium>(Medium::grey(60.0f, 0.0f, 0.3f));
    // The cylinder: planar caps and the curved side (the box's faces are planes as the caps).
    for (ShapeKind kind : {ShapeKind::kCylinder}) {
        Scene s = zoned_scene(kind, 1.5f, m);
        s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
        RenderParams p;
        p.width = p.height = 10;
        p.spp = 1024;
        p.zoned_similarity = 2.0;
        auto r = render(s, p);
        ASSERT_TRUE(r.ok());
        EXPECT_NEAR(image_mean(r->image), 1.0, 0.01) << static_cast<int>(kind);
        EXPECT_GT(r->report.mean_depth(), 10.0);
    }
}

}  // namespace
}  // namespace hdr::render
