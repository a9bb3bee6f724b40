// SPDX-License-Identifier: MIT
#include "hdr/render/renderer.h"

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "render/render_test_util.h"

namespace hdr::render {
namespace {

using test::expect_matches;

SlabResult slab(double a, double tau, double g, double n, int64_t spp = 200000, double view = 0.0) {
    SlabParams p;
    p.albedo = a;
    p.tau = tau;
    p.g = g;
    p.n_rel = n;
    p.spp = spp;
    p.view_deg = view;
    p.seed = 5;
    auto r = estimate_slab(p);
    EXPECT_TRUE(r.ok()) << r.error();
    return *r;
}

// van de Hulst 1980, "Multiple Light Scattering", Vol. 2, Table 35 (HG, g = 0.75), a = 0.9,
// b = 2, μ0 = 1: total reflectance 0.09739, total transmittance 0.66096.
TEST(Slab, VanDeHulstTable35) {
    SlabResult r = slab(0.9, 2.0, 0.75, 1.0);
    expect_matches(r.reflectance, r.reflectance_se, 0.09739, "R");
    expect_matches(r.transmittance, r.transmittance_se, 0.66096, "T");
}

// Adding-doubling (Prahl, Applied Optics 32:559, 1993), values from the `iad` program's test
// suite as recorded in scottprahl/iadpython tests/test_iadc.py and tests/test_ur1_uru.py:
// rt(n=1, a, b, g) -> UR1, UT1 (collimated normal incidence, totals incl. specular and
// unscattered light).
TEST(Slab, AddingDoublingIndexMatched) {
    SlabResult iso = slab(0.8, 1.0, 0.0, 1.0);  // test_iadc test_04_finite
    expect_matches(iso.reflectance, iso.reflectance_se, 0.21085, "R iso");
    expect_matches(iso.transmittance, iso.transmittance_se, 0.54140, "T iso");
    SlabResult an = slab(0.8, 1.0, 0.8, 1.0);  // test_iadc test_05_finite_anisotropic
    expect_matches(an.reflectance, an.reflectance_se, 0.03041, "R g=0.8");
    expect_matches(an.transmittance, an.transmittance_se, 0.76388, "T g=0.8");
    SlabResult thick = slab(0.8, 60.0, 0.0, 1.0, 100000);  // test_02_thick (b = 1e5)
    expect_matches(thick.reflectance, thick.reflectance_se, 0.28525, "R semi-infinite");
    EXPECT_LT(thick.transmittance, 1e-6);
}

// Not used as a reference: iadpython's test_ur1_uru test_02_sandwich (a = 0.5, b = 1, g = 0.9,
// n = 1.4: UR1 0.03859, UT1 0.54038) is computed with its default 4-point quadrature; our
// estimate (R 0.0397 ± 0.0005, T 0.5469 ± 0.0015 at 2e5 paths) differs by ~1 %, within that
// quadrature's error but not within 3 SE + 0.002. The Fresnel boundary is checked below by the
// exact absorbing-slab formulas (n = 1.33, 1.5) and by energy conservation with g up to 0.95.

TEST(Slab, PureAbsorberIsBeerLambertWithFresnel) {
    // No scattering: T = (1 − R0)² e^{−τ} / (1 − R0² e^{−2τ}), R = R0 + R0 (1 − R0)² e^{−2τ} /
    // (1 − R0² e^{−2τ}), R0 = ((n − 1)/(n + 1))², normal incidence; n = 1 gives e^{−τ}.
    for (double n : {1.0, 1.33, 1.5}) {
        double tau = 1.3;
        SlabResult r = slab(0.0, tau, 0.0, n, 50000);
        double r0 = (n - 1) * (n - 1) / ((n + 1) * (n + 1));
        double e = std::exp(-tau);
        double t_ref = (1 - r0) * (1 - r0) * e / (1 - r0 * r0 * e * e);
        double r_ref = r0 + r0 * (1 - r0) * (1 - r0) * e * e / (1 - r0 * r0 * e * e);
        expect_matches(r.transmittance, r.transmittance_se, t_ref, "T n=" + std::to_string(n));
        expect_matches(r.reflectance, r.reflectance_se, r_ref, "R n=" + std::to_string(n));
    }
    // Oblique view through an index-matched absorber: e^{−τ/μ}.
    SlabResult o = slab(0.0, 1.0, 0.0, 1.0, 20000, 60.0);
    expect_matches(o.transmittance, o.transmittance_se, std::exp(-2.0), "T oblique");
}

TEST(Slab, ConservativeSlabConservesEnergy) {
    // Albedo 1: R + T = 1 whatever g and the boundary (lost or invented energy would show
    // here). R and T come from independent path sets, so the bound combines their errors.
    for (double n : {1.0, 1.33, 1.5}) {
        for (double g : {0.0, 0.95}) {
            SlabResult r = slab(1.0, 2.0, g, n, 20000);
            double se = std::hypot(r.reflectance_se, r.transmittance_se);
            expect_matches(r.reflectance + r.transmittance,
                           se,
                           1.0,
                           "R + T, n " + std::to_string(n) + " g " + std::to_string(g));
        }
    }
}

TEST(Slab, LongPathsInADenseConservativeSlabAreNotCut) {
    // τ = 40, albedo 1, g = 0.9: transmitted paths take hundreds to thousands of events (as in
    // whole milk).
    // Roulette must not cut them (R + T = 1), and nothing caps the depth.
    SlabResult r = slab(1.0, 40.0, 0.9, 1.33, 4000);
    double se = std::hypot(r.reflectance_se, r.transmittance_se);
    expect_matches(r.reflectance + r.transmittance, se, 1.0, "R + T thick");
    EXPECT_GT(r.report.mean_depth(), 50.0);  // measured ≈ 88 (most light is reflected early)
}

// Similarity theory (σ_s (1 − g), isotropic; the --similarity approximation) against the exact
// HG transport, same estimator. Measured (seed 5): a diffusive milk-like slab, a = 0.9999,
// τ = 100, g = 0.9, n = 1.345: R 0.7807 ± 0.011 exact, 0.7815 ± 0.011 similarity, T 0.183 ±
// 0.006 vs 0.198 ± 0.007 (1e4 paths; at τ = 200, 2e4 paths: R 0.8409 vs 0.8408); the thin
// van de Hulst case (a = 0.9, τ = 2, g = 0.75): R 0.133 vs the exact 0.0974 (+37 %): the
// approximation is only for optically thick, high-albedo media.
TEST(Slab, SimilarityTheoryIsExactOnlyInTheDiffusiveLimit) {
    SlabParams p;
    p.albedo = 0.9999;
    p.tau = 100.0;
    p.g = 0.9;
    p.n_rel = 1.345;
    p.spp = 10000;
    p.seed = 5;
    auto exact = estimate_slab(p);
    p.similarity = true;
    auto approx = estimate_slab(p);
    ASSERT_TRUE(exact.ok() && approx.ok());
    EXPECT_NEAR(approx->reflectance,
                exact->reflectance,
                3.0 * std::hypot(exact->reflectance_se, approx->reflectance_se) + 0.01);
    EXPECT_LT(approx->report.mean_depth(), 0.3 * exact->report.mean_depth());
    SlabResult thin = slab(0.9, 2.0, 0.75, 1.0, 20000);
    p = SlabParams{};
    p.spp = 20000;
    p.similarity = true;
    auto thin_approx = estimate_slab(p);
    ASSERT_TRUE(thin_approx.ok());
    expect_matches(thin.reflectance, thin.reflectance_se, 0.09739, "R exact");
    EXPECT_GT(thin_approx->reflectance - 0.09739, 0.02);
}

TEST(Medium, SimilarityKeepsTheReducedScatteringAndAbsorption) {
    std::vector<double> mu = {-1.0, 0.0, 0.9, 1.0};
    std::vector<double> p = {0.1, 0.5, 4.0, 20.0};
    auto t = TabulatedPhase::from_cosines(mu, p);
    ASSERT_TRUE(t.ok());
    auto m = Medium::create_tabulated({450.0f, 650.0f}, {40.0f, 20.0f}, {0.01f, 0.02f}, {*t, *t});
    ASSERT_TRUE(m.ok());
    Medium s = m->similarity();
    EXPECT_FALSE(s.tabulated());
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_FLOAT_EQ(s.sigma_s()[i], m->sigma_s()[i] * (1.0f - m->g()[i]));
        EXPECT_FLOAT_EQ(s.sigma_a()[i], m->sigma_a()[i]);
        EXPECT_EQ(s.g()[i], 0.0f);
    }
    EXPECT_GT(m->g()[0], 0.5f);  // the table is forward-peaked, so σ_s shrinks a lot
}

TEST(Slab, RejectsBadParameters) {
    SlabParams p;
    p.albedo = 1.5;
    EXPECT_EQ(estimate_slab(p).error().code, ErrorCode::kInvalidArgument);
    p = SlabParams{};
    p.g = 1.0;
    EXPECT_FALSE(estimate_slab(p).ok());
    p = SlabParams{};
    p.spp = 0;
    EXPECT_FALSE(estimate_slab(p).ok());
}

Scene furnace_scene(ShapeKind kind, float ior) {
    Scene s;
    s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
    s.body.medium = std::make_shared<Medium>(Medium::grey(2.0f, 0.0f, 0.6f));
    s.body.ior = ior;
    s.body.shape.kind = kind;
    s.body.shape.radius = 1.0f;
    s.body.shape.half_extent = Eigen::Vector3f(1.0f, 0.8f, 0.6f);
    s.camera.eye = Eigen::Vector3f(0.5f, 1.0f, 4.0f);
    s.camera.target = Eigen::Vector3f::Zero();
    s.camera.vfov_deg = 35.0f;
    return s;
}

TEST(Render, WhiteFurnace) {
    // Albedo 1 in a uniform environment of radiance 1 renders 1 everywhere: every path's
    // spectral weight is exactly 1, so only the spectral-to-RGB step has variance.
    for (float ior : {1.0f, 1.5f}) {
        for (ShapeKind kind : {ShapeKind::kSphere, ShapeKind::kBox, ShapeKind::kCylinder}) {
            RenderParams p;
            p.width = 24;
            p.height = 24;
            p.spp = 64;
            auto r = render(furnace_scene(kind, ior), p);
            ASSERT_TRUE(r.ok()) << r.error();
            double sum[3] = {};
            for (int y = 0; y < p.height; ++y) {
                for (int x = 0; x < p.width; ++x) {
                    for (int c = 0; c < 3; ++c) {
                        sum[c] += r->image.at(x, y, c);
                    }
                }
            }
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(sum[c] / (p.width * p.height), 1.0, 0.01)
                    << "ior " << ior << " shape " << static_cast<int>(kind) << " channel " << c;
            }
            EXPECT_GT(r->report.mean_depth(), 0.5);
        }
    }
}

TEST(Render, WhiteFurnaceWithRefractiveNee) {
    // A dense conservative medium (paths of hundreds of events, many vertices within the
    // refractive-NEE reach of the cylinder's side and caps and the box's faces) behind n = 1.5:
    // NEE through the boundary plus phase sampling, MIS-weighted, must still give exactly 1
    // (a wrong Jacobian or MIS weight would show as lost or invented energy).
    for (ShapeKind kind : {ShapeKind::kCylinder, ShapeKind::kBox}) {
        Scene s = furnace_scene(kind, 1.5f);
        s.body.medium = std::make_shared<Medium>(Medium::grey(60.0f, 0.0f, 0.3f));
        RenderParams p;
        p.width = 10;
        p.height = 10;
        p.spp = 1024;  // NEE adds per-path variance: SE ≈ 0.003 here (measured over seeds)
        auto r = render(s, p);
        ASSERT_TRUE(r.ok());
        EXPECT_NEAR(test::sample_mean(r->image), 1.0, 0.01) << static_cast<int>(kind);
        EXPECT_GT(r->report.mean_depth(), 20.0);
    }
}

TEST(Render, DeterministicForSeedWhateverTheThreadCount) {
    Scene s = furnace_scene(ShapeKind::kSphere, 1.33f);
    s.body.medium = std::make_shared<Medium>(Medium::grey(3.0f, 0.3f, 0.5f));
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    RenderParams p;
    p.width = 20;
    p.height = 16;
    p.spp = 4;
    p.threads = 1;
    auto a = render(s, p);
    p.threads = 2;
    auto b = render(s, p);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->image.data().size(), b->image.data().size());
    for (size_t i = 0; i < a->image.data().size(); ++i) {
        ASSERT_EQ(a->image.data()[i], b->image.data()[i]) << i;
    }
    p.seed = 2;
    auto c = render(s, p);
    ASSERT_TRUE(c.ok());
    EXPECT_NE(a->image.data()[100], c->image.data()[100]);
}

TEST(Render, SplitSampleRangesCombineExactly) {
    Scene s = furnace_scene(ShapeKind::kBox, 1.0f);
    s.body.medium = std::make_shared<Medium>(Medium::grey(3.0f, 0.5f, 0.3f));
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    RenderParams p;
    p.width = 16;
    p.height = 12;
    p.spp = 6;
    auto whole = render(s, p);
    p.spp = 2;
    auto part1 = render(s, p);
    p.first_sample = 2;
    p.spp = 4;
    auto part2 = render(s, p);
    ASSERT_TRUE(whole.ok() && part1.ok() && part2.ok());
    EXPECT_EQ(*part2->image.metadata().get_double(kMetaSampleCount), 4.0);
    std::vector<Image> parts = {part1->image, part2->image};
    auto combined = combine_partial_renders(parts);
    ASSERT_TRUE(combined.ok()) << combined.error();
    EXPECT_EQ(*combined->metadata().get_double(kMetaSampleCount), 6.0);
    for (size_t i = 0; i < whole->image.data().size(); ++i) {
        ASSERT_NEAR(combined->data()[i],
                    whole->image.data()[i],
                    1e-5f * (1.0f + std::abs(whole->image.data()[i])))
            << i;
    }
}

TEST(Render, CombineRejectsPartsWithoutCounts) {
    Image a(4, 4, 3), b(4, 4, 3);
    a.metadata().set(kMetaSampleCount, "3");
    std::vector<Image> parts = {a, b};
    std::vector<std::string> names = {"a.exr", "b.exr"};
    auto r = combine_partial_renders(parts, names);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r.error().message.find("b.exr"), std::string::npos);
    b.metadata().set(kMetaSampleCount, "2");
    Image c(5, 4, 3);
    c.metadata().set(kMetaSampleCount, "2");
    parts = {a, c};
    EXPECT_EQ(combine_partial_renders(parts).error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(combine_partial_renders({}).error().code, ErrorCode::kInvalidArgument);
}

TEST(Render, CancelStopsEarly) {
    Scene s = furnace_scene(ShapeKind::kSphere, 1.5f);
    RenderParams p;
    p.width = 64;
    p.height = 64;
    p.spp = 4;
    std::atomic<bool> cancel{true};
    auto r = render(s, p, {}, &cancel);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->report.cancelled);
    EXPECT_EQ(r->report.paths, 0u);
}

TEST(Render, RejectsZeroSizesAndSamples) {
    Scene s = furnace_scene(ShapeKind::kSphere, 1.0f);
    RenderParams p;
    p.spp = 0;
    EXPECT_EQ(render(s, p).error().code, ErrorCode::kInvalidArgument);
    p = RenderParams{};
    p.width = 0;
    EXPECT_FALSE(render(s, p).ok());
    p = RenderParams{};
    s.environment.reset();
    EXPECT_FALSE(render(s, p).ok());
}

TEST(Render, ChromaticTabulatedPhaseInTheFurnace) {
    // Two different tabulated phase functions at 450 and 650 nm (mixed in between), chromatic
    // σ_s, albedo 1, dielectric boundary: still exactly 1 on average.
    std::vector<double> mu = {-1.0, -0.5, 0.0, 0.5, 0.9, 1.0};
    std::vector<double> p_blue = {1.0, 1.0, 1.2, 2.0, 6.0, 12.0};
    std::vector<double> p_red = {3.0, 1.0, 0.5, 0.5, 1.0, 2.0};
    std::vector<TabulatedPhase> tables = {*TabulatedPhase::from_cosines(mu, p_blue),
                                          *TabulatedPhase::from_cosines(mu, p_red)};
    auto m = Medium::create_tabulated({450.0f, 650.0f}, {6.0f, 3.0f}, {0.0f, 0.0f}, tables);
    ASSERT_TRUE(m.ok()) << m.error();
    Scene s = furnace_scene(ShapeKind::kCylinder, 1.4f);
    s.body.medium = std::make_shared<Medium>(*m);
    RenderParams p;
    p.width = 16;
    p.height = 16;
    p.spp = 64;
    auto r = render(s, p);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(test::sample_mean(r->image), 1.0, 0.01);
}

TEST(Render, ChromaticMediumStaysUnbiased) {
    // A chromatic, conservative medium (σ_t varies 4× across the spectrum, albedo 1) in the
    // furnace: the hero-wavelength weights must still give exactly 1 on average.
    Scene s = furnace_scene(ShapeKind::kSphere, 1.33f);
    auto m = Medium::create_hg(
        {400.0f, 550.0f, 700.0f}, {8.0f, 4.0f, 2.0f}, {0.0f, 0.0f, 0.0f}, {0.9f, 0.5f, 0.2f});
    ASSERT_TRUE(m.ok());
    s.body.medium = std::make_shared<Medium>(*m);
    RenderParams p;
    p.width = 16;
    p.height = 16;
    p.spp = 64;
    auto r = render(s, p);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(test::sample_mean(r->image), 1.0, 0.01);
}

}  // namespace
}  // namespace hdr::render

namespace hdr::render {
namespace {

using test::ChannelMeans;

ChannelMeans image_means(const Scene& s, const RenderParams& p, int seeds) {
    return test::image_means(s, p, seeds, 100);
}

TEST(Render, ChromaticMediumConvergesToSingleWavelengthRendering) {
    // σ_t varies 6× over the spectrum and the albedo with it (absorbing in the red, like a
    // dye), behind a dielectric boundary under the built-in sky: the hero-wavelength spectral
    // MIS estimate and plain single-wavelength rendering (each path one wavelength, its own
    // pdf) must agree, whether hero wavelengths are stratified over a pixel's samples or not.
    Scene s = furnace_scene(ShapeKind::kCylinder, 1.33f);
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    auto m = Medium::create_hg(
        {400.0f, 550.0f, 700.0f}, {24.0f, 10.0f, 4.0f}, {0.05f, 0.2f, 1.0f}, {0.8f, 0.6f, 0.3f});
    ASSERT_TRUE(m.ok());
    s.body.medium = std::make_shared<Medium>(*m);
    RenderParams p;
    p.width = 12;
    p.height = 12;
    p.spp = 48;
    ChannelMeans hero = image_means(s, p, 12);
    p.stratify_wavelengths = false;
    ChannelMeans random_hero = image_means(s, p, 12);
    p.stratify_wavelengths = true;
    p.single_wavelength = true;
    ChannelMeans single = image_means(s, p, 12);
    test::expect_same(hero, single, "spectral MIS", "single wavelength");
    test::expect_same(random_hero, single, "spectral MIS, random hero", "single wavelength");
}

TEST(Render, RefractiveNeeIsUnbiased) {
    // A dense medium behind a smooth n = 1.4 boundary under the built-in sky (small bright key
    // light): next-event estimation through the boundary (planar faces, cylinder side) and
    // phase sampling alone must converge to the same image.
    for (ShapeKind kind : {ShapeKind::kCylinder, ShapeKind::kBox}) {
        Scene s = furnace_scene(kind, 1.4f);
        s.environment = std::make_shared<LightProbe>(builtin_sky());
        s.body.medium = std::make_shared<Medium>(Medium::grey(150.0f, 1.5f, 0.3f));
        RenderParams p;
        p.width = 12;
        p.height = 12;
        p.spp = 64;
        p.refractive_nee = true;
        ChannelMeans on = image_means(s, p, 6);
        p.refractive_nee = false;
        ChannelMeans off = image_means(s, p, 6);
        const std::string shape = "shape " + std::to_string(static_cast<int>(kind));
        test::expect_same(on, off, shape + ": NEE", "phase sampling");
    }
}

}  // namespace
}  // namespace hdr::render
