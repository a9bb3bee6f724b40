// SPDX-License-Identifier: MIT
// merge_frames (hdr/merge/stack.h): frames in memory, the same radiance map as the calls it
// chains (align_translation, recover_response_debevec, refine_response, merge_exposures), with
// each response source, and the bad-input errors.

#include "hdr/merge/stack.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::merge {
namespace {

test::SyntheticStack make_stack(int frames = 4) {
    test::SyntheticStackParams p;
    p.frames = frames;
    return test::make_synthetic_stack(test::make_procedural_radiance(96, 64), p);
}

void expect_same(const Image& a, const Image& b) {
    ASSERT_EQ(a.width(), b.width());
    ASSERT_EQ(a.height(), b.height());
    ASSERT_EQ(a.data().size(), b.data().size());
    for (size_t i = 0; i < a.data().size(); ++i) {
        ASSERT_EQ(a.data()[i], b.data()[i]) << "sample " << i;
    }
}

TEST(MergeFrames, RecoveredResponseMatchesTheCallsItChains) {
    const test::SyntheticStack s = make_stack();
    std::vector<std::string> stages;
    StackMergeParams sp;
    auto r = merge_frames(s.frames, s.exposure_values, sp, [&](std::string_view st, double) {
        if (stages.empty() || stages.back() != st) {
            stages.emplace_back(st);
        }
    });
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_TRUE(r->calibration.has_value());
    ASSERT_TRUE(r->refinement.has_value());
    EXPECT_FALSE(r->alignment.has_value());
    EXPECT_EQ(stages, (std::vector<std::string>{"calibrating", "refining", "merging"}));
    auto rec = response::recover_response_debevec(s.frames, s.exposure_values);
    ASSERT_TRUE(rec.ok());
    auto refined = refine_response(s.frames, s.exposure_values, rec->curve);
    ASSERT_TRUE(refined.ok()) << refined.error();
    EXPECT_EQ(r->curve.g, refined->curve.g);
    EXPECT_EQ(r->refinement->rms_after, refined->report.rms_after);
    auto m = merge_exposures(s.frames, s.exposure_values, refined->curve);
    ASSERT_TRUE(m.ok());
    expect_same(r->merged.radiance, m->radiance);

    sp.refine = false;
    auto plain = merge_frames(s.frames, s.exposure_values, sp);
    ASSERT_TRUE(plain.ok()) << plain.error();
    EXPECT_FALSE(plain->refinement.has_value());
    EXPECT_EQ(plain->curve.g, rec->curve.g);
}

TEST(MergeFrames, ViewsGiveTheCodeImageResultsInEveryMode) {
    // Frames as 8-bit views (read in place for a given or linear response, copied for
    // recovery or alignment): the same curve and radiance as the CodeImage form, bit for bit.
    const test::SyntheticStack s = make_stack();
    std::vector<std::vector<uint8_t>> bytes;
    std::vector<CodeView> views;
    for (const CodeImage& f : s.frames) {
        bytes.emplace_back(f.data.begin(), f.data.end());
    }
    for (size_t k = 0; k < s.frames.size(); ++k) {
        const CodeImage& f = s.frames[k];
        views.push_back(
            {f.width, f.height, f.channels, f.bits, bytes[k].data(), nullptr, bytes[k].size()});
    }
    for (const ResponseSource src :
         {ResponseSource::kGiven, ResponseSource::kLinear, ResponseSource::kRecover}) {
        for (const bool align : {false, true}) {
            // Without the misalignment check a recovered response is fitted on the views in
            // place (recover_response_debevec's and refine_response's CodeView forms), with
            // refinement on the whole frames and on a point sample (max_pixels below them).
            for (const size_t refine_pixels : {size_t{1} << 20, size_t{1000}}) {
                for (const bool detect : {true, false}) {
                    StackMergeParams sp;
                    sp.response = src;
                    sp.response_curve = s.truth;
                    sp.align = align;
                    sp.detect_misalignment = detect;
                    sp.refinement.max_pixels = refine_pixels;
                    auto a = merge_frames(s.frames, s.exposure_values, sp);
                    auto b = merge_frames(std::span<const CodeView>(views), s.exposure_values, sp);
                    ASSERT_TRUE(a.ok() && b.ok()) << static_cast<int>(src) << " " << align;
                    EXPECT_EQ(a->curve.g, b->curve.g);
                    EXPECT_EQ(a->kept, b->kept);
                    expect_same(a->merged.radiance, b->merged.radiance);
                    if (src == ResponseSource::kRecover) {
                        ASSERT_TRUE(a->refinement && b->refinement);
                        EXPECT_EQ(a->refinement->pixel_step, b->refinement->pixel_step);
                        EXPECT_EQ(a->refinement->rms_after, b->refinement->rms_after);
                    }
                }
            }
        }
    }
    // The counts are checked the same way.
    auto few = merge_frames(std::span<const CodeView>(views).first(1), s.exposure_values);
    ASSERT_FALSE(few.ok());
    EXPECT_EQ(few.error().code, ErrorCode::kInvalidArgument);
    // Malformed views recovered in place (no misalignment check) give the CodeImage form's
    // error, not an abort while the radiance map is made ahead.
    StackMergeParams in_place;
    in_place.detect_misalignment = false;
    std::vector<CodeImage> bad_frames = s.frames;
    std::vector<CodeView> bad = views;
    bad_frames[1].channels = 4;
    bad[1].channels = 4;
    bad_frames[1].data.resize(bad_frames[1].pixel_count() * 4);
    bad[1].size = bad_frames[1].data.size();
    bytes[1].resize(bad[1].size);
    bad[1].codes8 = bytes[1].data();
    auto a = merge_frames(bad_frames, s.exposure_values, in_place);
    auto b = merge_frames(std::span<const CodeView>(bad), s.exposure_values, in_place);
    ASSERT_FALSE(a.ok());
    ASSERT_FALSE(b.ok());
    EXPECT_EQ(a.error().to_string(), b.error().to_string());
    bad = views;
    bad[0].channels = 0;  // no Image of frame 0's shape exists
    auto shapeless = merge_frames(std::span<const CodeView>(bad), s.exposure_values, in_place);
    ASSERT_FALSE(shapeless.ok());
    EXPECT_EQ(shapeless.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(shapeless.error().message.find("0 channels"), std::string::npos) << shapeless.error();
}

TEST(MergeFrames, LinearWithAlignmentAndAGivenResponse) {
    const test::SyntheticStack s = make_stack();
    StackMergeParams sp;
    sp.response = ResponseSource::kLinear;
    sp.align = true;
    sp.merge.confidence = true;
    auto lin = merge_frames(s.frames, s.exposure_values, sp);
    ASSERT_TRUE(lin.ok()) << lin.error();
    EXPECT_FALSE(lin->calibration.has_value());
    ASSERT_TRUE(lin->alignment.has_value());
    auto a = align_translation(s.frames, s.exposure_values);
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a->shifts, (std::vector<Shift>(4, Shift{0, 0})));  // synthetic frames line up
    MergeParams mp = sp.merge;
    mp.shifts = a->shifts;
    auto m = merge_exposures(s.frames, s.exposure_values, response::ResponseCurve::linear(256), mp);
    ASSERT_TRUE(m.ok());
    expect_same(lin->merged.radiance, m->radiance);
    expect_same(lin->merged.confidence, m->confidence);

    StackMergeParams gp;
    gp.response = ResponseSource::kGiven;
    gp.response_curve = s.truth;
    auto given = merge_frames(s.frames, s.exposure_values, gp);
    ASSERT_TRUE(given.ok()) << given.error();
    EXPECT_EQ(given->curve.g, s.truth.g);
    auto ideal = merge_exposures(s.frames, s.exposure_values, s.truth);
    ASSERT_TRUE(ideal.ok());
    expect_same(given->merged.radiance, ideal->radiance);
}

TEST(MergeFrames, BadInput) {
    const test::SyntheticStack s = make_stack(3);
    const std::vector<double>& t = s.exposure_values;
    auto one = merge_frames(std::span(s.frames).first(1), std::span(t).first(1));
    ASSERT_FALSE(one.ok());
    EXPECT_EQ(one.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(one.error().message.find("at least two"), std::string::npos) << one.error();
    auto counts = merge_frames(s.frames, std::span(t).first(2));
    ASSERT_FALSE(counts.ok());
    EXPECT_EQ(counts.error().code, ErrorCode::kInvalidArgument);
    // A given response with more levels than 8-bit frames have codes.
    StackMergeParams gp;
    gp.response = ResponseSource::kGiven;
    gp.response_curve = response::ResponseCurve::linear(1024);
    auto misfit = merge_frames(s.frames, t, gp);
    ASSERT_FALSE(misfit.ok());
    EXPECT_EQ(misfit.error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(misfit.error().message.rfind("response: ", 0), 0u) << misfit.error();
    // A non-positive exposure value: the merge's error, naming the frame.
    std::vector<double> bad = t;
    bad[2] = 0.0;
    auto d = merge_frames(s.frames, bad);
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.error().message.find("frame 2"), std::string::npos) << d.error();
    // Every frame at one exposure value leaves no range to recover or merge over (two frames
    // sharing a value are data: MergeBadInput.EqualExposuresAreData).
    auto same = merge_frames(s.frames, std::vector<double>(t.size(), t[1]));
    ASSERT_FALSE(same.ok());
    EXPECT_NE(same.error().message.find("exposure values are equal"), std::string::npos)
        << same.error();
}

}  // namespace
}  // namespace hdr::merge
