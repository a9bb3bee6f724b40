// SPDX-License-Identifier: MIT
// The demo's bundled bracket (samples/data: six JPEGs of scene.hdr two stops apart through a
// known response, 4000 e- photon noise) merged with pipeline::merge_stack against the scene it
// was made from: the truth for every pixel, from deep shadow to the lamp. Checks the frame
// weighting and the saturation cutoff of MergeParams by brightness band.

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"
#include "hdr/io/stack_file.h"
#include "hdr/pipeline/stack.h"

#include "support/test_support.h"

namespace hdr::merge {
namespace {

struct Bands {
    double rms[4] = {};  // log error in truth bands < 0.01, < 1, < 100, >= 100
};

Bands log_error_by_band(const Image& ours, const Image& truth) {
    const auto& a = ours.data();
    const auto& b = truth.data();
    double offset[3] = {};
    size_t count[3] = {};
    for (size_t i = 0; i < a.size(); ++i) {
        if (a[i] > 0 && b[i] > 0) {
            offset[i % 3] += std::log(a[i] / b[i]);
            ++count[i % 3];
        }
    }
    double ss[4] = {};
    size_t n[4] = {};
    for (size_t i = 0; i < a.size(); ++i) {
        if (a[i] > 0 && b[i] > 0) {
            const double d = std::log(a[i] / b[i]) - offset[i % 3] / count[i % 3];
            const int k = b[i] < 0.01f ? 0 : b[i] < 1.0f ? 1 : b[i] < 100.0f ? 2 : 3;
            ss[k] += d * d;
            ++n[k];
        }
    }
    Bands out;
    for (int k = 0; k < 4; ++k) {
        out.rms[k] = n[k] > 0 ? std::sqrt(ss[k] / n[k]) : 0.0;
    }
    return out;
}

TEST(DemoStack, MergeFollowsTheSceneFromShadowToLamp) {
    const std::string dir = test::source_path("samples/data");
    auto truth = io::read_image(dir + "/scene.hdr");
    auto stack = io::read_stack_file(dir + "/stack.txt");
    ASSERT_TRUE(truth.ok() && stack.ok());
    std::vector<std::string> images;
    std::vector<double> seconds;
    for (const io::StackEntry& e : *stack) {
        images.push_back(e.image);
        seconds.push_back(e.seconds);
    }
    Bands by_mode[3];
    for (int mode = 0; mode < 3; ++mode) {
        pipeline::StackParams p;
        p.merge.weight_by_exposure = mode != 0;
        p.merge.saturation_cutoff = mode == 1 ? 1.0 : 0.94;
        auto r = pipeline::merge_stack(images, seconds, p);
        ASSERT_TRUE(r.ok()) << r.error();
        by_mode[mode] = log_error_by_band(r->merged.radiance, *truth);
        const Bands& e = by_mode[mode];
        std::printf(
            "%-32s log error by radiance band: <0.01 %.3f  <1 %.3f  <100 %.3f  >=100 %.3f\n",
            mode == 0   ? "equal frame weights"
            : mode == 1 ? "by exposure, no cutoff"
                        : "by exposure, cutoff 0.94 (default)",
            e.rms[0],
            e.rms[1],
            e.rms[2],
            e.rms[3]);
    }
    const Bands& equal = by_mode[0];
    const Bands& uncut = by_mode[1];
    const Bands& ours = by_mode[2];
    // Exposure weights: the noisy dark codes of short frames no longer dominate the shadows.
    EXPECT_LT(ours.rms[0], 0.5 * equal.rms[0]);
    EXPECT_LT(ours.rms[1], 0.5 * equal.rms[1]);
    // The cutoff: nearly clipped long frames no longer pull the bright regions.
    EXPECT_LT(ours.rms[2], 0.6 * uncut.rms[2]);
    EXPECT_LT(ours.rms[3], uncut.rms[3]);
    EXPECT_LT(ours.rms[3], equal.rms[3]);
    EXPECT_LT(ours.rms[1], 0.06);
    EXPECT_LT(ours.rms[2], 0.1);
}

}  // namespace
}  // namespace hdr::merge
