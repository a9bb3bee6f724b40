// SPDX-License-Identifier: MIT
// Zero-variance-based (Dwivedi) guiding of the exact walk (RenderParams::guiding, issue #14
// target 1): the Dwivedi pdf and its sampling (guiding_impl.h), and with guiding on the
// slab estimator against van de Hulst's and adding-doubling's tables, energy conservation
// (furnace), and the rendered image against the default estimator's (refractive NEE's and the
// probe NEE's balance heuristic with the guided mixture).

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "hdr/render/renderer.h"

#include "../../libhdr/src/render/guiding_impl.h"
#include "render/render_test_util.h"

namespace hdr::render {
namespace {

TEST(Guiding, DwivediPdfIntegratesToOneAndItsSamplerInvertsTheCdf) {
    for (double alpha : {0.6, 0.9, 0.999, 0.9999}) {
        const double nu = detail::dwivedi_nu0(alpha);
        // Case's eigenvalue equation (isotropic): 1 = (α ν0 / 2) ln((ν0 + 1)/(ν0 − 1)); the
        // fit of eq. 67 is within 3e-4 of it over this range.
        EXPECT_NEAR(alpha * nu / 2.0 * detail::dwivedi_log(nu), 1.0, 1e-3) << alpha;
        const double lg = detail::dwivedi_log(nu);
        double integral = 0.0;
        constexpr int kN = 20000;
        for (int i = 0; i < kN; ++i) {
            const double mu = -1.0 + (i + 0.5) * 2.0 / kN;
            integral += detail::dwivedi_pdf(nu, lg, mu) * 2.0 / kN;
        }
        EXPECT_NEAR(integral, 1.0, 1e-6) << alpha;  // midpoint rule: 1e-8 at α = 0.6
        for (double xi : {0.0, 0.25, 0.5, 0.9}) {
            const double mu = detail::dwivedi_sample(nu, lg, xi);
            const double cdf = std::log((nu + 1.0) / (nu - mu)) / lg;
            EXPECT_NEAR(cdf, xi, 1e-9) << alpha << " " << xi;
        }
    }
    // Diffusion limit: ν0 → 1 / sqrt(3 (1 − α)).
    EXPECT_NEAR(detail::dwivedi_nu0(0.9999) * std::sqrt(3e-4), 1.0, 1e-3);
}

TEST(Guiding, NearestNormalIsTheClosestFace) {
    Shape c;
    c.kind = ShapeKind::kCylinder;
    c.radius = 1.0f;
    c.half_extent = Eigen::Vector3f(1.0f, 2.0f, 1.0f);
    EXPECT_EQ(detail::nearest_outward_normal(c, {0.0f, 1.9f, 0.0f}), Eigen::Vector3f::UnitY());
    EXPECT_EQ(detail::nearest_outward_normal(c, {0.0f, -1.9f, 0.2f}), -Eigen::Vector3f::UnitY());
    EXPECT_TRUE(
        detail::nearest_outward_normal(c, {0.0f, 0.0f, -0.9f}).isApprox(-Eigen::Vector3f::UnitZ()));
    Shape b;
    b.kind = ShapeKind::kBox;
    b.half_extent = Eigen::Vector3f(1.0f, 2.0f, 3.0f);
    EXPECT_EQ(detail::nearest_outward_normal(b, {-0.8f, 0.0f, 0.0f}), -Eigen::Vector3f::UnitX());
}

using test::expect_matches;

SlabResult guided_slab(
    double a, double tau, double g, double n, int64_t spp, double nu0, double dir = 0.5) {
    SlabParams p;
    p.albedo = a;
    p.tau = tau;
    p.g = g;
    p.n_rel = n;
    p.spp = spp;
    p.seed = 7;
    p.guiding.probability = 0.5;
    p.guiding.direction_probability = dir;
    p.guiding.nu0 = nu0;
    auto r = estimate_slab(p);
    EXPECT_TRUE(r.ok()) << r.error();
    return *r;
}

// The references of renderer_test.cpp (Slab.*): van de Hulst 1980 Table 35 and Prahl's
// adding-doubling, with guiding on: ν0 from the albedo (0) with half the guided vertices
// drawing Dwivedi's direction, the pure Dwivedi walk strongly guided (ν0 = 1.5), and
// distance-only guiding (ν0 = 10).
TEST(Guiding, SlabMatchesVanDeHulstAndAddingDoubling) {
    const double settings[3][2] = {{0.0, 0.5}, {1.5, 1.0}, {10.0, 0.0}};
    for (const auto& [nu0, dir] : settings) {
        const std::string at = " (nu0 " + std::to_string(nu0) + ", a " + std::to_string(dir) + ")";
        SlabResult v = guided_slab(0.9, 2.0, 0.75, 1.0, 60000, nu0, dir);
        expect_matches(v.reflectance, v.reflectance_se, 0.09739, "R vdH" + at);
        expect_matches(v.transmittance, v.transmittance_se, 0.66096, "T vdH" + at);
        SlabResult iso = guided_slab(0.8, 1.0, 0.0, 1.0, 60000, nu0, dir);
        expect_matches(iso.reflectance, iso.reflectance_se, 0.21085, "R iso" + at);
        expect_matches(iso.transmittance, iso.transmittance_se, 0.54140, "T iso" + at);
        SlabResult thick = guided_slab(0.8, 60.0, 0.0, 1.0, 40000, nu0, dir);
        expect_matches(thick.reflectance, thick.reflectance_se, 0.28525, "R semi-inf" + at);
        EXPECT_LT(thick.transmittance, 1e-5) << at;
    }
}

TEST(Guiding, ConservativeSlabWithFresnelConservesEnergy) {
    // Albedo 1 (furnace): R + T = 1 with Fresnel boundaries and a forward phase, where every
    // guided weight is a ratio of pdfs of very different shapes.
    for (double nu0 : {0.0, 2.0}) {
        for (double g : {0.0, 0.9}) {
            SlabResult r = guided_slab(1.0, 4.0, g, 1.33, 12000, nu0);
            expect_matches(r.reflectance + r.transmittance,
                           std::hypot(r.reflectance_se, r.transmittance_se),
                           1.0,
                           "R + T, g " + std::to_string(g) + " nu0 " + std::to_string(nu0));
        }
    }
}

// A chromatic medium behind a dielectric boundary (refractive NEE on) and index-matched (NEE to
// the probe): guided renders converge to the default's image, also with hero_after.
TEST(Guiding, RenderConvergesToTheDefault) {
    for (float ior : {1.33f, 1.0f}) {
        Scene s = test::chromatic_cylinder();
        s.body.ior = ior;
        RenderParams p;
        p.width = p.height = 10;
        p.spp = 32;
        const test::ChannelMeans base = test::image_means(s, p, 8, 200);
        RenderParams g = p;
        g.guiding.probability = 0.5;
        g.guiding.nu0 = 2.0;
        test::expect_same(test::image_means(s, g, 8, 200),
                          base,
                          ior == 1.0f ? "matched" : "n 1.33",
                          "the default's");
        g.guiding.nu0 = 0.0;
        g.hero_after = 2;
        test::expect_same(
            test::image_means(s, g, 8, 200), base, "nu0 auto, hero after 2", "the default's");
    }
}

TEST(Guiding, KeepsTheFurnaceWhite) {
    Scene s = test::chromatic_cylinder();
    s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
    s.body.medium = std::make_shared<Medium>(Medium::grey(20.0f, 0.0f, 0.5f));
    RenderParams p;
    p.width = p.height = 10;
    p.spp = 64;
    p.guiding.probability = 0.5;
    p.guiding.nu0 = 1.5;
    auto r = render(s, p);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(test::sample_mean(r->image), 1.0, 0.01);
}

TEST(Guiding, RejectsBadSettings) {
    RenderParams p;
    p.guiding.probability = 1.0;
    EXPECT_FALSE(p.validate().ok());
    p.guiding.probability = 0.5;
    p.guiding.direction_probability = 1.5;
    EXPECT_FALSE(p.validate().ok());
    p.guiding.direction_probability = 1.0;
    EXPECT_TRUE(p.validate().ok());
    p.guiding.probability = 0.5;
    p.guiding.nu0 = 1.0;
    EXPECT_FALSE(p.validate().ok());
    p.guiding.nu0 = 0.0;
    EXPECT_TRUE(p.validate().ok());
    p.zoned_similarity = 4.0;
    EXPECT_FALSE(p.validate().ok());
    SlabParams sp;
    sp.guiding.nu0 = -2.0;
    EXPECT_FALSE(sp.validate().ok());
}

}  // namespace
}  // namespace hdr::render
