// SPDX-License-Identifier: MIT
// Validation of DebevecParams' defaults (λ = 30, 1000 samples) on data that did NOT choose
// them: debevec_sweep_test.cpp picked them on synthetic stacks from the Uffizi and Grace probes
// with the generator's seed 1. Here the same generator runs on the three other shared HDR
// images (../shared/data/hdr: BrightRings, Cannon, Desk, area-downscaled to at most 200 px
// across) with seeds 2 and 3, over the sweep's 1- and 2-stop and irregular brackets and the
// hard 3-stop one. Each case must beat OpenCV 4.6's CalibrateDebevec at its defaults (70
// samples, λ = 10) on the same frames (OpenCV at our sample count, 1000, is in
// bench/bench_response: its dense SVD takes tens of seconds), and Cannon and Desk must meet the
// bound the tuned scenes meet (0.02 ln units RMS, worst channel; 0.05 for 3 stops, see
// debevec_test.cpp).
//
// What this found (docs/measurements.md, "Response defaults on held-out scenes"): the bound
// does NOT carry over to BrightRings, a flat background with a few bright rings, whose sparse
// radiance histogram leaves runs of codes without data, where only the smoothness prior sets
// g: 0.03-0.04 (0.056-0.059 for 3 stops) against OpenCV's 0.13-0.27. Its bound below records
// that measurement (with a margin for other platforms' rounding) rather than a tuned claim.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "hdr/io/image_io.h"
#include "hdr/response/debevec.h"

#include "response/response_test_util.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::response {
namespace {

// The first three channels, negatives to 0, area-downscaled to at most `max_width` across.
Image held_out_scene(const std::string& file, int max_width) {
    Result<Image> r = io::read_image(test::shared_data("hdr/" + file));
    EXPECT_TRUE(r.ok()) << r.error();
    if (!r.ok()) {
        return {};
    }
    cv::Mat rgb(r->height(), r->width(), CV_32FC3);
    for (int y = 0; y < r->height(); ++y) {
        for (int x = 0; x < r->width(); ++x) {
            for (int c = 0; c < 3; ++c) {
                rgb.at<cv::Vec3f>(y, x)[c] = std::max(0.0f, r->at(x, y, c));
            }
        }
    }
    const int f = (r->width() + max_width - 1) / max_width;
    if (f > 1) {
        cv::resize(rgb, rgb, cv::Size(r->width() / f, r->height() / f), 0, 0, cv::INTER_AREA);
    }
    Image out(rgb.cols, rgb.rows, 3);
    for (int y = 0; y < rgb.rows; ++y) {
        for (int x = 0; x < rgb.cols; ++x) {
            for (int c = 0; c < 3; ++c) {
                out.at(x, y, c) = rgb.at<cv::Vec3f>(y, x)[c];
            }
        }
    }
    return out;
}

struct Bracket {
    const char* name;
    double stops;
    int frames;
    std::vector<double> offsets;
    double full_well;
    double bound;  // worst-channel RMS, ln units (the tuned scenes' bound)
};

// BrightRings' measured worst case is 0.059 (3 stops), 0.040 otherwise; see the file comment.
double bound_for(const std::string& file, const Bracket& b) {
    if (file == "BrightRings.exr") {
        return b.stops >= 3.0 ? 0.065 : 0.045;
    }
    return b.bound;
}

const Bracket kBrackets[] = {
    {"1 stop x10", 1.0, 10, {}, 10000.0, 0.02},
    {"2 stops x6", 2.0, 6, {}, 10000.0, 0.02},
    {"irregular", 1.0, 4, {-4.5, -1.5, 0.0, 2.5}, 10000.0, 0.02},
    {"3 stops x4", 3.0, 4, {}, 40000.0, 0.05},
};

TEST(DebevecDefaultsValidation, HeldOutScenesAndSeedsBeatOpenCvAndMostMeetTheTunedBound) {
    // The sanitizer build (scripts/test) runs the same frames, so the same bounds hold, with
    // one seed instead of two (half the cost). Smaller frames are not the same test: at 100 px
    // across BrightRings' 1-stop bracket measured 0.054, above the 200-px bound.
    const std::vector<uint64_t> seeds =
        test::kSanitizerBuild ? std::vector<uint64_t>{2} : std::vector<uint64_t>{2, 3};
    const int width = 200;
    for (const char* file : {"BrightRings.exr", "Cannon.exr", "Desk.exr"}) {
        const Image rad = held_out_scene(file, width);
        ASSERT_FALSE(rad.empty()) << file;
        for (const Bracket& b : kBrackets) {
            for (uint64_t seed : seeds) {
                test::SyntheticStackParams sp;
                sp.stops = b.stops;
                sp.frames = b.frames;
                sp.stop_offsets = b.offsets;
                sp.full_well = b.full_well;
                sp.seed = seed;
                // BrightRings is mostly a flat 0.5 background: at the generator's default
                // (its median at 0.18 of full well in the middle frame) the longest 1-stop
                // frames clip entirely. 0.03 keeps every frame informative on all three.
                sp.mid_exposure = 0.03;
                const test::SyntheticStack s = test::make_synthetic_stack(rad, sp);
                auto r = recover_response_debevec(s.frames, s.exposure_values);
                ASSERT_TRUE(r.ok()) << r.error();
                const ResponseCurve cv = test::opencv_debevec(s.frames, s.exposure_values);
                double ours = 0.0;
                double theirs = 0.0;
                for (int c = 0; c < 3; ++c) {
                    ours = std::max(ours, test::rms_after_offset(r->curve, s.truth, c));
                    theirs = std::max(theirs, test::rms_after_offset(cv, s.truth, c));
                }
                std::printf(
                    "%-16s %-11s seed %d  worst-channel rms: ours %.4f  opencv (70, "
                    "10) %.4f\n",
                    file,
                    b.name,
                    static_cast<int>(seed),
                    ours,
                    theirs);
                SCOPED_TRACE(std::string(file) + ", " + b.name + ", seed " + std::to_string(seed));
                EXPECT_LT(ours, bound_for(file, b));
                EXPECT_LT(ours, theirs);
            }
        }
    }
}

// ---- #17: response at 3 stops, and the cross-channel prior -------------------------------------

// Worst-channel RMS and, per channel, the residual g − g_true (offset removed as in
// rms_after_offset) averaged over bins of 16 codes.
double worst_rms(const ResponseCurve& got, const ResponseCurve& truth) {
    double w = 0.0;
    for (int c = 0; c < 3; ++c) {
        w = std::max(w, test::rms_after_offset(got, truth, c));
    }
    return w;
}

void print_residual_by_z(const ResponseCurve& got, const ResponseCurve& truth) {
    for (int c = 0; c < 3; ++c) {
        double mean = 0.0;
        for (int z = 5; z <= 250; ++z) {
            mean += got.g[c][z] - truth.g[c][z];
        }
        mean /= 246.0;
        std::printf("    %c residual by z/16:", "RGB"[c]);
        for (int b = 0; b < 16; ++b) {
            double s = 0.0;
            int n = 0;
            for (int z = std::max(5, b * 16); z < std::min(251, b * 16 + 16); ++z) {
                s += got.g[c][z] - truth.g[c][z] - mean;
                ++n;
            }
            std::printf(" %+.3f", s / n);
        }
        std::printf("\n");
    }
}

// Measurement (docs/measurements.md "#17 response at 3 stops"): the default against the
// cross-channel prior at several μ, every bracket of kBrackets, the held-out scenes and seeds.
TEST(DebevecCrossChannel, DISABLED_Sweep) {
    const int width = 200;
    for (const char* file : {"BrightRings.exr", "Cannon.exr", "Desk.exr"}) {
        const Image rad = held_out_scene(file, width);
        ASSERT_FALSE(rad.empty()) << file;
        for (const Bracket& b : kBrackets) {
            for (uint64_t seed : {2u, 3u}) {
                test::SyntheticStackParams sp;
                sp.stops = b.stops;
                sp.frames = b.frames;
                sp.stop_offsets = b.offsets;
                sp.full_well = b.full_well;
                sp.seed = seed;
                sp.mid_exposure = 0.03;
                const test::SyntheticStack s = test::make_synthetic_stack(rad, sp);
                std::printf("%-16s %-11s seed %d:", file, b.name, static_cast<int>(seed));
                for (double mu : {0.0, 30.0, 100.0}) {
                    DebevecParams p;
                    p.cross_channel = mu;
                    auto r = recover_response_debevec(s.frames, s.exposure_values, p);
                    ASSERT_TRUE(r.ok()) << r.error();
                    std::printf("  mu %g %.5f (%.2f s)",
                                mu,
                                worst_rms(r->curve, s.truth),
                                r->report.seconds);
                    if (b.stops >= 3.0 && (mu == 0.0 || mu == 30.0)) {
                        std::printf("\n");
                        print_residual_by_z(r->curve, s.truth);
                    }
                }
                const ResponseCurve cv = test::opencv_debevec(s.frames, s.exposure_values);
                std::printf("  opencv %.4f\n", worst_rms(cv, s.truth));
            }
        }
    }
}

// The prior at the μ chosen on the tuning scenes (30, debevec_sweep_test.cpp
// DISABLED_CrossChannelWeight) on the held-out scenes' 3-stop brackets: better than the default
// on every scene and seed, and on the worst one (BrightRings) well inside the default's bound.
// Measured (docs/measurements.md "#17 response at 3 stops"): ratios 0.73-0.98, mean 0.84;
// worst case 0.0445 against the default's 0.0587.
TEST(DebevecCrossChannel, ThreeStopHeldOutBracketsImprove) {
    // 200 px in the sanitized build too: its bounds are measurements at this size (at 100 px
    // BrightRings measured 0.054 with the prior, above the 0.05 bound).
    const int width = 200;
    double ratio_sum = 0.0;
    double worst_prior = 0.0;
    int cases = 0;
    for (const char* file : {"BrightRings.exr", "Cannon.exr", "Desk.exr"}) {
        const Image rad = held_out_scene(file, width);
        ASSERT_FALSE(rad.empty()) << file;
        for (uint64_t seed : {2u, 3u}) {
            test::SyntheticStackParams sp;
            sp.stops = 3.0;
            sp.frames = 4;
            sp.full_well = 40000.0;
            sp.seed = seed;
            sp.mid_exposure = 0.03;
            const test::SyntheticStack s = test::make_synthetic_stack(rad, sp);
            auto plain = recover_response_debevec(s.frames, s.exposure_values);
            DebevecParams p;
            p.cross_channel = 30.0;
            auto prior = recover_response_debevec(s.frames, s.exposure_values, p);
            ASSERT_TRUE(plain.ok()) << plain.error();
            ASSERT_TRUE(prior.ok()) << prior.error();
            EXPECT_TRUE(prior->report.converged) << prior->report.to_string();
            const double a = worst_rms(plain->curve, s.truth);
            const double b = worst_rms(prior->curve, s.truth);
            std::printf(
                "%-16s seed %d  worst-channel rms: default %.4f (%.3f s)  mu 30 %.4f "
                "(%.3f s)\n",
                file,
                static_cast<int>(seed),
                a,
                plain->report.seconds,
                b,
                prior->report.seconds);
            SCOPED_TRACE(std::string(file) + ", seed " + std::to_string(seed));
            EXPECT_LT(b, a);
            ratio_sum += b / a;
            worst_prior = std::max(worst_prior, b);
            ++cases;
        }
    }
    EXPECT_LT(ratio_sum / cases, 0.9);
    EXPECT_LT(worst_prior, 0.05);
}

}  // namespace
}  // namespace hdr::response
