// SPDX-License-Identifier: MIT
// Response recovery on the real bracketed stacks of the shared data (stacks/*/README.txt):
// the curves must be smooth and monotone, and re-exposing the merged radiance through the
// curve must reproduce the photographs. The RMS code-value error of that re-exposure is
// printed for our curve and for OpenCV 4.6 CalibrateDebevec's on the same frames and merge.
// Frames are decoded at reduced size (JPEG DCT scaling) to keep the test fast.

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "hdr/io/exif.h"
#include "hdr/response/debevec.h"
#include "hdr/response/weighting.h"

#include "response/response_test_util.h"
#include "support/held_out.h"
#include "support/test_support.h"

namespace hdr::response {
namespace {

struct Stack {
    std::vector<CodeImage> frames;
    std::vector<double> exposure_values;
};

// Reads stacks/<name>/times.txt ("file seconds [f_number iso]", '#' comments; "unknown" ISO
// means the same for every frame) and the frames, with cv::imread at 1/reduce size: OpenCV's
// IMREAD_REDUCED_* decodes JPEGs in the DCT domain, far faster than io::read_ldr at full size
// (the Nikon frames are 12 MP) followed by a resize.
Stack load_stack(const std::string& name, int reduce) {
    Stack s;
    const std::string dir = test::shared_data("stacks/" + name);
    std::ifstream times(dir + "/times.txt");
    EXPECT_TRUE(times.good()) << dir;
    std::string line;
    const int flag = reduce == 8   ? cv::IMREAD_REDUCED_COLOR_8
                     : reduce == 4 ? cv::IMREAD_REDUCED_COLOR_4
                     : reduce == 2 ? cv::IMREAD_REDUCED_COLOR_2
                                   : cv::IMREAD_COLOR;
    while (std::getline(times, line)) {
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::istringstream in(line);
        std::string file;
        std::string iso_text = "100";
        double t = 0.0;
        double n = 1.0;
        in >> file >> t;
        in >> n >> iso_text;
        const double iso = iso_text == "unknown" ? 100.0 : std::stod(iso_text);
        s.exposure_values.push_back(*io::exposure_value(t, iso, n > 0.0 ? n : 1.0));
        const cv::Mat bgr = cv::imread(dir + "/" + file, flag);
        EXPECT_FALSE(bgr.empty()) << file;
        s.frames.push_back(test::codes_from_bgr8(bgr));
    }
    return s;
}

// A simple merge (D&M eq. 6, hat weights) and re-exposure through the inverse of g; returns
// the RMS difference in code values over the pixels (every `step`-th) coded in [5, 250].
// Pixels that are the same in every frame (the Memorial stack's blue padding) are skipped.
double reexposure_rms(const Stack& s, const ResponseCurve& curve, int step = 2) {
    const std::vector<double> w = weight_table(Weighting::kHat, 256);
    // Monotone envelope of g for the inverse lookup (an exact inverse where g increases).
    std::array<std::vector<double>, 3> env;
    for (int c = 0; c < 3; ++c) {
        env[c] = curve.g[static_cast<size_t>(c)];
        for (size_t z = 1; z < 256; ++z) {
            env[c][z] = std::max(env[c][z], env[c][z - 1]);
        }
    }
    auto inverse = [&](int c, double target) {
        const auto& e = env[static_cast<size_t>(c)];
        if (target <= e.front()) {
            return 0.0;
        }
        if (target >= e.back()) {
            return 255.0;
        }
        const auto it = std::upper_bound(e.begin(), e.end(), target);
        const auto z1 = static_cast<size_t>(it - e.begin());
        const double d = e[z1] - e[z1 - 1];
        return z1 - 1 + (d > 0.0 ? (target - e[z1 - 1]) / d : 0.0);
    };
    const CodeImage& f0 = s.frames[0];
    double ss = 0.0;
    size_t n = 0;
    for (int y = 0; y < f0.height; y += step) {
        for (int x = 0; x < f0.width; x += step) {
            bool constant = true;
            for (const CodeImage& f : s.frames) {
                for (int c = 0; c < 3; ++c) {
                    constant = constant && f.at(x, y, c) == f0.at(x, y, c);
                }
            }
            if (constant) {
                continue;
            }
            for (int c = 0; c < 3; ++c) {
                double num = 0.0;
                double den = 0.0;
                for (size_t j = 0; j < s.frames.size(); ++j) {
                    const int z = s.frames[j].at(x, y, c);
                    num += w[static_cast<size_t>(z)] *
                           (curve.g[static_cast<size_t>(c)][static_cast<size_t>(z)] -
                            std::log(s.exposure_values[j]));
                    den += w[static_cast<size_t>(z)];
                }
                if (den <= 0.0) {
                    continue;
                }
                const double log_e = num / den;
                for (size_t j = 0; j < s.frames.size(); ++j) {
                    const int z = s.frames[j].at(x, y, c);
                    if (z < 5 || z > 250) {
                        continue;
                    }
                    const double d = inverse(c, log_e + std::log(s.exposure_values[j])) - z;
                    ss += d * d;
                    ++n;
                }
            }
        }
    }
    return n > 0 ? std::sqrt(ss / static_cast<double>(n)) : INFINITY;
}

struct Case {
    const char* name;
    int reduce;
    double max_rms;  // bound on the re-exposure RMS, code values (loose: these are JPEGs/scans)
};

class RealStack : public ::testing::TestWithParam<Case> {};

TEST_P(RealStack, SmoothMonotoneAndReproducesThePhotos) {
    const Case& k = GetParam();
    const Stack s = load_stack(k.name, k.reduce);
    ASSERT_GE(s.frames.size(), 4u);
    auto r = recover_response_debevec(s.frames, s.exposure_values);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_TRUE(r->report.converged) << r->report.to_string();
    for (int c = 0; c < 3; ++c) {
        const auto& g = r->curve.g[static_cast<size_t>(c)];
        for (size_t z = 1; z < 256; ++z) {
            EXPECT_LE(g[z - 1], g[z]) << k.name << " channel " << c << " z " << z;
        }
        // Smooth over z = 32..240: RMS |g''| below 0.008 and no kink above 0.03 per code² (a
        // gamma-2.2 curve has |g''| = 0.002 at z = 32; a 0.1 ln-unit step would show as 0.1).
        // Below 32 and above 240 the cameras' toe and shoulder are steep and real (OpenCV
        // finds them too).
        double max_d2 = 0.0;
        double ss = 0.0;
        for (size_t z = 32; z <= 240; ++z) {
            const double d2 = std::abs(g[z - 1] - 2.0 * g[z] + g[z + 1]);
            ss += d2 * d2;
            max_d2 = std::max(max_d2, d2);
        }
        const double rms_d2 = std::sqrt(ss / 209.0);
        EXPECT_LT(max_d2, 0.03) << k.name << " channel " << c;
        EXPECT_LT(rms_d2, 0.008) << k.name << " channel " << c;
        std::printf("%-16s channel %d: |g''| max %.4f rms %.4f\n", k.name, c, max_d2, rms_d2);
    }
    const double ours = reexposure_rms(s, r->curve);
    const double theirs = reexposure_rms(s, test::opencv_debevec(s.frames, s.exposure_values));
    std::printf(
        "%-16s %4dx%-4d x%2zu  re-exposure RMS (code values): ours %.2f  opencv %.2f"
        "  [%zu samples, %.3f s]\n",
        k.name,
        s.frames[0].width,
        s.frames[0].height,
        s.frames.size(),
        ours,
        theirs,
        r->report.samples_used,
        r->report.seconds);
    EXPECT_LT(ours, k.max_rms);
}

INSTANTIATE_TEST_SUITE_P(Stacks,
                         RealStack,
                         ::testing::Values(Case{"memorial", 2, 12.0},
                                           Case{"canon_s45", 2, 6.0},
                                           Case{"stlouis_arch", 4, 12.0},
                                           Case{"nikon_d90_night", 8, 6.0}),
                         [](const auto& i) { return std::string(i.param.name); });

// #17 measurement (docs/measurements.md "#17 response at 3 stops"): the held-out score of
// tests/support/held_out.h on the four real brackets, merge_frames at its defaults against the
// same with DebevecParams::cross_channel = 30, at the merge test's reduced sizes. Disabled in
// CTest (about a minute of merges).
TEST(RealStacksCrossChannel, DISABLED_HeldOutScore) {
    const int downscale[] = {2, 2, 4, 8};
    for (size_t i = 0; i < test::real_stacks().size(); ++i) {
        const test::RealStackSpec& spec = test::real_stacks()[i];
        auto stack = test::load_real_stack(test::shared_data("stacks"), spec, downscale[i]);
        ASSERT_TRUE(stack.ok()) << stack.error();
        auto plain = test::held_out_score(*stack, test::ours_default_pipeline);
        auto prior = test::held_out_score(
            *stack,
            [](const std::vector<CodeImage>& frames,
               const std::vector<double>& exposures) -> Result<test::PipelineOutput> {
                merge::StackMergeParams p;
                p.debevec.cross_channel = 30.0;
                HDR_ASSIGN_OR_RETURN(merge::StackMergeResult r,
                                     merge::merge_frames(frames, exposures, p));
                return test::PipelineOutput{std::move(r.merged.radiance), std::move(r.curve)};
            });
        ASSERT_TRUE(plain.ok()) << plain.error();
        ASSERT_TRUE(prior.ok()) << prior.error();
        std::printf("%-10s held-out RMS code-value error: default %.3f  cross_channel 30 %.3f\n",
                    spec.name,
                    plain->rms,
                    prior->rms);
    }
}

}  // namespace
}  // namespace hdr::response
