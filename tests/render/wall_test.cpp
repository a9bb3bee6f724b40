// SPDX-License-Identifier: MIT
// The glass wall (Body::wall, issue #14 "a real glass"): its geometry crossing by crossing, and
// the exact renderer with nested dielectrics (air/glass, glass/medium, the free surface)
// against a white furnace, the furnace's bound on an absorbing medium, refractive NEE through
// the free surface against phase sampling alone, and the reflectance of glass on a medium
// against the stacked-Fresnel sum of its two interfaces.

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/render/renderer.h"

#include "render/refraction_impl.h"
#include "render/render_test_util.h"

namespace hdr::render {
namespace {

using Vec3 = Eigen::Vector3f;

// A tumbler: milk 20 mm across and 20 mm deep (y in [0, 20]) in a glass of wall 2 mm, base
// 3 mm and rim 5 mm (hull radius 12, y in [−3, 25]).
Body tumbler(const Medium& m = Medium::grey(0.3f, 0.0f, 0.6f)) {
    Body b;
    b.shape.kind = ShapeKind::kCylinder;
    b.shape.center = Vec3(0.0f, 10.0f, 0.0f);
    b.shape.radius = 10.0f;
    b.shape.half_extent = Vec3(10.0f, 10.0f, 10.0f);
    b.medium = std::make_shared<Medium>(m);
    b.ior = 1.345f;
    GlassWall w;
    w.thickness = 2.0f;
    w.base = 3.0f;
    w.rim = 5.0f;
    w.ior = 1.5f;
    b.wall = w;
    return b;
}

struct Event {
    Vec3 at;
    Vec3 normal;
    Region to;
};

// The straight line o + t d through the body, crossing by crossing, from the region of o.
std::vector<Event> walk(const Body& b, Vec3 o, const Vec3& d) {
    std::vector<Event> out;
    Region r = b.region_at(o);
    Crossing c;
    while (out.size() < 12 && b.next_crossing(o, d, r, 1e-4f, &c)) {
        o += c.t * d;
        out.push_back({o, c.normal, c.to});
        r = c.to;
    }
    return out;
}

void expect_walk(const Body& b,
                 const Vec3& o,
                 const Vec3& d,
                 const std::vector<Event>& want,
                 const std::string& what) {
    const std::vector<Event> got = walk(b, o, d.normalized());
    ASSERT_EQ(got.size(), want.size()) << what;
    for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_LT((got[i].at - want[i].at).norm(), 2e-4f)
            << what << " crossing " << i << " at " << got[i].at.transpose();
        EXPECT_NEAR(std::abs(got[i].normal.dot(want[i].normal)), 1.0f, 1e-5f)
            << what << " crossing " << i << " normal " << got[i].normal.transpose();
        EXPECT_EQ(static_cast<int>(got[i].to), static_cast<int>(want[i].to))
            << what << " crossing " << i;
    }
}

TEST(GlassWall, RegionsOfATumbler) {
    const Body b = tumbler();
    EXPECT_EQ(b.region_at(Vec3(0, 10, 0)), Region::kBody);
    EXPECT_EQ(b.region_at(Vec3(9.9f, 0.1f, 0)), Region::kBody);
    EXPECT_EQ(b.region_at(Vec3(11, 10, 0)), Region::kWall);    // side wall
    EXPECT_EQ(b.region_at(Vec3(0, -1, 0)), Region::kWall);     // base
    EXPECT_EQ(b.region_at(Vec3(0, 22, 0)), Region::kOutside);  // the glass's empty upper part
    EXPECT_EQ(b.region_at(Vec3(0, 24.9f, 8)), Region::kOutside);
    EXPECT_EQ(b.region_at(Vec3(0, 24.9f, 11)), Region::kWall);  // just below the rim
    EXPECT_EQ(b.region_at(Vec3(11, 25.1f, 0)), Region::kOutside);
    EXPECT_EQ(b.region_at(Vec3(12.1f, 10, 0)), Region::kOutside);
    EXPECT_EQ(b.index(Region::kWall), 1.5f);
    EXPECT_EQ(b.index(Region::kBody), 1.345f);
    EXPECT_EQ(b.index(Region::kOutside), 1.0f);
}

TEST(GlassWall, CrossingsOfRaysThroughATumbler) {
    const Body b = tumbler();
    const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY();
    // Through the milk: air/glass, glass/milk (the body's side and the cavity's coincide: one
    // crossing), milk/glass, glass/air.
    expect_walk(b,
                Vec3(-50, 10, 0),
                x,
                {{Vec3(-12, 10, 0), x, Region::kWall},
                 {Vec3(-10, 10, 0), x, Region::kBody},
                 {Vec3(10, 10, 0), x, Region::kWall},
                 {Vec3(12, 10, 0), x, Region::kOutside}},
                "through the milk");
    // Above the milk, below the rim: through both walls and the air between.
    expect_walk(b,
                Vec3(-50, 22, 0),
                x,
                {{Vec3(-12, 22, 0), x, Region::kWall},
                 {Vec3(-10, 22, 0), x, Region::kOutside},
                 {Vec3(10, 22, 0), x, Region::kWall},
                 {Vec3(12, 22, 0), x, Region::kOutside}},
                "above the milk");
    // Down the axis: the free surface, the base (body bottom = cavity bottom), the table side.
    expect_walk(b,
                Vec3(0, 50, 0),
                -y,
                {{Vec3(0, 20, 0), y, Region::kBody},
                 {Vec3(0, 0, 0), y, Region::kWall},
                 {Vec3(0, -3, 0), y, Region::kOutside}},
                "down the axis");
    // Down inside the wall: the rim, then the base's underside.
    expect_walk(b,
                Vec3(11, 50, 0),
                -y,
                {{Vec3(11, 25, 0), y, Region::kWall}, {Vec3(11, -3, 0), y, Region::kOutside}},
                "down the wall");
    // Slanted through the opening into the free surface, out through the side wall.
    expect_walk(b,
                Vec3(0, 40, 0),
                Vec3(1, -3, 0),
                {{Vec3(20.0f / 3.0f, 20, 0), y, Region::kBody},
                 {Vec3(10, 10, 0), x, Region::kWall},
                 {Vec3(12, 4, 0), x, Region::kOutside}},
                "through the free surface");
    // Slanted through the opening onto the inner wall above the milk.
    expect_walk(b,
                Vec3(0, 30, 0),
                Vec3(1, -0.9f, 0),
                {{Vec3(10, 21, 0), x, Region::kWall}, {Vec3(12, 19.2f, 0), x, Region::kOutside}},
                "onto the inner wall");
    // A tank (box body): the hull grows by the wall sideways and by the base downwards.
    Body tank = tumbler();
    tank.shape.kind = ShapeKind::kBox;
    expect_walk(tank,
                Vec3(5, 10, -50),
                Vec3::UnitZ(),
                {{Vec3(5, 10, -12), Vec3::UnitZ(), Region::kWall},
                 {Vec3(5, 10, -10), Vec3::UnitZ(), Region::kBody},
                 {Vec3(5, 10, 10), Vec3::UnitZ(), Region::kWall},
                 {Vec3(5, 10, 12), Vec3::UnitZ(), Region::kOutside}},
                "through the tank");
}

TEST(GlassWall, SceneValidation) {
    Scene s;
    s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
    s.body = tumbler();
    s.camera.eye = Vec3(0, 30, 80);
    s.camera.target = Vec3(0, 10, 0);
    EXPECT_TRUE(s.validate().ok());
    Floor table;
    table.y = -2.0f;  // above the base's underside (y = −3)
    table.half_size = 100.0f;
    s.floor = table;
    auto r = s.validate();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("below the table top"), std::string::npos) << r.error();
    s.floor.reset();
    s.body.wall->thickness = 0.0f;
    EXPECT_FALSE(s.validate().ok());
    s.body = tumbler();
    s.body.wall->ior = -1.0f;
    EXPECT_FALSE(s.validate().ok());
    s.body = tumbler();
    s.body.shape.kind = ShapeKind::kSphere;
    r = s.validate();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cylinder"), std::string::npos) << r.error();
    // The built-in milk glass with a wall stands on its table, the milk raised by the base.
    Scene g = make_builtin_scene(SceneKind::kMilkGlass,
                                 std::make_shared<Medium>(Medium::grey(1.0f, 0.0f, 0.5f)),
                                 1.345f,
                                 s.environment,
                                 1.0f,
                                 GlassWall{});
    EXPECT_TRUE(g.validate().ok()) << g.validate().error();
    const Shape hull = g.body.wall_hull();
    EXPECT_NEAR(hull.center.y() - hull.half_extent.y(), g.floor->y, 0.1f);
    EXPECT_NEAR(g.body.shape.center.y() - g.body.shape.half_extent.y(), GlassWall{}.base, 0.1f);
}

// A scene in the uniform environment of radiance 1, no table, seeing the whole tumbler.
Scene furnace(const Medium& m, bool wall) {
    Scene s;
    s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
    s.body = tumbler(m);
    if (!wall) {
        s.body.wall.reset();
    }
    s.camera.eye = Vec3(0, 35, 60);
    s.camera.target = Vec3(0, 11, 0);
    s.camera.vfov_deg = 32.0f;
    return s;
}

struct PixelStats {
    double mean = 0.0;        // over pixels and channels
    double mean_se = 0.0;     // its standard error (from the pixels' variance estimates)
    double max_excess = 0.0;  // max over pixels and channels of |v − 1| / (5 se + 0.02)
    double max_above = 0.0;   // the same of v − 1 (excess above the furnace only)
    double glass_mean = 0.0;  // mean over pixels whose value differs from 1 by > 1e-3
    int glass_pixels = 0;
};

PixelStats furnace_stats(const Scene& s, int side, int spp, uint64_t seed = 1) {
    RenderParams p;
    p.width = side;
    p.height = side;
    p.spp = spp;
    p.seed = seed;
    p.variance = true;
    auto r = render(s, p);
    EXPECT_TRUE(r.ok()) << r.error();
    PixelStats st;
    if (!r.ok()) {
        return st;
    }
    const auto& v = r->image.data();
    const auto& var = r->variance.data();
    for (size_t i = 0; i < v.size(); ++i) {
        st.mean += v[i];
        st.mean_se += var[i];
        const double bound = 5.0 * std::sqrt(var[i]) + 0.02;
        st.max_excess = std::max(st.max_excess, std::abs(v[i] - 1.0) / bound);
        st.max_above = std::max(st.max_above, (v[i] - 1.0) / bound);
        if (std::abs(v[i] - 1.0) > 1e-3) {
            st.glass_mean += v[i];
            ++st.glass_pixels;
        }
    }
    st.mean /= v.size();
    st.mean_se = std::sqrt(st.mean_se) / v.size();
    if (st.glass_pixels > 0) {
        st.glass_mean /= st.glass_pixels;
    }
    return st;
}

TEST(GlassWall, WhiteFurnace) {
    // Albedo 1, clear glass, radiance 1 all round: every pixel is 1 within its noise, with the
    // wall and without, in a thin medium (few events: the glass's Fresnel and total internal
    // reflection paths dominate: light from the milk meeting the side wall at more than 48°
    // refracts into the glass beyond its 41.8° critical angle and is totally reflected at the
    // outer surface) and a dense one (hundreds of events, many vertices within
    // refractive NEE's reach of the free surface, whose connections must see the rim).
    for (float sigma_s : {0.3f, 20.0f}) {
        for (bool wall : {false, true}) {
            const PixelStats st =
                furnace_stats(furnace(Medium::grey(sigma_s, 0.0f, 0.6f), wall), 16, 128);
            const std::string what =
                "sigma_s " + std::to_string(sigma_s) + (wall ? " with" : " without") + " wall";
            // One render's mean has an SE of 0.0013-0.0036 here (over 12 seeds, each case's
            // mean was within 1.4 of its SE of 1).
            EXPECT_NEAR(st.mean, 1.0, 4.0 * st.mean_se + 5e-4) << what << ", SE " << st.mean_se;
            EXPECT_LE(st.max_excess, 1.0) << what;
        }
    }
}

TEST(GlassWall, AbsorbingMediumStaysBelowTheFurnace) {
    // The same tumbler with albedo 0.8: the glass pixels lose energy (their mean clearly below
    // 1), and none rises above 1 beyond its noise; the environment around is still 1.
    const PixelStats st = furnace_stats(furnace(Medium::grey(4.0f, 1.0f, 0.6f), true), 16, 64);
    EXPECT_LE(st.max_above, 1.0);
    EXPECT_GT(st.glass_pixels, 40);
    EXPECT_LT(st.glass_mean, 0.9);
    EXPECT_GT(st.glass_mean, 0.2);
}

using test::ChannelMeans;

ChannelMeans image_means(const Scene& s, const RenderParams& p, int seeds) {
    return test::image_means(s, p, seeds, 100);
}

TEST(GlassWall, RefractiveNeeThroughTheFreeSurfaceIsUnbiased) {
    // Under the built-in sky (small bright lights), seen from above so the free surface fills
    // much of the view: refractive NEE (on only for vertices nearest the free surface, and
    // blocked where the rim is in the way) and phase sampling alone give the same image.
    Scene s = furnace(Medium::grey(30.0f, 0.3f, 0.3f), true);
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    s.camera.eye = Vec3(0, 70, 35);
    s.camera.target = Vec3(0, 12, 0);
    RenderParams p;
    p.width = 12;
    p.height = 12;
    p.spp = 64;
    ChannelMeans on = image_means(s, p, 10);
    p.refractive_nee = false;
    ChannelMeans off = image_means(s, p, 10);
    for (int c = 0; c < 3; ++c) {
        double tol = 4.0 * std::hypot(on.se[c], off.se[c]) + 1e-3 * off.mean[c];
        EXPECT_NEAR(on.mean[c], off.mean[c], tol)
            << "channel " << c << ": NEE " << on.mean[c] << " ± " << on.se[c] << ", phase sampling "
            << off.mean[c] << " ± " << off.se[c];
    }
}

// Radiance 1 on the hemisphere z > 0, 0 on z < 0 (a lat-long map).
std::shared_ptr<LightProbe> half_sky() {
    Image im(128, 64, 3);
    for (int y = 0; y < 64; ++y) {
        for (int x = 0; x < 128; ++x) {
            Vec3 d;
            image_to_direction(
                ProbeMapping::kLatLong, Eigen::Vector2f((x + 0.5f) / 128, (y + 0.5f) / 64), &d);
            for (int c = 0; c < 3; ++c) {
                im.at(x, y, c) = d.z() > 0.0f ? 1.0f : 0.0f;
            }
        }
    }
    return std::make_shared<LightProbe>(
        std::move(LightProbe::create(im, ProbeMapping::kLatLong, "half sky")).value());
}

TEST(GlassWall, GlassOnAMediumReflectsTheStackedFresnelSum) {
    // A tank of a non-scattering, strongly absorbing medium (n = 1.345, e^-100 across) behind
    // its 2 mm front wall, seen at incidence θ through a narrow camera, with light only from
    // the half of the sky that the specular reflection sees: the image is the reflectance of
    // the stack air/glass/medium with its multiple reflections in the glass (incoherent),
    // R = R1 + (1 − R1)² R2 / (1 − R1 R2), R1 = F(θ; 1.5), R2 = F(θ_glass; 1.345 / 1.5).
    // Without the wall: F(θ; 1.345).
    constexpr double kPi = std::numbers::pi;
    for (bool wall : {true, false}) {
        for (double deg : {0.0, 45.0, 70.0, 80.0}) {
            Scene s;
            s.environment = half_sky();
            s.body = tumbler(Medium::grey(0.0f, 5.0f, 0.0f));
            s.body.shape.kind = ShapeKind::kBox;
            if (!wall) {
                s.body.wall.reset();
            }
            const double th = deg * kPi / 180.0;
            const Vec3 target(0.0f, 10.0f, wall ? 12.0f : 10.0f);
            s.camera.target = target;
            s.camera.eye = target + 100.0f * Vec3(-std::sin(th), 0.0f, std::cos(th));
            s.camera.vfov_deg = 0.5f;
            RenderParams p;
            p.width = 4;
            p.height = 4;
            p.spp = 4096;
            p.variance = true;
            auto r = render(s, p);
            ASSERT_TRUE(r.ok()) << r.error();
            double sum = 0.0, var = 0.0;
            for (size_t i = 0; i < r->image.data().size(); ++i) {
                sum += r->image.data()[i];
                var += r->variance.data()[i];
            }
            const double n = r->image.data().size();
            const double est = sum / n, se = std::sqrt(var) / n;
            float cos_t;
            const float cos_i = static_cast<float>(std::cos(th));
            double want;
            if (wall) {
                const double r1 = detail::fresnel_dielectric(cos_i, 1.5f, &cos_t);
                float cos_m;
                const double r2 = detail::fresnel_dielectric(cos_t, 1.345f / 1.5f, &cos_m);
                want = r1 + (1.0 - r1) * (1.0 - r1) * r2 / (1.0 - r1 * r2);
            } else {
                want = detail::fresnel_dielectric(cos_i, 1.345f, &cos_t);
            }
            EXPECT_NEAR(est, want, 4.0 * se + 2e-3 * want)
                << (wall ? "glass on the medium" : "bare medium") << " at " << deg
                << " deg: " << est << " ± " << se;
        }
    }
}

}  // namespace
}  // namespace hdr::render
