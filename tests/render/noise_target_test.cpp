// SPDX-License-Identifier: MIT
// Noise-targeted rendering and the variance output (RenderParams::noise_target, ::variance):
// the estimated error against the error measured between two seeds, the spp cap, the stop
// rule, determinism whatever the thread count, and equality with fixed-spp renders.

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/render/renderer.h"

namespace hdr::render {
namespace {

// A small, cheap scene with real noise: a scattering sphere behind n = 1.33 under the
// built-in sky (its key light and the sky gradient), 32×32 in tiles of 8².
Scene small_scene() {
    Scene s;
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    s.body.medium = std::make_shared<Medium>(Medium::grey(3.0f, 0.3f, 0.5f));
    s.body.ior = 1.33f;
    s.body.shape.kind = ShapeKind::kSphere;
    s.body.shape.radius = 1.0f;
    s.camera.eye = Eigen::Vector3f(0.5f, 1.0f, 4.0f);
    s.camera.target = Eigen::Vector3f::Zero();
    s.camera.vfov_deg = 35.0f;
    return s;
}

RenderParams small_params() {
    RenderParams p;
    p.width = 32;
    p.height = 32;
    p.tile_size = 8;
    return p;
}

double luminance(const Image& im, int x, int y) {
    return 0.2126 * im.at(x, y, 0) + 0.7152 * im.at(x, y, 1) + 0.0722 * im.at(x, y, 2);
}

TEST(NoiseTarget, EstimatedErrorMatchesTheErrorBetweenTwoSeeds) {
    const Scene s = small_scene();
    RenderParams p = small_params();
    p.spp = 64;
    p.variance = true;
    auto a = render(s, p);
    p.seed = 2;
    auto b = render(s, p);
    ASSERT_TRUE(a.ok() && b.ok());
    // Per tile: the estimate (mean of the two renders' estimates) and the measurement
    // sqrt(mean (Y1 − Y2)² / 2) / mean Y; and per channel over the image from the variance
    // images against sqrt(mean (c1 − c2)² / 2).
    const int tiles_x = 4;
    double est2 = 0, meas2 = 0;
    int worst_factor_tiles = 0;
    for (int t = 0; t < 16; ++t) {
        double d2 = 0, mean = 0;
        for (int y = (t / tiles_x) * 8; y < (t / tiles_x) * 8 + 8; ++y) {
            for (int x = (t % tiles_x) * 8; x < (t % tiles_x) * 8 + 8; ++x) {
                const double ya = luminance(a->image, x, y), yb = luminance(b->image, x, y);
                d2 += 0.5 * (ya - yb) * (ya - yb);
                mean += 0.5 * (ya + yb);
            }
        }
        const double meas = std::sqrt(d2 / 64) / (mean / 64);
        const double est = 0.5 * (a->tile_errors[t] + b->tile_errors[t]);
        est2 += est * est;
        meas2 += meas * meas;
        const double ratio = est / meas;
        worst_factor_tiles += (ratio > 2.0 || ratio < 0.5) ? 1 : 0;
    }
    // Over the image the estimate agrees within a factor 1.3 (measured: 0.99 for luminance,
    // 1.03–1.06 for the channels' variance images); single tiles (64 pixels, a
    // heavy-tailed per-sample distribution) within a factor 2 for all but at most 2 of 16.
    const double ratio = std::sqrt(est2 / meas2);
    EXPECT_GT(ratio, 1.0 / 1.3) << "estimated " << std::sqrt(est2 / 16) << " measured "
                                << std::sqrt(meas2 / 16);
    EXPECT_LT(ratio, 1.3) << "estimated " << std::sqrt(est2 / 16) << " measured "
                          << std::sqrt(meas2 / 16);
    EXPECT_LE(worst_factor_tiles, 2);
    for (int c = 0; c < 3; ++c) {
        double v = 0, d2 = 0;
        for (int y = 0; y < 32; ++y) {
            for (int x = 0; x < 32; ++x) {
                v += 0.5 * (a->variance.at(x, y, c) + b->variance.at(x, y, c));
                const double d = a->image.at(x, y, c) - b->image.at(x, y, c);
                d2 += 0.5 * d * d;
            }
        }
        EXPECT_GT(std::sqrt(v / d2), 1.0 / 1.3) << "channel " << c;
        EXPECT_LT(std::sqrt(v / d2), 1.3) << "channel " << c;
    }
}

TEST(NoiseTarget, TheCapIsHonouredAndEachTileStopsAtTheTarget) {
    const Scene s = small_scene();
    RenderParams p = small_params();
    p.spp = 48;
    p.noise_batch = 8;
    p.noise_target = 1e-6;  // unreachable: every tile takes the cap
    auto capped = render(s, p);
    ASSERT_TRUE(capped.ok());
    for (int n : capped->tile_samples) {
        EXPECT_EQ(n, 48);
    }
    EXPECT_EQ(capped->report.paths, 48u * 32 * 32);
    // The stop rule: a tile stops after the first batch exactly when the error of its first
    // 8 samples (those of a fixed 8-spp render) is within the target.
    RenderParams first = small_params();
    first.spp = 8;
    auto eight = render(s, first);
    ASSERT_TRUE(eight.ok());
    p.noise_target = 0.3;
    auto easy = render(s, p);
    ASSERT_TRUE(easy.ok());
    int stopped_early = 0;
    for (size_t t = 0; t < easy->tile_samples.size(); ++t) {
        const bool reached = eight->tile_errors[t] <= 0.3;
        EXPECT_EQ(easy->tile_samples[t] == 8, reached) << "tile " << t;
        stopped_early += reached ? 1 : 0;
    }
    EXPECT_GT(stopped_early, 0);
    EXPECT_LT(stopped_early, 16);
    p.spp = 1024;
    p.noise_target = 0.05;
    auto r = render(s, p);
    ASSERT_TRUE(r.ok());
    const auto [lo, hi] = std::minmax_element(r->tile_samples.begin(), r->tile_samples.end());
    EXPECT_LT(*lo, *hi) << "the tiles differ in noise, so in samples";
    for (size_t t = 0; t < r->tile_samples.size(); ++t) {
        EXPECT_EQ(r->tile_samples[t] % 8, 0);
        EXPECT_TRUE(r->tile_errors[t] <= 0.05 || r->tile_samples[t] == 1024)
            << "tile " << t << ": " << r->tile_errors[t] << " at " << r->tile_samples[t];
        // Stopped at the first batch that reached the target: not one batch later.
        EXPECT_GT(r->tile_samples[t], 8) << "a batch of 8 is far from 5 % here";
    }
    bool has_line = false;
    for (const auto& l : r->image.metadata().find_all(kMetaHeaderLine)) {
        has_line |= l == "NOISE_TARGET=0.05";
    }
    EXPECT_TRUE(has_line);
}

TEST(NoiseTarget, DeterministicAndEqualToFixedRendersOfTheSameSamples) {
    const Scene s = small_scene();
    RenderParams p = small_params();
    p.spp = 512;
    p.noise_target = 0.06;
    p.noise_batch = 16;
    p.threads = 1;
    auto a = render(s, p);
    p.threads = 2;
    auto b = render(s, p);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->tile_samples, b->tile_samples);
    for (size_t i = 0; i < a->image.data().size(); ++i) {
        ASSERT_EQ(a->image.data()[i], b->image.data()[i]) << i;
    }
    // The tile that took the fewest samples equals a fixed render with that spp, bit for bit.
    const int t = static_cast<int>(
        std::min_element(a->tile_samples.begin(), a->tile_samples.end()) - a->tile_samples.begin());
    RenderParams fixed = small_params();
    fixed.spp = a->tile_samples[t];
    auto f = render(s, fixed);
    ASSERT_TRUE(f.ok());
    for (int y = (t / 4) * 8; y < (t / 4) * 8 + 8; ++y) {
        for (int x = (t % 4) * 8; x < (t % 4) * 8 + 8; ++x) {
            for (int c = 0; c < 3; ++c) {
                ASSERT_EQ(a->image.at(x, y, c), f->image.at(x, y, c)) << x << " " << y;
            }
        }
    }
}

TEST(NoiseTarget, BadParametersAndCombinationAreRefused) {
    const Scene s = small_scene();
    RenderParams p = small_params();
    p.noise_target = 1.5;
    EXPECT_FALSE(render(s, p).ok());
    p.noise_target = 0.1;
    p.noise_batch = 1;
    EXPECT_FALSE(render(s, p).ok());
    p = small_params();
    p.spp = 1;
    p.variance = true;
    EXPECT_FALSE(render(s, p).ok());
    p = small_params();
    p.spp = 32;
    p.noise_target = 0.2;
    auto r = render(s, p);
    ASSERT_TRUE(r.ok());
    std::vector<Image> parts = {r->image, r->image};
    auto c = combine_partial_renders(parts);
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(c.error().message.find("noise target"), std::string::npos);
}

}  // namespace
}  // namespace hdr::render
