// SPDX-License-Identifier: MIT
// refine_response (hdr/merge/refine.h): the forward refit of a response against the frames.
// A curve with a known error is pulled back to the truth, the truth stays where it is, a real
// high-ISO stack is predicted better, and the result is the same for any thread count.

#include "hdr/merge/refine.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hdr/response/debevec.h"

#include "merge/merge_test_util.h"
#include "response/response_test_util.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::merge {
namespace {

using response::ResponseCurve;

double worst_channel_error(const ResponseCurve& a, const ResponseCurve& truth) {
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) {
        worst = std::max(worst, test::rms_after_offset(a, truth, c));
    }
    return worst;
}

/// Log-radiance RMS of the merge through `curve` against the scene, over the samples that
/// some frame exposes (test::exposed_samples).
double merge_error(const test::SyntheticStack& s, const Image& truth, const ResponseCurve& curve) {
    auto m = merge_exposures(s.frames, s.exposure_values, curve);
    EXPECT_TRUE(m.ok());
    return test::log_rms_after_scale(m->radiance, truth, test::exposed_samples(truth, s));
}

bool non_decreasing(const ResponseCurve& c) {
    for (const auto& g : c.g) {
        for (size_t z = 1; z < g.size(); ++z) {
            if (g[z] < g[z - 1]) {
                return false;
            }
        }
    }
    return true;
}

/// `truth` with a smooth bump of 0.15 in ln exposure over the shadows and mid-tones (codes
/// 50..110 of 255: a 16% error in f^-1 there, the kind noise leaves in an inverse fit).
ResponseCurve bent_curve(const ResponseCurve& truth) {
    ResponseCurve bent = truth;
    const double per_code = (truth.levels - 1) / 255.0;
    for (auto& g : bent.g) {
        for (size_t z = 0; z < g.size(); ++z) {
            const double z8 = static_cast<double>(z) / per_code;
            g[z] += 0.15 * std::exp(-std::pow((z8 - 80) / 30.0, 2));
        }
    }
    return bent;
}

struct Uffizi {
    Image truth;
    test::SyntheticStack stack;
};

Uffizi uffizi_stack(int bits = 8) {
    Uffizi u;
    u.truth = test::load_radiance_hdr(test::shared_data("hdr/uffizi.hdr"));
    test::SyntheticStackParams sp;
    sp.frames = 6;
    sp.full_well = 10000;
    sp.bits = bits;
    u.stack = test::make_synthetic_stack(u.truth, sp);
    return u;
}

TEST(Refine, PullsAPerturbedCurveBackToTheTruth) {
    Uffizi u = uffizi_stack();
    ASSERT_FALSE(u.truth.empty());
    const ResponseCurve bent = bent_curve(u.stack.truth);
    auto r = refine_response(u.stack.frames, u.stack.exposure_values, bent);
    ASSERT_TRUE(r.ok()) << r.error();
    const double before = worst_channel_error(bent, u.stack.truth);
    const double after = worst_channel_error(r->curve, u.stack.truth);
    const double merged_before = merge_error(u.stack, u.truth, bent);
    const double merged_after = merge_error(u.stack, u.truth, r->curve);
    const double merged_truth = merge_error(u.stack, u.truth, u.stack.truth);
    std::printf(
        "bent curve: error %.4f -> %.4f; merged log RMS %.4f -> %.4f (true curve %.4f); "
        "%s\n",
        before,
        after,
        merged_before,
        merged_after,
        merged_truth,
        r->report.to_string().c_str());
    EXPECT_LT(after, before / 3);
    EXPECT_LT(merged_after, merged_before);
    EXPECT_LT(merged_after, merged_truth + 0.003);
    EXPECT_LT(r->report.rms_after, r->report.rms_before);
    EXPECT_EQ(r->report.iterations, 2);
    EXPECT_GT(r->report.observations, u.stack.frames[0].data.size());
    // Same level count, non-decreasing, the anchor level unchanged.
    EXPECT_EQ(r->curve.levels, 256);
    EXPECT_TRUE(r->curve.validate().ok());
    EXPECT_TRUE(non_decreasing(r->curve));
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(r->curve.g[static_cast<size_t>(c)][128], bent.g[static_cast<size_t>(c)][128]);
    }
}

TEST(Refine, TheTrueCurveIsNearlyAFixedPoint) {
    Uffizi u = uffizi_stack();
    auto r = refine_response(u.stack.frames, u.stack.exposure_values, u.stack.truth);
    ASSERT_TRUE(r.ok()) << r.error();
    const double moved = worst_channel_error(r->curve, u.stack.truth);
    const double merged = merge_error(u.stack, u.truth, r->curve);
    const double merged_truth = merge_error(u.stack, u.truth, u.stack.truth);
    std::printf("true curve: moved %.4f; merged log RMS %.4f (true curve %.4f)\n",
                moved,
                merged,
                merged_truth);
    EXPECT_LT(moved, 0.01);
    EXPECT_LT(merged, merged_truth + 0.002);
}

TEST(Refine, AfterRecoveryTheMergeStaysAsAccurate) {
    // On a synthetic stack the inverse fit has nothing systematic to correct: the refinement
    // must not cost accuracy (it is on by default in merge_stack and hdr-merge).
    Uffizi u = uffizi_stack();
    auto rec = response::recover_response_debevec(u.stack.frames, u.stack.exposure_values);
    ASSERT_TRUE(rec.ok()) << rec.error();
    auto r = refine_response(u.stack.frames, u.stack.exposure_values, rec->curve);
    ASSERT_TRUE(r.ok()) << r.error();
    const double e_rec = merge_error(u.stack, u.truth, rec->curve);
    const double e_ref = merge_error(u.stack, u.truth, r->curve);
    std::printf("recovered: merged log RMS %.4f, refined %.4f\n", e_rec, e_ref);
    EXPECT_LT(e_ref, e_rec + 0.001);
}

TEST(Refine, SixteenBitAndGreyFrames) {
    // 16-bit: a 65536-level curve refitted on 1024 levels; the bent curve is pulled back.
    Uffizi u = uffizi_stack(16);
    const ResponseCurve bent = bent_curve(u.stack.truth);
    auto r = refine_response(u.stack.frames, u.stack.exposure_values, bent);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->curve.levels, 65536);
    EXPECT_TRUE(non_decreasing(r->curve));
    // Compared at the 256 codes z * 257 that an 8-bit curve has.
    auto at_8bit = [](const ResponseCurve& c) {
        ResponseCurve s;
        for (int ch = 0; ch < 3; ++ch) {
            for (int z = 0; z < 256; ++z) {
                s.g[static_cast<size_t>(ch)].push_back(
                    c.g[static_cast<size_t>(ch)][static_cast<size_t>(z) * 257]);
            }
        }
        return s;
    };
    const double before = worst_channel_error(at_8bit(bent), at_8bit(u.stack.truth));
    const double after = worst_channel_error(at_8bit(r->curve), at_8bit(u.stack.truth));
    const double merged_before = merge_error(u.stack, u.truth, bent);
    const double merged_after = merge_error(u.stack, u.truth, r->curve);
    std::printf("16-bit bent curve: error %.4f -> %.4f, merged log RMS %.4f -> %.4f; %s\n",
                before,
                after,
                merged_before,
                merged_after,
                r->report.to_string().c_str());
    EXPECT_LT(after, before / 3);
    EXPECT_LT(merged_after, merged_before);

    // Grey frames: the green channel of the 8-bit stack; all three channels come out equal.
    Uffizi c = uffizi_stack();
    std::vector<CodeImage> grey;
    for (const CodeImage& f : c.stack.frames) {
        CodeImage g;
        g.width = f.width;
        g.height = f.height;
        g.channels = 1;
        g.bits = f.bits;
        for (size_t i = 1; i < f.data.size(); i += 3) {
            g.data.push_back(f.data[i]);
        }
        grey.push_back(std::move(g));
    }
    ResponseCurve green = c.stack.truth;
    green.g[0] = green.g[1];
    green.g[2] = green.g[1];
    auto rg = refine_response(grey, c.stack.exposure_values, green);
    ASSERT_TRUE(rg.ok()) << rg.error();
    EXPECT_EQ(rg->curve.g[0], rg->curve.g[1]);
    EXPECT_EQ(rg->curve.g[0], rg->curve.g[2]);
    EXPECT_LT(test::rms_after_offset(rg->curve, green, 0), 0.01);
}

TEST(Refine, RealHighIsoStackIsPredictedBetterAndTheCurveStaysSmooth) {
    std::vector<CodeImage> frames;
    for (const char* f : {"0011.JPG", "0013.JPG", "0014.JPG", "0015.JPG"}) {
        frames.push_back(
            test::load_codes(test::shared_data(std::string("stacks/nikon_d90_night/") + f), 8));
        ASSERT_GT(frames.back().width, 0) << f;
    }
    const std::vector<double> t = {4.0, 2.56, 1.28, 0.64};
    auto rec = response::recover_response_debevec(frames, t);
    ASSERT_TRUE(rec.ok()) << rec.error();
    auto r = refine_response(frames, t, rec->curve);
    ASSERT_TRUE(r.ok()) << r.error();
    double max_d2 = 0.0;
    for (const auto& g : r->curve.g) {
        for (size_t z = 32; z <= 240; ++z) {
            max_d2 = std::max(max_d2, std::abs(g[z - 1] - 2 * g[z] + g[z + 1]));
        }
    }
    std::printf(
        "Nikon D90: %s; max |g''| over z = 32..240: %.4f\n", r->report.to_string().c_str(), max_d2);
    EXPECT_LT(r->report.rms_after, 0.9 * r->report.rms_before);
    EXPECT_LT(max_d2, 0.03);
    EXPECT_TRUE(non_decreasing(r->curve));
}

TEST(Refine, PointSampledBigFramesGiveTheSameCurve) {
    Uffizi u = uffizi_stack();
    const ResponseCurve bent = bent_curve(u.stack.truth);
    RefineParams all;
    all.max_pixels = 0;
    RefineParams sampled;
    sampled.max_pixels = u.stack.frames[0].pixel_count() / 4;  // every 2nd pixel
    auto a = refine_response(u.stack.frames, u.stack.exposure_values, bent, all);
    auto b = refine_response(u.stack.frames, u.stack.exposure_values, bent, sampled);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->report.pixel_step, 1);
    EXPECT_EQ(b->report.pixel_step, 2);
    EXPECT_NE(b->report.to_string().find("pixel grid step 2"), std::string::npos);
    EXPECT_LT(b->report.observations, a->report.observations / 3);
    const double apart = worst_channel_error(a->curve, b->curve);
    std::printf("every 2nd pixel vs all: curves %.4f apart; error vs truth %.4f / %.4f\n",
                apart,
                worst_channel_error(b->curve, u.stack.truth),
                worst_channel_error(a->curve, u.stack.truth));
    // A quarter of a small image's 32,768 pixels: the curves differ by sampling noise only.
    EXPECT_LT(apart, 0.01);
    EXPECT_LT(worst_channel_error(b->curve, u.stack.truth),
              worst_channel_error(a->curve, u.stack.truth) + 0.003);
}

TEST(Refine, ARefitThatDoesNotHelpIsUndone) {
    // Noise-free frames through the true response: nothing to correct, and the regression on
    // the quantised merged map would only add error, so the curve comes back as given.
    Image truth = test::load_radiance_hdr(test::shared_data("hdr/uffizi.hdr"));
    test::SyntheticStackParams sp;
    sp.frames = 5;
    sp.full_well = 0;
    sp.read_noise = 0;
    test::SyntheticStack s = test::make_synthetic_stack(truth, sp);
    auto r = refine_response(s.frames, s.exposure_values, s.truth);
    ASSERT_TRUE(r.ok()) << r.error();
    std::printf("noise-free, true curve: %s\n", r->report.to_string().c_str());
    EXPECT_EQ(r->report.iterations, 0);
    EXPECT_EQ(r->curve.g, s.truth.g);
    EXPECT_EQ(r->report.rms_after, r->report.rms_before);
    EXPECT_NE(r->report.to_string().find("kept as given"), std::string::npos);

    // Two frames of a noisy stack: whatever the rounds do, the result is never worse than
    // the curve it started from.
    Uffizi u = uffizi_stack();
    const std::vector<CodeImage> two = {u.stack.frames[2], u.stack.frames[3]};
    const std::vector<double> t = {u.stack.exposure_values[2], u.stack.exposure_values[3]};
    for (const ResponseCurve& start : {u.stack.truth, bent_curve(u.stack.truth)}) {
        RefineParams p;
        p.iterations = 4;
        auto r2 = refine_response(two, t, start, p);
        ASSERT_TRUE(r2.ok()) << r2.error();
        std::printf("two frames: %s\n", r2->report.to_string().c_str());
        EXPECT_LE(r2->report.rms_after, r2->report.rms_before);
        EXPECT_LE(r2->report.iterations, 4);
    }
    // From the bent curve the rounds do help: back to what the true curve gives.
    auto from_bent = refine_response(two, t, bent_curve(u.stack.truth));
    auto from_truth = refine_response(two, t, u.stack.truth);
    ASSERT_TRUE(from_bent.ok() && from_truth.ok());
    EXPECT_GE(from_bent->report.iterations, 1);
    EXPECT_LT(from_bent->report.rms_after, 0.5 * from_bent->report.rms_before);
    EXPECT_LT(from_bent->report.rms_after, from_truth->report.rms_after + 0.05);
}

TEST(Refine, SameCurveForAnyThreadCount) {
    Uffizi u = uffizi_stack();
    RefineParams one;
    one.merge.threads = 1;
    RefineParams two;
    two.merge.threads = 2;
    RefineParams all;  // threads = 0: oneTBB's default
    auto a = refine_response(u.stack.frames, u.stack.exposure_values, u.stack.truth, one);
    auto b = refine_response(u.stack.frames, u.stack.exposure_values, u.stack.truth, two);
    auto c = refine_response(u.stack.frames, u.stack.exposure_values, u.stack.truth, all);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(a->curve.g, b->curve.g);
    EXPECT_EQ(a->curve.g, c->curve.g);
    EXPECT_EQ(a->report.rms_after, c->report.rms_after);
}

TEST(RefineBadInput, ParamsFramesAndStacksWithNothingToFit) {
    Uffizi u = uffizi_stack();
    const auto& f = u.stack.frames;
    const auto& t = u.stack.exposure_values;
    auto fails_with = [&](const RefineParams& p, const std::string& what) {
        auto r = refine_response(f, t, u.stack.truth, p);
        ASSERT_FALSE(r.ok()) << what;
        EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error();
    };
    RefineParams p;
    p.iterations = 0;
    fails_with(p, "iterations");
    p = {};
    p.smoothness = -1;
    fails_with(p, "smoothness");
    p.smoothness = std::nan("");
    fails_with(p, "smoothness");
    p = {};
    p.exposure_bins = 10;
    fails_with(p, "exposure_bins");
    p = {};
    p.merge.shifts = {Shift{}, Shift{}};
    fails_with(p, "shifts");

    // What merge_exposures rejects: frames of different sizes, a response that does not fit.
    std::vector<CodeImage> odd(f.begin(), f.end());
    odd[2].width -= 1;
    odd[2].data.resize(odd[2].data.size() - 3 * static_cast<size_t>(odd[2].height));
    EXPECT_FALSE(refine_response(odd, t, u.stack.truth).ok());
    EXPECT_FALSE(refine_response(f, t, ResponseCurve::linear(512)).ok());

    // Every frame clipped white, or nearly black: nothing to fit, so not an error (merging
    // such a stack works, with its fallbacks): the curve comes back as given.
    for (uint16_t code : {uint16_t{255}, uint16_t{4}}) {
        std::vector<CodeImage> flat(f.begin(), f.end());
        for (CodeImage& w : flat) {
            std::fill(w.data.begin(), w.data.end(), code);
        }
        auto r = refine_response(flat, t, u.stack.truth);
        ASSERT_TRUE(r.ok()) << r.error();
        EXPECT_EQ(r->curve.g, u.stack.truth.g);
        EXPECT_EQ(r->report.iterations, 0);
        EXPECT_EQ(r->report.observations, 0u);
        EXPECT_NE(r->report.to_string().find("no sample"), std::string::npos);
    }
}

}  // namespace
}  // namespace hdr::merge
