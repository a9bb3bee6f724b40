// SPDX-License-Identifier: MIT
// The exact estimator's efficiency options (issue #14, target 1): RenderParams::hero_after
// (spectral MIS on the first k events, the hero wavelength alone after) and
// RenderParams::depth_window (roulette and splitting on β e^{−σ_tr z}) must converge to the
// default estimator's image, in a chromatic medium behind a dielectric boundary under the
// built-in sky, and in the white furnace.

#include <memory>

#include <gtest/gtest.h>

#include "hdr/render/renderer.h"

#include "render/render_test_util.h"

namespace hdr::render {
namespace {

using test::ChannelMeans;

ChannelMeans image_means(const Scene& s, const RenderParams& p, int seeds) {
    return test::image_means(s, p, seeds, 200);
}

TEST(ExactEfficiency, HeroAfterAndDepthWindowConvergeToTheDefault) {
    const Scene s = test::chromatic_cylinder();
    RenderParams p;
    p.width = p.height = 12;
    p.spp = 48;
    const ChannelMeans base = image_means(s, p, 10);
    for (int64_t k : {0, 3}) {
        RenderParams h = p;
        h.hero_after = k;
        test::expect_same(
            image_means(s, h, 10), base, k == 0 ? "hero after 0" : "hero after 3", "the default's");
    }
    RenderParams w = p;
    w.depth_window = true;
    test::expect_same(image_means(s, w, 10), base, "depth window", "the default's");
}

TEST(ExactEfficiency, HeroAfterKeepsTheFurnaceWhite) {
    // Albedo 1 in a uniform environment: every path's weight is 1 whatever its wavelengths,
    // so the hero-only switch must leave exactly 1 (a wrong kN factor of the hero-only
    // weights would scale it by 4 or 1/4). (The depth window needs absorption, σ_tr > 0: the
    // test above covers it.)
    Scene s = test::chromatic_cylinder();
    s.environment = std::make_shared<LightProbe>(LightProbe::constant({1.0f, 1.0f, 1.0f}));
    s.body.medium = std::make_shared<Medium>(Medium::grey(20.0f, 0.0f, 0.5f));
    RenderParams p;
    p.width = p.height = 10;
    p.spp = 128;
    p.hero_after = 2;
    auto r = render(s, p);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(test::sample_mean(r->image), 1.0, 0.01);
}

}  // namespace
}  // namespace hdr::render
