// SPDX-License-Identifier: MIT
#pragma once

// Helpers for the render tests: image means over independent renders, and the check that two
// unbiased estimators agree on them.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/render/renderer.h"
#include "hdr/render/scene.h"

namespace hdr::render::test {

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
