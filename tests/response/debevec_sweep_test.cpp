// SPDX-License-Identifier: MIT
// A measurement, not a check: the accuracy-vs-time sweep behind DebevecParams' defaults
// (sample count, λ). Disabled by default; run with
//   ./build/tests/hdr_response_tests --gtest_also_run_disabled_tests --gtest_filter='*Sweep*'
// It prints, per scene and bracket, the worst channel's RMS error (ln units, z = 5..250, after
// removing the constant) of our recovery for each (λ, sample count), its time, and OpenCV's.

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"
#include "hdr/response/debevec.h"

#include "response/response_test_util.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::response {
namespace {

TEST(DebevecSweep, DISABLED_AccuracyVersusSamplesAndLambda) {
    std::vector<std::pair<std::string, Image>> scenes;
    scenes.emplace_back("proc", test::make_procedural_radiance(320, 240, 4.0));
    scenes.emplace_back("uffizi", *io::read_image(test::shared_data("hdr/uffizi.hdr")));
    scenes.emplace_back("grace", *io::read_image(test::shared_data("hdr/grace.hdr")));
    const int counts[] = {70, 300, 1000, 3000};
    std::printf("scene   bracket | lambda: rms@70 300 1000 3000 (seconds@...) | opencv rms\n");
    for (auto& [name, rad] : scenes) {
        ASSERT_FALSE(rad.empty());
        for (int k = 0; k < 4; ++k) {
            test::SyntheticStackParams sp;
            sp.full_well = 10000.0;
            const char* bracket[] = {"1x10", "2x6", "3x4", "irreg"};
            sp.stops = k == 0 ? 1.0 : (k == 1 ? 2.0 : (k == 2 ? 3.0 : 1.0));
            sp.frames = k == 0 ? 10 : (k == 1 ? 6 : 4);
            if (k == 3) {
                sp.stop_offsets = {-4.5, -1.5, 0.0, 2.5};
            }
            const test::SyntheticStack s = test::make_synthetic_stack(rad, sp);
            for (double lambda : {10.0, 30.0, 100.0}) {
                std::printf("%-7s %-5s | %5.0f:", name.c_str(), bracket[k], lambda);
                std::vector<double> secs;
                for (int n : counts) {
                    DebevecParams p;
                    p.lambda = lambda;
                    p.samples.count = n;
                    auto r = recover_response_debevec(s.frames, s.exposure_values, p);
                    ASSERT_TRUE(r.ok()) << r.error();
                    double worst = 0.0;
                    for (int c = 0; c < 3; ++c) {
                        worst = std::max(worst, test::rms_after_offset(r->curve, s.truth, c));
                    }
                    std::printf(" %.4f", worst);
                    secs.push_back(r->report.seconds);
                }
                std::printf("  (");
                for (double t : secs) {
                    std::printf(" %.3f", t);
                }
                std::printf(")");
                if (lambda == 10.0) {
                    const ResponseCurve cv = test::opencv_debevec(s.frames, s.exposure_values);
                    double worst = 0.0;
                    for (int c = 0; c < 3; ++c) {
                        worst = std::max(worst, test::rms_after_offset(cv, s.truth, c));
                    }
                    std::printf(" | %.4f", worst);
                }
                std::printf("\n");
            }
        }
    }
}

// #17: the cross-channel prior's μ (DebevecParams::cross_channel), chosen here on the tuning
// scenes (seed 1, the brackets of debevec_test.cpp), then validated on the held-out ones
// (debevec_validation_test.cpp, DebevecCrossChannel). Worst-channel RMS per μ.
TEST(DebevecSweep, DISABLED_CrossChannelWeight) {
    std::vector<std::pair<std::string, Image>> scenes;
    scenes.emplace_back("uffizi", *io::read_image(test::shared_data("hdr/uffizi.hdr")));
    scenes.emplace_back("grace", *io::read_image(test::shared_data("hdr/grace.hdr")));
    for (auto& [name, rad] : scenes) {
        ASSERT_FALSE(rad.empty());
        for (int k = 0; k < 4; ++k) {
            test::SyntheticStackParams sp;
            sp.full_well = k == 2 ? 40000.0 : 10000.0;
            const char* bracket[] = {"1x10", "2x6", "3x4", "irreg"};
            sp.stops = k == 0 ? 1.0 : (k == 1 ? 2.0 : (k == 2 ? 3.0 : 1.0));
            sp.frames = k == 0 ? 10 : (k == 1 ? 6 : 4);
            if (k == 3) {
                sp.stop_offsets = {-4.5, -1.5, 0.0, 2.5};
            }
            const test::SyntheticStack s = test::make_synthetic_stack(rad, sp);
            std::printf("%-7s %-5s |", name.c_str(), bracket[k]);
            for (double mu : {0.0, 10.0, 30.0, 100.0, 300.0}) {
                DebevecParams p;
                p.cross_channel = mu;
                auto r = recover_response_debevec(s.frames, s.exposure_values, p);
                ASSERT_TRUE(r.ok()) << r.error();
                double worst = 0.0;
                for (int c = 0; c < 3; ++c) {
                    worst = std::max(worst, test::rms_after_offset(r->curve, s.truth, c));
                }
                std::printf("  mu %g %.5f", mu, worst);
            }
            std::printf("\n");
        }
    }
}

}  // namespace
}  // namespace hdr::response
