// SPDX-License-Identifier: MIT
// Translation alignment (Ward 2003 median threshold bitmaps, with percentile thresholds and
// guards for near-black frames): known shifts on synthetic stacks, and the real stacks.

#include "hdr/merge/align.h"

#include <cstdio>

#include <gtest/gtest.h>

#include "merge/merge_test_util.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::merge {
namespace {

Image crop(const Image& im, int x0, int y0, int w, int h) {
    return Image::from_view(im.view().crop(x0, y0, w, h));
}

/// Frame k shows the scene moved so that applying `shifts[k]` lines it up: frame_k(x, y) =
/// scene(x + dx_k + m, y + dy_k + m).
std::vector<CodeImage> shifted_stack(const Image& scene,
                                     const std::vector<Shift>& shifts,
                                     int m,
                                     std::vector<double>* times) {
    const int w = scene.width() - 2 * m;
    const int h = scene.height() - 2 * m;
    test::SyntheticStackParams sp;
    sp.frames = static_cast<int>(shifts.size());
    std::vector<CodeImage> frames;
    for (size_t k = 0; k < shifts.size(); ++k) {
        Image c = crop(scene, m + shifts[k].dx, m + shifts[k].dy, w, h);
        test::SyntheticStack s = test::make_synthetic_stack(c, sp);
        frames.push_back(s.frames[k]);
        *times = s.exposure_values;
    }
    return frames;
}

void expect_relative_shifts(const AlignResult& a, const std::vector<Shift>& truth) {
    const AlignReport& r = a.report;
    ASSERT_EQ(a.shifts.size(), truth.size());
    const Shift ref = truth[static_cast<size_t>(r.reference)];
    for (size_t k = 0; k < truth.size(); ++k) {
        const Shift want{truth[k].dx - ref.dx, truth[k].dy - ref.dy};
        EXPECT_EQ(r.frames[k].shift, want) << "frame " << k << "\n" << r.to_string();
        EXPECT_EQ(a.shifts[k], want) << "frame " << k;
        EXPECT_TRUE(r.frames[k].trusted) << r.to_string();
    }
}

TEST(Align, RecoversKnownShiftsOnRealRadianceMap) {
    Image scene = test::load_radiance_hdr(test::shared_data("hdr/uffizi.hdr"));
    ASSERT_FALSE(scene.empty());
    const std::vector<Shift> truth = {{3, -2}, {0, 0}, {-5, 1}, {7, 4}, {-2, -6}};
    std::vector<double> times;
    std::vector<CodeImage> frames = shifted_stack(scene, truth, 8, &times);
    auto r = align_translation(frames, times);
    ASSERT_TRUE(r.ok()) << r.error();
    expect_relative_shifts(*r, truth);
}

TEST(Align, RecoversKnownShiftsOnHighDynamicRangeScene) {
    // Grace Cathedral spans ~15 stops: the outer frames are mostly black or clipped.
    Image scene = test::load_radiance_hdr(test::shared_data("hdr/grace.hdr"));
    ASSERT_FALSE(scene.empty());
    const std::vector<Shift> truth = {{6, 4}, {-5, 3}, {0, 0}, {4, -7}, {-3, -2}};
    std::vector<double> times;
    std::vector<CodeImage> frames = shifted_stack(scene, truth, 8, &times);
    auto r = align_translation(frames, times);
    ASSERT_TRUE(r.ok()) << r.error();
    expect_relative_shifts(*r, truth);
}

TEST(Align, ZeroShiftsForAlignedFramesAndExplicitReference) {
    Image scene = test::make_procedural_radiance(200, 150, 3.0, 4);
    test::SyntheticStack s = test::make_synthetic_stack(scene, {});
    AlignParams p;
    p.reference = 0;
    auto r = align_translation(s.frames, s.exposure_values, p);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->report.reference, 0);
    for (const FrameAlignment& f : r->report.frames) {
        EXPECT_EQ(f.shift, Shift{}) << r->report.to_string();
    }
}

TEST(Align, StLouisArchNeedsAboutEightPixels) {
    // Handheld: the two darkest frames are off by about 8 px (README of the stack). They are
    // nearly black (median grey 1 and 2), where a median threshold is noise.
    const std::string dir = "stacks/stlouis_arch/";
    const std::vector<std::string> names = {"StLouisArchMultExpEV-4.72.jpeg",
                                            "StLouisArchMultExpEV-1.82.jpeg",
                                            "StLouisArchMultExpEV+1.51.jpeg",
                                            "StLouisArchMultExpEV+4.09.jpeg"};
    const std::vector<double> times = {1.0 / 30, 0.25, 2.5, 15.0};
    std::vector<CodeImage> frames;
    for (const std::string& n : names) {
        frames.push_back(test::load_codes(test::shared_data(dir + n)));
        ASSERT_GT(frames.back().width, 0);
    }
    AlignParams p;
    p.reference = 2;
    auto r = align_translation(frames, times, p);
    ASSERT_TRUE(r.ok()) << r.error();
    std::printf("%s\n", r->report.to_string().c_str());
    for (int k : {0, 1}) {
        const Shift s = r->report.frames[static_cast<size_t>(k)].shift;
        const double mag = std::hypot(s.dx, s.dy);
        EXPECT_TRUE(r->report.frames[static_cast<size_t>(k)].trusted);
        EXPECT_GE(mag, 5.0) << "frame " << k;
        EXPECT_LE(mag, 11.0) << "frame " << k;
    }
    const Shift s3 = r->report.frames[3].shift;
    EXPECT_LE(std::abs(s3.dx) + std::abs(s3.dy), 3);
}

TEST(Align, NearBlackFramesOfTripodStackDoNotGetBogusShifts) {
    // Canon S45, tripod: OpenCV's AlignMTB gives 17-59 px for the 5 darkest frames (stack
    // README). Ours must keep every frame within a pixel of zero, flagging the ones it cannot
    // measure. Half resolution keeps the test fast.
    std::vector<CodeImage> frames;
    std::vector<double> times = {
        13, 10, 4, 3.2, 1, 0.8, 0.3, 0.25, 1.0 / 60, 1.0 / 80, 1.0 / 320, 1.0 / 400, 1.0 / 1000};
    for (int i = 1; i <= 13; ++i) {
        char name[64];
        std::snprintf(name, sizeof name, "stacks/canon_s45/img%02d.jpg", i);
        frames.push_back(test::load_codes(test::shared_data(name), 2));
        ASSERT_GT(frames.back().width, 0);
    }
    auto r = align_translation(frames, times);
    ASSERT_TRUE(r.ok()) << r.error();
    std::printf("%s\n", r->report.to_string().c_str());
    for (size_t k = 0; k < frames.size(); ++k) {
        const Shift s = r->report.frames[k].shift;
        EXPECT_LE(std::abs(s.dx), 1) << "frame " << k;
        EXPECT_LE(std::abs(s.dy), 1) << "frame " << k;
    }
}

TEST(AlignBadInput, MismatchedFramesAndParams) {
    Image scene = test::make_procedural_radiance(40, 30, 3.0, 4);
    test::SyntheticStack s = test::make_synthetic_stack(scene, {});
    std::vector<CodeImage> one = {s.frames[0]};
    std::vector<double> t1 = {1.0};
    EXPECT_EQ(align_translation(one, t1).error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(align_translation(s.frames, t1).error().code, ErrorCode::kInvalidArgument);
    std::vector<CodeImage> two = {s.frames[0], s.frames[1]};
    two[1].width = 20;
    std::vector<double> t2 = {1.0, 2.0};
    auto r = align_translation(two, t2);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(r.error().message.rfind("frame 1", 0), 0u) << r.error().message;
    AlignParams p;
    p.max_bits = 0;
    EXPECT_FALSE(align_translation(s.frames, s.exposure_values, p).ok());
    p = {};
    p.reference = 99;
    EXPECT_FALSE(align_translation(s.frames, s.exposure_values, p).ok());
}

}  // namespace
}  // namespace hdr::merge
