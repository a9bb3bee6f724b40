// SPDX-License-Identifier: MIT
// Ghost-free merging (deghost.h): synthetic stacks of a scene with moving objects, rendered
// from a known radiance map (tests/support/moving_stack.h), against the three bounds of
// issue #17, and the frame-weight plumbing of the merge that it relies on.

#include "hdr/merge/deghost.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hdr/merge/merge.h"
#include "hdr/merge/stack.h"

#include "merge/merge_test_util.h"
#include "support/held_out.h"
#include "support/moving_stack.h"
#include "support/reexposure.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::merge {
namespace {

/// RMS of ln(merged) − ln(scale · truth) over the samples where mask is set (the merge with the
/// true response is in units of scale · radiance, so no constant is removed).
double log_rms(const Image& merged,
               const Image& truth,
               double scale,
               const std::vector<uint8_t>& sample_mask) {
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < sample_mask.size(); ++i) {
        if (!sample_mask[i]) {
            continue;
        }
        const double m = std::max(1e-12, static_cast<double>(merged.data()[i]));
        const double d = std::log(m) - std::log(scale * truth.data()[i]);
        sum += d * d;
        ++n;
    }
    return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

/// Frame `k` alone through the response: exp(g(Z)) / Δt.
Image single_frame(const test::SyntheticStack& s, size_t k) {
    const CodeImage& f = s.frames[k];
    Image out(f.width, f.height, f.channels);
    for (size_t i = 0; i < f.data.size(); ++i) {
        out.data()[i] =
            static_cast<float>(std::exp(s.truth.g[i % 3][f.data[i]]) / s.exposure_values[k]);
    }
    return out;
}

/// Samples where `pixels` is set (per pixel) and `samples` too (per sample).
std::vector<uint8_t> both(const std::vector<uint8_t>& pixels, const std::vector<uint8_t>& samples) {
    std::vector<uint8_t> m(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) {
        m[i] = pixels[i / 3] && samples[i];
    }
    return m;
}

/// Pixels where every channel of frame k is well exposed (neither black nor at or above the
/// merge's saturation cutoff): where "the reference saw the scene".
std::vector<uint8_t> well_exposed(const CodeImage& f) {
    std::vector<uint8_t> m(f.pixel_count(), 1);
    for (size_t i = 0; i < f.data.size(); ++i) {
        if (f.data[i] < 1 || f.data[i] >= 240) {
            m[i / 3] = 0;
        }
    }
    return m;
}

std::vector<uint8_t> negate(std::vector<uint8_t> m) {
    for (uint8_t& v : m) {
        v = !v;
    }
    return m;
}

/// The scene of the issue: objects that move between frames (bright, dark, fast, slow) and
/// two that appear in one frame only (one in the longest exposure, the strongest in the merge,
/// and one in the shortest).
std::vector<test::MovingObject> moving_objects() {
    std::vector<test::MovingObject> o(5);
    o[0] = {60, 50, 13, 14, 0, {2.5, 2.0, 1.6}, -1};
    o[1] = {170, 110, 10, -6, 9, {0.35, 0.4, 0.5}, -1};
    o[2] = {120, 40, 8, 3, 3, {1.2, 1.0, 0.8}, -1};
    o[3] = {150, 135, 12, 0, 0, {0.6, 0.7, 0.9}, 4};
    o[4] = {40, 125, 11, 0, 0, {8.0, 6.0, 5.0}, 0};
    return o;
}

struct Scenario {
    test::MovingStack ms;
    test::SyntheticStackParams camera;
};

Scenario make_scenario() {
    Scenario s;
    const Image background = test::make_procedural_radiance(240, 160, 3.0, 11);
    s.camera.frames = 5;
    s.camera.stops = 1.5;
    s.camera.seed = 5;
    s.ms = test::make_moving_stack(background, moving_objects(), s.camera);
    return s;
}

Image merged(const test::SyntheticStack& s, const MergeParams& mp) {
    auto r = merge_exposures(s.frames, s.exposure_values, s.truth, mp);
    EXPECT_TRUE(r.ok()) << r.error();
    return r.ok() ? r->radiance : Image();
}

TEST(Deghost, MovingObjectsMeetTheIssueBounds) {
    const Scenario sc = make_scenario();
    const test::MovingStack& ms = sc.ms;
    const test::SyntheticStack& st = ms.stack;

    auto dg = deghost_weights(st.frames, st.exposure_values, st.truth);
    ASSERT_TRUE(dg.ok()) << dg.error();
    const int ref = dg->report.reference;
    EXPECT_EQ(ref, 2) << dg->report.to_string();  // the middle frame is the best exposed

    MergeParams with;
    with.frame_weights = dg->weights;
    const Image ghost_free = merged(st, with);
    const Image blended = merged(st, {});
    const Image still_plain = merged(ms.still, {});
    const Image ref_alone = single_frame(st, static_cast<size_t>(ref));
    const Image& truth = ms.scenes[static_cast<size_t>(ref)];
    const std::vector<uint8_t> exposed = test::exposed_samples(truth, st);

    // 1. Moving regions, where the reference is well exposed (it saw the scene there).
    std::vector<uint8_t> moving_seen = ms.moving;
    const std::vector<uint8_t> ref_ok = well_exposed(st.frames[static_cast<size_t>(ref)]);
    for (size_t i = 0; i < moving_seen.size(); ++i) {
        moving_seen[i] = moving_seen[i] && ref_ok[i];
    }
    const std::vector<uint8_t> m_moving = both(moving_seen, exposed);
    const double e_single = log_rms(ref_alone, truth, st.scale, m_moving);
    const double e_moving = log_rms(ghost_free, truth, st.scale, m_moving);
    const double e_moving_blend = log_rms(blended, truth, st.scale, m_moving);

    // 2. Static regions, against the same stack without the objects.
    const std::vector<uint8_t> m_static = both(negate(ms.moving), exposed);
    const double e_static = log_rms(ghost_free, truth, st.scale, m_static);
    const double e_static_still = log_rms(still_plain, truth, st.scale, m_static);

    std::printf(
        "[deghost] moving regions (%zu samples): ghost-free %.4f, reference alone %.4f "
        "(ratio %.3f, bound 1.5), plain merge %.4f\n",
        static_cast<size_t>(std::count(m_moving.begin(), m_moving.end(), 1)),
        e_moving,
        e_single,
        e_moving / e_single,
        e_moving_blend);
    std::printf(
        "[deghost] static regions: ghost-free %.4f, static stack %.4f (ratio %.3f, "
        "bound 1.2)\n[deghost] %s\n",
        e_static,
        e_static_still,
        e_static / e_static_still,
        dg->report.to_string().c_str());
    EXPECT_LE(e_moving, 1.5 * e_single);
    EXPECT_LE(e_static, 1.2 * e_static_still);
    // The bounds can fail: without deghosting the moving regions are far off.
    EXPECT_GT(e_moving_blend, 3.0 * e_single);

    // The object seen only in the longest frame is gone: its footprint is rejected wherever
    // that frame is well exposed (clipped codes have no weight in the merge anyway).
    const Image& w4 = dg->weights[4];
    const std::vector<uint8_t>& foot4 = ms.footprint[4];
    const std::vector<uint8_t> seen4 = well_exposed(st.frames[4]);
    double w_in = 0;
    size_t n_in = 0;
    for (size_t i = 0; i < foot4.size(); ++i) {
        if (foot4[i] && seen4[i] && !ms.footprint[static_cast<size_t>(ref)][i]) {
            w_in += w4.data()[i];
            ++n_in;
        }
    }
    ASSERT_GT(n_in, 0u);
    EXPECT_LT(w_in / static_cast<double>(n_in), 0.05);
}

TEST(Deghost, StaticStackUnchangedWithinNoise) {
    const Scenario sc = make_scenario();
    const test::SyntheticStack& still = sc.ms.still;
    auto dg = deghost_weights(still.frames, still.exposure_values, still.truth);
    ASSERT_TRUE(dg.ok()) << dg.error();
    MergeParams with;
    with.frame_weights = dg->weights;
    const Image a = merged(still, with);
    const Image b = merged(still, {});
    const Image& truth = sc.ms.scenes[0];  // any frame's scene outside the objects
    const std::vector<uint8_t> exposed =
        both(negate(sc.ms.moving), test::exposed_samples(truth, still));
    const double ea = log_rms(a, truth, still.scale, exposed);
    const double eb = log_rms(b, truth, still.scale, exposed);
    double max_rejected = 0;
    for (double f : dg->report.rejected_fraction) {
        max_rejected = std::max(max_rejected, f);
    }
    std::printf(
        "[deghost] static stack: with deghosting %.5f, without %.5f (ratio %.4f), most "
        "rejected in a frame %.3f%%\n",
        ea,
        eb,
        ea / eb,
        100.0 * max_rejected);
    EXPECT_LE(ea, 1.02 * eb);
    EXPECT_LT(max_rejected, 0.005) << dg->report.to_string();
}

TEST(Deghost, FitsTheCameraNoiseModel) {
    // The synthetic camera (synthetic_stack.h) in units of its true response's X (X = 1 at the
    // full well): var X = X / full_well + (read_noise / full_well)^2. 16-bit frames so that
    // quantisation does not hide the read noise.
    const Image scene = test::make_procedural_radiance(200, 150, 3.0, 3);
    test::SyntheticStackParams p;
    p.bits = 16;
    p.full_well = 4000;
    p.read_noise = 8;
    const test::SyntheticStack s = test::make_synthetic_stack(scene, p);
    auto dg = deghost_weights(s.frames, s.exposure_values, s.truth);
    ASSERT_TRUE(dg.ok()) << dg.error();
    const NoiseModel& n = dg->report.noise;
    std::printf("[deghost] fitted %s (truth photon %.3g, read %.3g)\n",
                n.to_string().c_str(),
                1.0 / p.full_well,
                std::pow(p.read_noise / p.full_well, 2));
    EXPECT_NEAR(n.photon, 1.0 / p.full_well, 0.25 / p.full_well);
    EXPECT_LT(n.relative, 1e-3);
}

TEST(Deghost, ReferenceCanBeChosenAndIsChecked) {
    const Scenario sc = make_scenario();
    const test::SyntheticStack& st = sc.ms.stack;
    DeghostParams p;
    p.reference = 1;
    auto dg = deghost_weights(st.frames, st.exposure_values, st.truth, {}, p);
    ASSERT_TRUE(dg.ok()) << dg.error();
    EXPECT_EQ(dg->report.reference, 1);
    for (float v : dg->weights[1].data()) {
        ASSERT_EQ(v, 1.0f);
    }
    p.reference = 5;
    auto bad = deghost_weights(st.frames, st.exposure_values, st.truth, {}, p);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
    p.reference = -1;
    p.reject = p.accept;
    EXPECT_EQ(deghost_weights(st.frames, st.exposure_values, st.truth, {}, p).error().code,
              ErrorCode::kInvalidArgument);
}

TEST(Deghost, GhostMaskIsTheRejectedShare) {
    DeghostResult r;
    r.report.reference = 0;
    r.weights = {Image(2, 1, 1, 1.0f), Image(2, 1, 1, 1.0f), Image(2, 1, 1, 0.0f)};
    r.weights[1].at(1, 0) = 0.0f;
    const Image m = ghost_mask(r);
    EXPECT_FLOAT_EQ(m.at(0, 0), 0.5f);
    EXPECT_FLOAT_EQ(m.at(1, 0), 1.0f);
}

// --- The merge's frame weights (MergeParams::frame_weights), which deghosting feeds. ---

TEST(FrameWeights, ZeroWeightDropsAFrame) {
    const Image scene = test::make_procedural_radiance(64, 48, 2.0, 2);
    const test::SyntheticStack s = test::make_synthetic_stack(scene, {});
    MergeParams p;
    p.frame_weights.assign(s.frames.size(), Image(64, 48, 1, 1.0f));
    p.frame_weights[3] = Image(64, 48, 1, 0.0f);
    const Image a = merged(s, p);
    std::vector<CodeImage> fewer = s.frames;
    std::vector<double> t = s.exposure_values;
    fewer.erase(fewer.begin() + 3);
    t.erase(t.begin() + 3);
    auto b = merge_exposures(fewer, t, s.truth, {});
    ASSERT_TRUE(b.ok()) << b.error();
    // Weight by exposure divides by the longest exposure, which both stacks keep.
    for (size_t i = 0; i < a.data().size(); ++i) {
        ASSERT_NEAR(a.data()[i], b->radiance.data()[i], 1e-5f * b->radiance.data()[i]) << i;
    }
}

TEST(FrameWeights, PerChannelWeightsAndFallbackToWeightedFrames) {
    // Two frames of one pixel, both clipped in R: with frame 0 weighted 0 in R the fallback
    // takes frame 1 (the only one left), not the shortest exposure.
    CodeImage f0{1, 1, 3, 8, {255, 100, 100}};
    CodeImage f1{1, 1, 3, 8, {255, 200, 200}};
    const std::vector<CodeImage> frames = {f0, f1};
    const std::vector<double> t = {1.0, 2.0};
    const response::ResponseCurve lin = response::ResponseCurve::linear(256);
    MergeParams p;
    p.frame_weights = {Image(1, 1, 3, 1.0f), Image(1, 1, 3, 1.0f)};
    p.frame_weights[0].at(0, 0, 0) = 0.0f;
    p.frame_weights[1].at(0, 0, 1) = 0.0f;
    auto r = merge_exposures(frames, t, lin, p);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_NEAR(r->radiance.at(0, 0, 0), 1.0 / 2.0, 1e-6);            // frame 1's clipped value
    EXPECT_NEAR(r->radiance.at(0, 0, 1), 100.0 / 255.0 / 1.0, 1e-6);  // frame 0 alone in G
    auto plain = merge_exposures(frames, t, lin, {});
    ASSERT_TRUE(plain.ok());
    EXPECT_NEAR(plain->radiance.at(0, 0, 0), 1.0, 1e-6);  // the shortest's clipped value
}

TEST(FrameWeights, BadMapsAreRejected) {
    const Image scene = test::make_procedural_radiance(16, 12, 2.0, 2);
    const test::SyntheticStack s = test::make_synthetic_stack(scene, {});
    MergeParams p;
    p.frame_weights.assign(2, Image(16, 12, 1, 1.0f));
    EXPECT_EQ(merge_exposures(s.frames, s.exposure_values, s.truth, p).error().code,
              ErrorCode::kInvalidArgument);
    p.frame_weights.assign(s.frames.size(), Image(16, 11, 1, 1.0f));
    EXPECT_EQ(merge_exposures(s.frames, s.exposure_values, s.truth, p).error().code,
              ErrorCode::kInvalidArgument);
    p.frame_weights.assign(s.frames.size(), Image(16, 12, 2, 1.0f));
    EXPECT_EQ(merge_exposures(s.frames, s.exposure_values, s.truth, p).error().code,
              ErrorCode::kInvalidArgument);
    p.frame_weights.assign(s.frames.size(), Image(16, 12, 1, 1.0f));
    p.frame_weights[1].at(3, 3) = -1.0f;
    EXPECT_EQ(merge_exposures(s.frames, s.exposure_values, s.truth, p).error().code,
              ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace hdr::merge

namespace hdr::merge {
namespace {

TEST(MergeFramesDeghost, RecoveredResponseMeetsTheBoundsToo) {
    // The whole chain as hdr-merge runs it: the response recovered from the moving stack
    // itself (without the pixels rank_motion_mask finds moving), refined, then deghosting.
    // Errors after removing each channel's scale (a recovered response has its own).
    const Scenario sc = make_scenario();
    const test::MovingStack& ms = sc.ms;
    const test::SyntheticStack& st = ms.stack;
    StackMergeParams sp;
    auto plain = merge_frames(st.frames, st.exposure_values, sp);
    ASSERT_TRUE(plain.ok()) << plain.error();
    EXPECT_FALSE(plain->deghost.has_value());
    EXPECT_FALSE(plain->misalignment_detected);  // moving objects are not camera shake
    sp.deghost = true;
    auto dg = merge_frames(st.frames, st.exposure_values, sp);
    ASSERT_TRUE(dg.ok()) << dg.error();
    ASSERT_TRUE(dg->deghost.has_value());
    const int ref = dg->deghost->report.reference;
    EXPECT_EQ(ref, 2);
    EXPECT_EQ(dg->deghost->weights.size(), st.frames.size());
    auto still = merge_frames(ms.still.frames, ms.still.exposure_values, StackMergeParams{});
    ASSERT_TRUE(still.ok()) << still.error();

    const Image& truth = ms.scenes[static_cast<size_t>(ref)];
    const std::vector<uint8_t> exposed = test::exposed_samples(truth, st);
    std::vector<uint8_t> moving_seen = ms.moving;
    const std::vector<uint8_t> ref_ok = well_exposed(st.frames[static_cast<size_t>(ref)]);
    for (size_t i = 0; i < moving_seen.size(); ++i) {
        moving_seen[i] = moving_seen[i] && ref_ok[i];
    }
    const std::vector<uint8_t> m_moving = both(moving_seen, exposed);
    const std::vector<uint8_t> m_static = both(negate(ms.moving), exposed);
    test::SyntheticStack with_curve = st;
    with_curve.truth = dg->curve;
    const Image ref_alone = single_frame(with_curve, static_cast<size_t>(ref));
    const double e_single = test::log_rms_after_scale(ref_alone, truth, m_moving);
    const double e_moving = test::log_rms_after_scale(dg->merged.radiance, truth, m_moving);
    const double e_blend = test::log_rms_after_scale(plain->merged.radiance, truth, m_moving);
    const double e_static = test::log_rms_after_scale(dg->merged.radiance, truth, m_static);
    const double e_still = test::log_rms_after_scale(still->merged.radiance, truth, m_static);
    const double e_static_plain =
        test::log_rms_after_scale(plain->merged.radiance, truth, m_static);
    std::printf(
        "[deghost] merge_frames (recovered response): moving regions %.4f, reference "
        "alone %.4f (ratio %.3f, bound 1.5), without deghosting %.4f; static regions "
        "%.4f, static stack %.4f (ratio %.3f, bound 1.2), without deghosting %.4f\n",
        e_moving,
        e_single,
        e_moving / e_single,
        e_blend,
        e_static,
        e_still,
        e_static / e_still,
        e_static_plain);
    EXPECT_LE(e_moving, 1.5 * e_single);
    EXPECT_LE(e_static, 1.2 * e_still);
    // Without deghosting the moving objects also spoil the response, and so the static parts.
    EXPECT_GT(e_static_plain, 2.0 * e_still);

    sp.deghosting.reference = 3;
    auto r3 = merge_frames(st.frames, st.exposure_values, sp);
    ASSERT_TRUE(r3.ok()) << r3.error();
    EXPECT_EQ(r3->deghost->report.reference, 3);
    sp.deghosting.reference = 7;
    EXPECT_EQ(merge_frames(st.frames, st.exposure_values, sp).error().code,
              ErrorCode::kInvalidData);
}

TEST(MergeFramesDeghost, RankMotionMaskFindsTheObjectsWithoutAResponse) {
    const Scenario sc = make_scenario();
    auto m = rank_motion_mask(sc.ms.stack.frames, sc.ms.stack.exposure_values);
    ASSERT_TRUE(m.ok()) << m.error();
    size_t flagged = 0;
    size_t flagged_moving = 0;
    for (size_t i = 0; i < m->pixel_count(); ++i) {
        flagged += m->data()[i] > 0.0f;
        flagged_moving += m->data()[i] > 0.0f && sc.ms.moving[i];
    }
    const size_t moving =
        static_cast<size_t>(std::count(sc.ms.moving.begin(), sc.ms.moving.end(), 1));
    auto still = rank_motion_mask(sc.ms.still.frames, sc.ms.still.exposure_values);
    ASSERT_TRUE(still.ok()) << still.error();
    size_t flagged_still = 0;
    for (float v : still->data()) {
        flagged_still += v > 0.0f;
    }
    std::printf(
        "[deghost] rank motion mask: %zu of %zu moving pixels flagged, %zu pixels in "
        "all; %zu on the static stack (of %zu)\n",
        flagged_moving,
        moving,
        flagged,
        flagged_still,
        still->pixel_count());
    EXPECT_GT(flagged_moving, moving * 7 / 10);
    EXPECT_LT(flagged_still, still->pixel_count() / 100);
}

}  // namespace
}  // namespace hdr::merge

// --- The real stacks: deghosting and warped alignment on photographs (all static but St. Louis,
// which is hand-held), measured by re-exposure (in-sample: every frame predicted by the map). ---

namespace hdr::merge {
namespace {

/// A real stack of support/held_out.h (its frames and exposure values) and the size this test
/// loads it at.
struct RealCase {
    const char* name;
    int downscale;
};

class RealStacksDeghost : public ::testing::TestWithParam<RealCase> {};

TEST_P(RealStacksDeghost, DeghostingAndWarpsKeepTheMapPredictive) {
    const RealCase& rc = GetParam();
    const test::RealStackSpec& spec = test::real_stack(rc.name);
    const std::vector<double>& times = spec.exposures;
    std::vector<CodeImage> frames;
    for (const char* f : spec.files) {
        frames.push_back(test::load_codes(
            test::shared_data(std::string("stacks/") + rc.name + "/" + f), rc.downscale));
        ASSERT_GT(frames.back().width, 0) << f;
    }
    auto run = [&](bool deghost, AlignModel model) {
        StackMergeParams sp;
        sp.deghost = deghost;
        if (model != AlignModel::kTranslation) {
            sp.align = true;
            sp.alignment.model = model;
        }
        auto r = merge_frames(frames, times, sp);
        EXPECT_TRUE(r.ok()) << r.error();
        return r;
    };
    auto plain = run(false, AlignModel::kTranslation);
    auto dg = run(true, AlignModel::kTranslation);
    auto dgh = run(true, AlignModel::kHomography);
    ASSERT_TRUE(plain.ok() && dg.ok() && dgh.ok());
    // Each map re-exposed into the frames it was merged from (aligned, when aligned).
    auto score = [&](const StackMergeResult& r) {
        std::vector<CodeImage> used;
        std::vector<double> t;
        for (int k : r.kept) {
            used.push_back(frames[static_cast<size_t>(k)]);
            t.push_back(times[static_cast<size_t>(k)]);
        }
        if (r.alignment && r.alignment->model != AlignModel::kTranslation) {
            AlignReport kept_report = *r.alignment;
            auto w = warp_frames(frames, kept_report);
            EXPECT_TRUE(w.ok());
            return test::reexposure_rms(r.merged.radiance, r.curve, w->frames, t);
        }
        if (r.alignment) {
            std::vector<Shift> shifts;
            for (int k : r.kept) {
                shifts.push_back(r.alignment->frames[static_cast<size_t>(k)].shift);
            }
            // Re-expose the map's common region into each frame's crop.
            const std::vector<CodeImage> crops = aligned_crops(used, shifts);
            int x0 = 0;
            int y0 = 0;
            for (const Shift& s : shifts) {
                x0 = std::max(x0, s.dx);
                y0 = std::max(y0, s.dy);
            }
            const Image map = Image::from_view(
                r.merged.radiance.view().crop(x0, y0, crops[0].width, crops[0].height));
            return test::reexposure_rms(map, r.curve, crops, t);
        }
        return test::reexposure_rms(r.merged.radiance, r.curve, used, t);
    };
    std::printf("[ %s ] homography alignment: %s\n", rc.name, dgh->alignment->to_string().c_str());
    const double e_plain = score(*plain);
    const double e_dg = score(*dg);
    const double e_dgh = score(*dgh);
    double worst_rejected = 0;
    for (double f : dg->deghost->report.rejected_fraction) {
        worst_rejected = std::max(worst_rejected, f);
    }
    std::printf(
        "[ %s ] re-exposure RMS code values: default %.2f, --deghost %.2f (ratio %.3f; "
        "most rejected in a frame %.1f%%), --deghost --align-model homography %.2f "
        "(%zu of %zu frames kept)\n",
        rc.name,
        e_plain,
        e_dg,
        e_dg / e_plain,
        100.0 * worst_rejected,
        e_dgh,
        dgh->kept.size(),
        frames.size());
    // Deghosting keeps the map within 15% of the default's re-exposure error.
    EXPECT_LE(e_dg, 1.15 * e_plain);
    EXPECT_LE(e_dgh, 1.25 * e_plain);
}

INSTANTIATE_TEST_SUITE_P(SharedData,
                         RealStacksDeghost,
                         ::testing::Values(RealCase{"memorial", 2},
                                           RealCase{"canon_s45", 2},
                                           RealCase{"stlouis_arch", 4},
                                           RealCase{"nikon_d90_night", 8}),
                         [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace hdr::merge
