// SPDX-License-Identifier: MIT
#pragma once

// Helpers for the render tests: a chromatic test scene, image means over independent renders,
// and the check that two unbiased estimators agree on them.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/image.h"
#include "hdr/render/light_probe.h"
#include "hdr/render/medium.h"
#include "hdr/render/renderer.h"
#include "hdr/render/scene.h"

namespace hdr::render::test {

/// A chromatic medium (σ_t varies 6× over the spectrum and the albedo with it, absorbing in the
/// red) in a cylinder of index 1.33 under the built-in sky.
inline Scene chromatic_cylinder() {
    Scene s;
    s.environment = std::make_shared<LightProbe>(builtin_sky());
    auto m = Medium::create_hg(
        {400.0f, 550.0f, 700.0f}, {24.0f, 10.0f, 4.0f}, {0.05f, 0.2f, 1.0f}, {0.8f, 0.6f, 0.3f});
    s.body.medium = std::make_shared<Medium>(std::move(m).value());
    s.body.ior = 1.33f;
    s.body.shape.kind = ShapeKind::kCylinder;
    s.body.shape.radius = 1.0f;
    s.body.shape.half_extent = Eigen::Vector3f(1.0f, 0.8f, 1.0f);
    s.camera.eye = Eigen::Vector3f(0.5f, 1.0f, 4.0f);
    s.camera.target = Eigen::Vector3f::Zero();
    s.camera.vfov_deg = 35.0f;
    return s;
}

/// The mean of every sample of `im` (a furnace render's is 1).
inline double sample_mean(const Image& im) {
    double sum = 0;
    for (float v : im.data()) {
        sum += v;
    }
    return sum / static_cast<double>(im.data().size());
}

/// |estimate − reference| within 3 standard errors + 0.002 (issue #14's acceptance bound for
/// the slab references).
inline void expect_matches(double est, double se, double ref, const std::string& what) {
    EXPECT_LE(std::abs(est - ref), 3.0 * se + 0.002)
        << what << ": " << est << " ± " << se << " vs reference " << ref;
}

/// Per-channel means of the whole image over independent renders, and their standard errors.
struct ChannelMeans {
    double mean[3] = {};
    double se[3] = {};
};

/// Renders `s` with `p` at seeds first_seed, first_seed + 1, … (`seeds` >= 2 renders) and
/// returns the mean over the renders of each channel's image mean, with its standard error
/// (the renders' spread / √seeds).
inline ChannelMeans image_means(const Scene& s, RenderParams p, int seeds, uint64_t first_seed) {
    std::vector<std::array<double, 3>> per;
    for (int k = 0; k < seeds; ++k) {
        p.seed = first_seed + static_cast<uint64_t>(k);
        auto r = render(s, p);
        EXPECT_TRUE(r.ok()) << r.error();
        std::array<double, 3> sum{};
        if (r.ok()) {
            for (int y = 0; y < p.height; ++y) {
                for (int x = 0; x < p.width; ++x) {
                    for (int c = 0; c < 3; ++c) {
                        sum[c] += r->image.at(x, y, c);
                    }
                }
            }
        }
        for (double& v : sum) {
            v /= static_cast<double>(p.width) * p.height;
        }
        per.push_back(sum);
    }
    ChannelMeans out;
    for (int c = 0; c < 3; ++c) {
        double m = 0, v = 0;
        for (const auto& x : per) {
            m += x[c];
        }
        m /= seeds;
        for (const auto& x : per) {
            v += (x[c] - m) * (x[c] - m);
        }
        out.mean[c] = m;
        out.se[c] = std::sqrt(v / (seeds - 1) / seeds);
    }
    return out;
}

/// Expects each channel's mean of `a` (named `what` in the message) within 4 combined standard
/// errors, plus 0.1 % of the mean, of `b`'s (named `ref`): two unbiased estimators of one image.
inline void expect_same(const ChannelMeans& a,
                        const ChannelMeans& b,
                        const std::string& what,
                        const std::string& ref) {
    for (int c = 0; c < 3; ++c) {
        const double tol = 4.0 * std::hypot(a.se[c], b.se[c]) + 1e-3 * b.mean[c];
        EXPECT_NEAR(a.mean[c], b.mean[c], tol)
            << what << ", channel " << c << ": " << a.mean[c] << " ± " << a.se[c] << " vs " << ref
            << " " << b.mean[c] << " ± " << b.se[c];
    }
}

}  // namespace hdr::render::test
