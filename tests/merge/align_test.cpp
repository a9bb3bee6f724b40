// SPDX-License-Identifier: MIT
// Translation alignment (Ward 2003 median threshold bitmaps, with percentile thresholds and
// guards for near-black frames): known shifts on synthetic stacks, and the real stacks.

#include "hdr/merge/align.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"
#include "hdr/merge/stack.h"

#include "merge/merge_test_util.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"
#include "support/warped_stack.h"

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

// --- Beyond translation: ECC similarity and homography warps (align_frames, warp_frames) ---

namespace hdr::merge {
namespace {

/// The Desk photograph (a real HDR scene with texture), RGB.
Image desk_scene() {
    auto r = io::read_image(test::shared_data("hdr/Desk.exr"));
    EXPECT_TRUE(r.ok()) << r.error();
    if (!r.ok()) {
        return {};
    }
    Image rgb(r->width(), r->height(), 3);
    for (size_t i = 0; i < rgb.pixel_count(); ++i) {
        for (int c = 0; c < 3; ++c) {
            rgb.data()[i * 3 + c] = std::max(0.0f, r->data()[i * r->channels() + c]);
        }
    }
    return rgb;
}

constexpr int kW = 480;
constexpr int kH = 360;

/// Hand-held motion: rotations up to 1.5°, shifts up to 9 px, a little perspective.
std::vector<Warp> handheld_warps(bool perspective) {
    const double x0 = 80;
    const double y0 = 250;
    const double p = perspective ? 1.0 : 0.0;
    return {test::make_warp(x0, y0, kW, kH, 1.2, 1.0, 6, -4, p * 2e-5, p * -1e-5),
            test::make_warp(x0, y0, kW, kH, -0.6, 1.0, -3, 5, p * -1e-5, 0),
            test::make_warp(x0, y0, kW, kH, 0.0, 1.0, 0, 0, 0, 0),
            test::make_warp(x0, y0, kW, kH, 0.8, perspective ? 1.0 : 1.01, 9, 2, 0, p * 2e-5),
            test::make_warp(
                x0, y0, kW, kH, -1.5, perspective ? 1.0 : 0.99, -5, -7, p * 1e-5, p * 1e-5)};
}

void expect_recovered(const AlignResult& r, const test::WarpedStack& s, double max_rms) {
    const int ref = r.report.reference;
    double worst = 0;
    for (size_t k = 0; k < s.frames.size(); ++k) {
        const FrameAlignment& f = r.report.frames[k];
        EXPECT_FALSE(f.dropped) << "frame " << k << ": " << f.note;
        const double e =
            test::corner_rms(f.warp, test::true_alignment(s, static_cast<int>(k), ref), kW, kH);
        worst = std::max(worst, e);
        std::printf("[align] %s frame %zu: corner RMS error %.3f px (ECC correlation %.4f)\n",
                    to_string(r.report.model),
                    k,
                    e,
                    f.correlation);
        EXPECT_LE(e, max_rms) << "frame " << k << "\n" << r.report.to_string();
    }
    std::printf("[align] %s: worst corner RMS error %.3f px (bound %.1f)\n",
                to_string(r.report.model),
                worst,
                max_rms);
}

TEST(AlignWarp, RecoversKnownHomographies) {
    const Image scene = desk_scene();
    ASSERT_FALSE(scene.empty());
    const test::WarpedStack s = test::make_warped_stack(scene, handheld_warps(true), kW, kH, {});
    AlignParams p;
    p.model = AlignModel::kHomography;
    auto r = align_frames(s.frames, s.exposure_values, p);
    ASSERT_TRUE(r.ok()) << r.error();
    expect_recovered(*r, s, 0.3);
}

TEST(AlignWarp, RecoversKnownSimilarities) {
    const Image scene = desk_scene();
    ASSERT_FALSE(scene.empty());
    const test::WarpedStack s = test::make_warped_stack(scene, handheld_warps(false), kW, kH, {});
    AlignParams p;
    p.model = AlignModel::kSimilarity;
    auto r = align_frames(s.frames, s.exposure_values, p);
    ASSERT_TRUE(r.ok()) << r.error();
    expect_recovered(*r, s, 0.3);
}

TEST(AlignWarp, TranslationOnlyCannotFollowRotation) {
    // The bound above can fail: translation alone leaves pixels of error at the corners.
    const Image scene = desk_scene();
    ASSERT_FALSE(scene.empty());
    const test::WarpedStack s = test::make_warped_stack(scene, handheld_warps(true), kW, kH, {});
    auto r = align_frames(s.frames, s.exposure_values, {});
    ASSERT_TRUE(r.ok()) << r.error();
    const int ref = r->report.reference;
    EXPECT_GT(test::corner_rms(r->report.frames[0].warp, test::true_alignment(s, 0, ref), kW, kH),
              2.0);
}

TEST(AlignWarp, UnrelatedFrameIsDroppedWithANote) {
    const Image scene = desk_scene();
    ASSERT_FALSE(scene.empty());
    test::WarpedStack s = test::make_warped_stack(scene, handheld_warps(true), kW, kH, {});
    // Frame 4 shows another scene altogether.
    const Image other = test::make_procedural_radiance(kW, kH, 3.0, 99);
    s.frames[4] = test::make_synthetic_stack(other, {}).frames[4];
    AlignParams p;
    p.model = AlignModel::kHomography;
    auto r = align_frames(s.frames, s.exposure_values, p);
    ASSERT_TRUE(r.ok()) << r.error();
    std::printf("%s\n", r->report.to_string().c_str());
    EXPECT_TRUE(r->report.frames[4].dropped);
    EXPECT_FALSE(r->report.frames[4].note.empty());
    for (int k = 0; k < 4; ++k) {
        EXPECT_FALSE(r->report.frames[static_cast<size_t>(k)].dropped) << k;
    }
    auto w = warp_frames(s.frames, r->report);
    ASSERT_TRUE(w.ok()) << w.error();
    EXPECT_EQ(w->kept, (std::vector<int>{0, 1, 2, 3}));
}

TEST(AlignWarp, WarpFramesResamplesAndMarksCoverage) {
    // An integer translation is resampled exactly; outside the frame coverage is 0.
    CodeImage f{8, 6, 1, 8, {}};
    for (int i = 0; i < 48; ++i) {
        f.data.push_back(static_cast<uint16_t>(i * 5));
    }
    AlignReport rep;
    rep.reference = 0;
    rep.frames.resize(2);
    rep.frames[1].warp = {1, 0, -2, 0, 1, -1, 0, 0, 1};  // Shift (2, 1)
    auto w = warp_frames(std::vector<CodeImage>{f, f}, rep);
    ASSERT_TRUE(w.ok()) << w.error();
    const CodeImage& g = w->frames[1];
    for (int y = 0; y < 6; ++y) {
        for (int x = 0; x < 8; ++x) {
            const bool inside = x >= 2 && y >= 1;
            EXPECT_EQ(w->coverage[1].at(x, y), inside ? 1.0f : 0.0f) << x << "," << y;
            if (inside) {
                EXPECT_EQ(g.at(x, y, 0), f.at(x - 2, y - 1, 0)) << x << "," << y;
            }
        }
    }
    EXPECT_EQ(common_coverage(w->coverage, 8, 6), (std::array<int, 4>{2, 1, 6, 5}));
}

TEST(AlignWarp, ModelNamesAndParams) {
    EXPECT_EQ(*parse_align_model("homography"), AlignModel::kHomography);
    EXPECT_EQ(*parse_align_model("similarity"), AlignModel::kSimilarity);
    EXPECT_EQ(*parse_align_model("translation"), AlignModel::kTranslation);
    auto bad = parse_align_model("affine");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("homography"), std::string::npos);
    AlignParams p;
    p.min_correlation = 1.5;
    EXPECT_EQ(p.validate().error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace hdr::merge

namespace hdr::merge {
namespace {

TEST(MergeFramesAlign, DetectsAMisalignedStackByDefault) {
    Image scene = test::load_radiance_hdr(test::shared_data("hdr/uffizi.hdr"));
    ASSERT_FALSE(scene.empty());
    std::vector<double> times;
    const std::vector<CodeImage> shifted =
        shifted_stack(scene, {{3, -2}, {0, 0}, {-5, 1}, {6, 4}, {-2, -6}}, 8, &times);
    StackMergeParams sp;
    sp.response = ResponseSource::kLinear;
    auto r = merge_frames(shifted, times, sp);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_TRUE(r->misalignment_detected);
    ASSERT_TRUE(r->alignment.has_value());
    EXPECT_GE(r->measured_shift_px, 5);
    const std::vector<CodeImage> still = shifted_stack(scene, std::vector<Shift>(5), 8, &times);
    auto s = merge_frames(still, times, sp);
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_FALSE(s->misalignment_detected);
    EXPECT_FALSE(s->alignment.has_value());
    EXPECT_EQ(s->measured_shift_px, 0);
    sp.detect_misalignment = false;
    auto off = merge_frames(shifted, times, sp);
    ASSERT_TRUE(off.ok()) << off.error();
    EXPECT_FALSE(off->alignment.has_value());
}

// Frames of 544x512 are measured on the 2x2 coarse level first (merge/stack.cpp): a stack
// off by exactly misalignment_px (2 px, one coarse pixel) or by 7 px in one frame must still be
// detected and aligned with the full-resolution shifts, a still one left alone.
TEST(MergeFramesAlign, CoarseLevelCheckMissesNoShiftTheFullCheckFlags) {
    // One stack rendered, its frames cut at shifted windows (a crop of frame k at m + shift).
    const test::SyntheticStack whole =
        test::make_synthetic_stack(test::make_procedural_radiance(560, 528, 3.0, 11), {});
    const int m = 8;
    auto cut = [&](const std::vector<Shift>& shifts) {
        std::vector<CodeImage> frames;
        for (size_t k = 0; k < shifts.size(); ++k) {
            const CodeImage& f = whole.frames[k];
            CodeImage c = f;
            c.width = f.width - 2 * m;
            c.height = f.height - 2 * m;
            c.data.clear();
            for (int y = 0; y < c.height; ++y) {
                const size_t at =
                    (static_cast<size_t>(y + m + shifts[k].dy) * f.width + m + shifts[k].dx) *
                    f.channels;
                c.data.insert(c.data.end(),
                              f.data.begin() + static_cast<std::ptrdiff_t>(at),
                              f.data.begin() + static_cast<std::ptrdiff_t>(at) +
                                  static_cast<std::ptrdiff_t>(c.width) * f.channels);
            }
            frames.push_back(std::move(c));
        }
        return frames;
    };
    StackMergeParams sp;
    sp.response = ResponseSource::kLinear;
    for (const Shift s : {Shift{0, -2}, Shift{-7, 3}}) {
        const std::vector<Shift> truth = {{0, 0}, {0, 0}, s, {0, 0}, {0, 0}};
        auto r = merge_frames(cut(truth), whole.exposure_values, sp);
        ASSERT_TRUE(r.ok()) << r.error();
        EXPECT_TRUE(r->misalignment_detected) << s;
        ASSERT_TRUE(r->alignment.has_value()) << s;
        EXPECT_EQ(r->measured_shift_px, std::max(std::abs(s.dx), std::abs(s.dy))) << s;
        const Shift ref = truth[static_cast<size_t>(r->alignment->reference)];
        EXPECT_EQ(r->alignment->frames[2].shift, (Shift{s.dx - ref.dx, s.dy - ref.dy}))
            << r->alignment->to_string();
    }
    auto still = merge_frames(cut(std::vector<Shift>(5)), whole.exposure_values, sp);
    ASSERT_TRUE(still.ok()) << still.error();
    EXPECT_FALSE(still->misalignment_detected);
    EXPECT_FALSE(still->alignment.has_value());
    EXPECT_EQ(still->measured_shift_px, 0);
}

TEST(MergeFramesAlign, StLouisIsDetectedAsMisaligned) {
    const std::string dir = "stacks/stlouis_arch/";
    std::vector<CodeImage> frames;
    for (const char* n : {"StLouisArchMultExpEV-4.72.jpeg",
                          "StLouisArchMultExpEV-1.82.jpeg",
                          "StLouisArchMultExpEV+1.51.jpeg",
                          "StLouisArchMultExpEV+4.09.jpeg"}) {
        frames.push_back(test::load_codes(test::shared_data(dir + n), 2));
        ASSERT_GT(frames.back().width, 0);
    }
    StackMergeParams sp;
    sp.response = ResponseSource::kLinear;
    auto r = merge_frames(frames, std::vector<double>{1.0 / 30, 0.25, 2.5, 15.0}, sp);
    ASSERT_TRUE(r.ok()) << r.error();
    std::printf("[align] St. Louis at 1/2 scale: largest measured shift %d px, aligned: %s\n",
                r->measured_shift_px,
                r->misalignment_detected ? "yes" : "no");
    EXPECT_TRUE(r->misalignment_detected);
}

TEST(MergeFramesAlign, HomographyWarpsCoverageAndDroppedFrames) {
    const Image scene = desk_scene();
    ASSERT_FALSE(scene.empty());
    test::WarpedStack s = test::make_warped_stack(scene, handheld_warps(true), kW, kH, {});
    s.frames[4] =
        test::make_synthetic_stack(test::make_procedural_radiance(kW, kH, 3.0, 99), {}).frames[4];
    StackMergeParams sp;
    sp.align = true;
    sp.alignment.model = AlignModel::kHomography;
    sp.merge.confidence = true;
    auto r = merge_frames(s.frames, s.exposure_values, sp);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->kept, (std::vector<int>{0, 1, 2, 3}));
    ASSERT_TRUE(r->alignment.has_value());
    EXPECT_TRUE(r->alignment->frames[4].dropped);
    for (float v : r->merged.radiance.data()) {
        ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
    }
    // Deghosting against the dropped frame is refused, naming it.
    sp.deghost = true;
    sp.deghosting.reference = 4;
    auto bad = merge_frames(s.frames, s.exposure_values, sp);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(bad.error().message.find("reference frame 4"), std::string::npos);
    sp.deghosting.reference = -1;
    auto dg = merge_frames(s.frames, s.exposure_values, sp);
    ASSERT_TRUE(dg.ok()) << dg.error();
    ASSERT_TRUE(dg->deghost.has_value());
    EXPECT_EQ(dg->deghost->report.rejected_fraction.size(), 5u);
    EXPECT_EQ(dg->deghost->report.rejected_fraction[4], 1.0);
}

}  // namespace
}  // namespace hdr::merge
