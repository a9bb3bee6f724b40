// SPDX-License-Identifier: MIT
// Exposure merging: exact small cases, the fallback rules, shifts, determinism, bad input, and
// accuracy on stacks synthesised from real radiance maps with a known response.

#include "hdr/merge/merge.h"

#include <cmath>
#include <mutex>

#include <gtest/gtest.h>

#include "hdr/merge/stack.h"

#include "merge/merge_test_util.h"
#include "support/held_out.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::merge {
namespace {

using response::ResponseCurve;
using response::Weighting;

CodeImage flat_frame(int w, int h, int channels, uint16_t value, int bits = 8) {
    CodeImage f;
    f.width = w;
    f.height = h;
    f.channels = channels;
    f.bits = bits;
    f.data.assign(static_cast<size_t>(w) * h * channels, value);
    return f;
}

TEST(Merge, ConsistentFramesGiveTheirCommonRadiance) {
    // Linear response: codes 100 at t = 1 and 200 at t = 2 both say L = 100/255, so any
    // weighted mean of them is exactly 100/255.
    std::vector<CodeImage> frames = {flat_frame(4, 3, 3, 100), flat_frame(4, 3, 3, 200)};
    std::vector<double> t = {1.0, 2.0};
    for (MergeMean mean : {MergeMean::kArithmetic, MergeMean::kLog}) {
        for (Weighting w :
             {Weighting::kHat, Weighting::kTriangle, Weighting::kGaussian, Weighting::kUniform}) {
            MergeParams p;
            p.mean = mean;
            p.weighting = w;
            auto r = merge_exposures(frames, t, ResponseCurve::linear(256), p);
            ASSERT_TRUE(r.ok()) << r.error();
            for (float v : r->radiance.data()) {
                EXPECT_NEAR(v, 100.0 / 255.0, 1e-6)
                    << to_string(mean) << " " << response::to_string(w);
            }
            EXPECT_EQ(r->report.clipped_pixels, 0u);
            EXPECT_EQ(r->report.black_pixels, 0u);
        }
    }
}

TEST(Merge, ArithmeticAndLogMeansDifferAsDefined) {
    // One pixel, linear response, uniform weights: estimates 0.2 and 0.8 (codes 51 and 204 at
    // t = 1). Arithmetic mean 0.5, geometric mean sqrt(0.16) = 0.4 (Debevec & Malik eq. (6)).
    std::vector<CodeImage> frames = {flat_frame(1, 1, 1, 51), flat_frame(1, 1, 1, 102)};
    std::vector<double> t = {1.0, 0.5};  // 102/255 / 0.5 = 0.8
    MergeParams p;
    p.weighting = Weighting::kUniform;
    p.weight_by_exposure = false;  // D&M eq. (6) weights exactly
    auto a = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    p.mean = MergeMean::kLog;
    auto g = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(a.ok() && g.ok());
    EXPECT_NEAR(a->radiance.at(0, 0), 0.5, 1e-6);
    EXPECT_NEAR(g->radiance.at(0, 0), 0.4, 1e-6);
}

TEST(Merge, ExposureWeightingWeighsFramesByTheirExposure) {
    // As above, with the default frame weights Δt / max Δt = 1 and 0.5: arithmetic
    // (0.2·1 + 0.8·0.5) / 1.5 = 0.4; log exp((ln 0.2 + 0.5 ln 0.8) / 1.5).
    std::vector<CodeImage> frames = {flat_frame(1, 1, 1, 51), flat_frame(1, 1, 1, 102)};
    std::vector<double> t = {1.0, 0.5};
    MergeParams p;
    EXPECT_TRUE(p.weight_by_exposure);
    p.weighting = Weighting::kUniform;
    p.confidence = true;
    auto a = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    p.mean = MergeMean::kLog;
    auto g = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(a.ok() && g.ok());
    EXPECT_NEAR(a->radiance.at(0, 0), 0.4, 1e-6);
    EXPECT_NEAR(g->radiance.at(0, 0), std::exp((std::log(0.2) + 0.5 * std::log(0.8)) / 1.5), 1e-6);
    EXPECT_NEAR(a->confidence.at(0, 0), 1.5, 1e-6);  // in units of the longest frame
    // Scale-free: only the ratios of the exposure values matter.
    std::vector<double> t10 = {10.0, 5.0};
    auto a10 = merge_exposures(frames, t10, ResponseCurve::linear(256), p);
    ASSERT_TRUE(a10.ok());
    EXPECT_NEAR(a10->radiance.at(0, 0), g->radiance.at(0, 0) / 10.0, 1e-7);
}

TEST(Merge, NearlyClippedCodesOfLongFramesDoNotOutweighWellExposedShortOnes) {
    // Frame weights 1 and 1/1024: code 250 in the long frame (hat weight 5) would outweigh
    // code 100 in the short one (100/1024) 50 to 1. At or above the cutoff (0.94 · 255 = 239.7)
    // it gets weight 0, so the short frame's estimate (100/255)/1 stands.
    std::vector<CodeImage> frames = {flat_frame(1, 1, 1, 250), flat_frame(1, 1, 1, 100)};
    std::vector<double> t = {1024.0, 1.0};
    MergeParams p;
    EXPECT_DOUBLE_EQ(p.saturation_cutoff, 0.94);
    auto r = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_NEAR(r->radiance.at(0, 0), 100.0 / 255.0, 1e-6);
    p.saturation_cutoff = 1.0;  // no cutoff: the long frame dominates
    auto uncut = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(uncut.ok());
    const double w_long = 5.0;
    const double w_short = 100.0 / 1024.0;
    EXPECT_NEAR(
        uncut->radiance.at(0, 0),
        (w_long * (250.0 / 255.0) / 1024.0 + w_short * (100.0 / 255.0)) / (w_long + w_short),
        1e-6);
    // Every frame at or above the cutoff (but none at 255): the clipped rule, the shortest
    // exposure's value, counted as clipped.
    std::vector<CodeImage> high = {flat_frame(1, 1, 1, 250), flat_frame(1, 1, 1, 245)};
    p.saturation_cutoff = 0.94;
    auto h = merge_exposures(high, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(h.ok());
    EXPECT_NEAR(h->radiance.at(0, 0), 245.0 / 255.0, 1e-6);
    EXPECT_EQ(h->report.clipped_pixels, 1u);
    p.saturation_cutoff = 0.5;
    EXPECT_FALSE(merge_exposures(high, t, ResponseCurve::linear(256), p).ok());
}

TEST(Merge, PixelsClippedOrBlackEverywhereTakeShortestOrLongestExposure) {
    // Pixel 0: 255 in both frames -> f^-1(255)/t_min = 1/0.25. Pixel 1: 0 in both -> the
    // longest's f^-1(0)/t_max = (0.5/255)/4. Pixel 2: well exposed. Green only clipped in
    // pixel 3 counts the pixel once.
    CodeImage a = flat_frame(4, 1, 3, 128);
    CodeImage b = flat_frame(4, 1, 3, 128);
    for (int c = 0; c < 3; ++c) {
        a.data[0 * 3 + c] = b.data[0 * 3 + c] = 255;
        a.data[1 * 3 + c] = b.data[1 * 3 + c] = 0;
    }
    a.data[3 * 3 + 1] = b.data[3 * 3 + 1] = 255;
    b.data[2 * 3 + 0] = 64;
    std::vector<CodeImage> frames = {a, b};
    std::vector<double> t = {4.0, 0.25};
    MergeParams p;
    p.confidence = true;
    auto r = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(r.ok()) << r.error();
    for (int c = 0; c < 3; ++c) {
        EXPECT_FLOAT_EQ(r->radiance.at(0, 0, c), 1.0f / 0.25f);
        EXPECT_FLOAT_EQ(r->radiance.at(1, 0, c), static_cast<float>(0.5 / 255.0 / 4.0));
        EXPECT_EQ(r->confidence.at(0, 0, c), 0.0f);
    }
    EXPECT_FLOAT_EQ(r->radiance.at(3, 0, 1), 4.0f);
    EXPECT_EQ(r->report.clipped_pixels, 2u);
    EXPECT_EQ(r->report.black_pixels, 1u);
    EXPECT_EQ(r->report.pixels, 4u);
    // Confidence of a code-128 sample under the default hat weight, scaled to peak 1, in 2
    // frames weighted by exposure (1 and 0.25 / 4).
    const std::vector<double> table = response::weight_table(Weighting::kHat, 256);
    const double w128 = table[128] / *std::max_element(table.begin(), table.end());
    EXPECT_NEAR(r->confidence.at(2, 0, 1), (1.0 + 0.25 / 4.0) * w128, 1e-6);
    EXPECT_FLOAT_EQ(static_cast<float>(r->report.max_radiance), 4.0f);
}

TEST(Merge, SixteenBitFramesUseInterpolatedResponse) {
    // A 256-level linear response on 16-bit codes: code z means (z/65535) exposure, except that
    // g is interpolated between levels; at exact level positions z = k·257 it is exact.
    std::vector<CodeImage> frames = {flat_frame(2, 2, 3, 100 * 257, 16),
                                     flat_frame(2, 2, 3, 200 * 257, 16)};
    std::vector<double> t = {1.0, 2.0};
    auto r = merge_exposures(frames, t, ResponseCurve::linear(256));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_NEAR(r->radiance.at(1, 1, 2), 100.0 / 255.0, 1e-6);
    auto r16 = merge_exposures(frames, t, ResponseCurve::linear(65536));
    ASSERT_TRUE(r16.ok()) << r16.error();
    EXPECT_NEAR(r16->radiance.at(0, 0, 0), 100.0 * 257 / 65535.0, 1e-6);
}

TEST(Merge, ResultIsIndependentOfThreadsAndTiles) {
    Image radiance = test::make_procedural_radiance(97, 61, 4.0, 3);
    test::SyntheticStackParams sp;
    sp.frames = 4;
    test::SyntheticStack s = test::make_synthetic_stack(radiance, sp);
    MergeParams p1;
    p1.threads = 1;
    p1.tile_rows = 61;
    MergeParams p2;
    p2.threads = 2;
    p2.tile_rows = 3;
    auto a = merge_exposures(s.frames, s.exposure_values, s.truth, p1);
    auto b = merge_exposures(s.frames, s.exposure_values, s.truth, p2);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(test::max_abs_diff(a->radiance, b->radiance), 0.0);
    EXPECT_EQ(a->report.clipped_pixels, b->report.clipped_pixels);
}

TEST(Merge, ProgressIsMonotoneAndEndsAtOne) {
    Image radiance = test::make_procedural_radiance(64, 80, 3.0, 5);
    test::SyntheticStack s = test::make_synthetic_stack(radiance, {});
    std::vector<double> seen;
    std::mutex m;
    MergeParams p;
    p.tile_rows = 4;
    auto r = merge_exposures(s.frames, s.exposure_values, s.truth, p, [&](double f) {
        std::lock_guard<std::mutex> lock(m);
        seen.push_back(f);
    });
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(seen.size(), 20u);
    for (size_t i = 1; i < seen.size(); ++i) {
        EXPECT_GT(seen[i], seen[i - 1]);
    }
    EXPECT_DOUBLE_EQ(seen.back(), 1.0);
}

TEST(Merge, EightBitViewsMergeBitForBitLikeCodeImages) {
    // The same frames as bytes read in place (CodeView::codes8) and as CodeImages (16-bit
    // storage): one merge, bit for bit, with shifts and the confidence map too.
    Image radiance = test::make_procedural_radiance(53, 37, 4.0, 5);
    test::SyntheticStackParams sp;
    sp.frames = 4;
    test::SyntheticStack s = test::make_synthetic_stack(radiance, sp);
    std::vector<std::vector<uint8_t>> bytes;
    std::vector<CodeView> views;
    for (const CodeImage& f : s.frames) {
        ASSERT_EQ(f.bits, 8);
        bytes.emplace_back(f.data.begin(), f.data.end());
    }
    for (size_t k = 0; k < s.frames.size(); ++k) {
        const CodeImage& f = s.frames[k];
        views.push_back(
            {f.width, f.height, f.channels, 8, bytes[k].data(), nullptr, bytes[k].size()});
    }
    MergeParams p;
    p.confidence = true;
    p.shifts = {{0, 0}, {2, -1}, {0, 0}, {-3, 2}};
    auto a = merge_exposures(s.frames, s.exposure_values, s.truth, p);
    auto b = merge_exposures(std::span<const CodeView>(views), s.exposure_values, s.truth, p);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(test::max_abs_diff(a->radiance, b->radiance), 0.0);
    EXPECT_EQ(test::max_abs_diff(a->confidence, b->confidence), 0.0);
    EXPECT_EQ(a->report.black_pixels, b->report.black_pixels);
    EXPECT_EQ(a->report.clipped_pixels, b->report.clipped_pixels);

    // A view that covers the wrong number of values, or claims both storages, names its frame.
    std::vector<CodeView> bad = views;
    bad[2].size -= 1;
    auto short_view = merge_exposures(std::span<const CodeView>(bad), s.exposure_values, s.truth);
    ASSERT_FALSE(short_view.ok());
    EXPECT_EQ(short_view.error().code, ErrorCode::kInvalidData);
    EXPECT_EQ(short_view.error().message.rfind("frame 2: pixel buffer has the wrong size", 0), 0u)
        << short_view.error().message;
    bad = views;
    bad[1].codes16 = s.frames[1].data.data();
    auto both = merge_exposures(std::span<const CodeView>(bad), s.exposure_values, s.truth);
    ASSERT_FALSE(both.ok());
    EXPECT_EQ(both.error().message.rfind("frame 1: a view needs exactly one of", 0), 0u)
        << both.error().message;
}

TEST(Merge, ShiftsLineFramesUpWithTheReference) {
    // Frame k is the unshifted frame moved by -shift_k (content at (x + dx, y + dy)); merging
    // with the shifts reproduces the unshifted merge wherever every frame covers the pixel.
    Image radiance = test::make_procedural_radiance(80, 60, 4.0, 9);
    test::SyntheticStackParams sp;
    sp.frames = 3;
    sp.read_noise = 0;
    sp.full_well = 0;
    test::SyntheticStack s = test::make_synthetic_stack(radiance, sp);
    const std::vector<Shift> shifts = {{3, -2}, {0, 0}, {-4, 5}};
    std::vector<CodeImage> moved = s.frames;
    for (size_t k = 0; k < moved.size(); ++k) {
        for (int y = 0; y < 60; ++y) {
            for (int x = 0; x < 80; ++x) {
                const int sx = std::clamp(x + shifts[k].dx, 0, 79);
                const int sy = std::clamp(y + shifts[k].dy, 0, 59);
                for (int c = 0; c < 3; ++c) {
                    moved[k].data[(static_cast<size_t>(y) * 80 + x) * 3 + c] =
                        s.frames[k].at(sx, sy, c);
                }
            }
        }
    }
    auto ref = merge_exposures(s.frames, s.exposure_values, s.truth);
    MergeParams p;
    p.shifts = shifts;
    auto got = merge_exposures(moved, s.exposure_values, s.truth, p);
    ASSERT_TRUE(ref.ok() && got.ok()) << got.error();
    for (int y = 5; y < 55; ++y) {
        for (int x = 4; x < 76; ++x) {
            for (int c = 0; c < 3; ++c) {
                ASSERT_EQ(got->radiance.at(x, y, c), ref->radiance.at(x, y, c)) << x << "," << y;
            }
        }
    }
}

TEST(Merge, PixelsNoShiftedFrameCoversAreZeroAndCountedBlack) {
    // Shifts (1, 0) and (2, 0): frame k covers x >= dx_k, so column 0 has no sample, column 1
    // only frame 0's (code 128 at t = 1), columns >= 2 both.
    std::vector<CodeImage> frames = {flat_frame(5, 2, 1, 128), flat_frame(5, 2, 1, 64)};
    std::vector<double> t = {1.0, 0.5};
    MergeParams p;
    p.shifts = {{1, 0}, {2, 0}};
    auto r = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->radiance.at(0, 1), 0.0f);
    EXPECT_NEAR(r->radiance.at(1, 1), 128.0 / 255.0, 1e-6);
    EXPECT_EQ(r->report.black_pixels, 2u);
    EXPECT_EQ(r->report.clipped_pixels, 0u);
}

TEST(Merge, ReexposureOfNoiseFreeMergeReproducesTheFrames) {
    Image radiance = test::make_procedural_radiance(50, 40, 3.0, 11);
    test::SyntheticStackParams sp;
    sp.read_noise = 0;
    sp.full_well = 0;
    test::SyntheticStack s = test::make_synthetic_stack(radiance, sp);
    auto r = merge_exposures(s.frames, s.exposure_values, s.truth);
    ASSERT_TRUE(r.ok());
    for (size_t k = 0; k < s.frames.size(); ++k) {
        CodeImage z = reexpose(r->radiance, s.exposure_values[k], s.truth);
        size_t compared = 0;
        size_t off_by_more_than_two = 0;
        double sum_sq = 0;
        for (size_t i = 0; i < z.data.size(); ++i) {
            const int orig = s.frames[k].data[i];
            if (orig > 2 && orig < 253) {
                ++compared;
                const int d = orig - static_cast<int>(z.data[i]);
                off_by_more_than_two += std::abs(d) > 2;
                sum_sq += d * d;
            }
        }
        ASSERT_GT(compared, 100u);
        // Not exact: the merge averages frames whose quantisation errors differ (a code in the
        // toe or shoulder of the S-curve spans a wide exposure range), so a frame's code may
        // move by a code or two; on average it is well under one code.
        EXPECT_EQ(off_by_more_than_two, 0u) << "frame " << k;
        EXPECT_LT(std::sqrt(sum_sq / static_cast<double>(compared)), 0.6) << "frame " << k;
    }
}

// --- Bad input: each is an error naming the frame, never a NaN image. -----------------------

TEST(MergeBadInput, OneFrame) {
    std::vector<CodeImage> frames = {flat_frame(2, 2, 3, 10)};
    std::vector<double> t = {1.0};
    auto r = merge_exposures(frames, t, ResponseCurve::linear(256));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r.error().message.find("at least two"), std::string::npos);
}

TEST(MergeBadInput, DifferentSizesChannelsOrDepths) {
    const std::vector<double> t = {1.0, 2.0};
    std::vector<std::vector<CodeImage>> cases = {
        {flat_frame(2, 2, 3, 10), flat_frame(3, 2, 3, 10)},
        {flat_frame(2, 2, 3, 10), flat_frame(2, 2, 1, 10)},
        {flat_frame(2, 2, 3, 10), flat_frame(2, 2, 3, 10, 16)},
    };
    for (const auto& frames : cases) {
        auto r = merge_exposures(frames, t, ResponseCurve::linear(256));
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
        EXPECT_EQ(r.error().message.rfind("frame 1", 0), 0u) << r.error().message;
    }
}

TEST(MergeBadInput, NonPositiveOrAllEqualExposures) {
    std::vector<CodeImage> frames = {
        flat_frame(2, 2, 3, 10), flat_frame(2, 2, 3, 20), flat_frame(2, 2, 3, 30)};
    for (std::vector<double> t : {std::vector<double>{1, 2, 0},
                                  std::vector<double>{1, 2, -1},
                                  std::vector<double>{1, 2, NAN},
                                  std::vector<double>{1, 2, INFINITY}}) {
        auto r = merge_exposures(frames, t, ResponseCurve::linear(256));
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
        EXPECT_EQ(r.error().message.rfind("frame 2", 0), 0u) << r.error().message;
    }
    auto same = merge_exposures(frames, std::vector<double>{2, 2, 2}, ResponseCurve::linear(256));
    ASSERT_FALSE(same.ok());
    EXPECT_EQ(same.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(same.error().message.find("all 3 frames have the same exposure value"),
              std::string::npos)
        << same.error().message;
}

TEST(MergeBadInput, EqualExposuresAreData) {
    // Two frames at one exposure value (the Nikon D90's auto-ISO pair) are two measurements
    // of the same exposure, not an error. A frame repeated exactly adds no information, so the
    // hat-weighted mean gives the radiance of the stack without the repeat.
    std::vector<CodeImage> frames = {
        flat_frame(2, 2, 3, 100), flat_frame(2, 2, 3, 200), flat_frame(2, 2, 3, 100)};
    auto r = merge_exposures(frames, std::vector<double>{1, 2, 1}, ResponseCurve::linear(256));
    ASSERT_TRUE(r.ok()) << r.error().message;
    const std::vector<CodeImage> pair = {frames[0], frames[1]};
    auto twice = merge_exposures(pair, std::vector<double>{1, 2}, ResponseCurve::linear(256));
    ASSERT_TRUE(twice.ok()) << twice.error().message;
    // The repeated frame carries the same information: the same radiance as without it.
    for (size_t i = 0; i < r->radiance.data().size(); ++i) {
        EXPECT_NEAR(r->radiance.data()[i],
                    twice->radiance.data()[i],
                    1e-6 * std::abs(twice->radiance.data()[i]));
    }
}

TEST(MergeBadInput, ResponseThatDoesNotFitTheFrames) {
    std::vector<CodeImage> frames = {flat_frame(2, 2, 3, 10), flat_frame(2, 2, 3, 20)};
    std::vector<double> t = {1.0, 2.0};
    auto r = merge_exposures(frames, t, ResponseCurve::linear(1024));  // 8-bit frames
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r.error().message.find("response"), std::string::npos);
    EXPECT_EQ(check_response(ResponseCurve::linear(1024), 8).error().code, ErrorCode::kInvalidData);
    ResponseCurve broken = ResponseCurve::linear(256);
    broken.g[1].pop_back();
    r = merge_exposures(frames, t, broken);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("response"), std::string::npos);
    MergeParams p;
    p.shifts = {{0, 0}};
    r = merge_exposures(frames, t, ResponseCurve::linear(256), p);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);  // a parameter, not the data
}

// --- Accuracy on stacks synthesised from real radiance maps. ---------------------------------

struct AccuracyCase {
    const char* file;
    int frames;
    double stops;
};

class MergeAccuracy : public ::testing::TestWithParam<AccuracyCase> {
protected:
    void SetUp() override {
        const AccuracyCase& ac = GetParam();
        truth_ = test::load_radiance_hdr(test::shared_data(std::string("hdr/") + ac.file));
        ASSERT_FALSE(truth_.empty());
        test::SyntheticStackParams sp;
        sp.frames = ac.frames;
        sp.stops = ac.stops;
        // A compact camera at base ISO (~10k e- full well, 2 e- read noise); the generator's
        // default 4000 e- puts the photon-noise floor of a single frame near 4% at mid-grey.
        sp.full_well = 10000;
        stack_ = test::make_synthetic_stack(truth_, sp);
        // Compare inside the bracket's range (test::exposed_samples).
        mask_ = test::exposed_samples(truth_, stack_);
        for (size_t k = 0; k < stack_.frames.size(); ++k) {
            mats_.push_back(test::to_mat_bgr8(stack_.frames[k]));
            times_.push_back(static_cast<float>(stack_.exposure_values[k]));
        }
    }

    /// log-RMS error of `ours` and `theirs` (OpenCV's BGR float map) against the truth, on
    /// the samples of mask_ that OpenCV's map also covers (finite, > 0), so both are scored
    /// on the same samples.
    std::pair<double, double> errors(const Image& ours, const cv::Mat& theirs) const {
        const Image cv_img = test::from_mat_bgr32(theirs);
        std::vector<uint8_t> mask = mask_;
        for (size_t i = 0; i < mask.size(); ++i) {
            mask[i] = mask[i] && cv_img.data()[i] > 0 && std::isfinite(cv_img.data()[i]);
        }
        return {test::log_rms_after_scale(ours, truth_, mask),
                test::log_rms_after_scale(cv_img, truth_, mask)};
    }

    Image truth_;
    test::SyntheticStack stack_;
    std::vector<uint8_t> mask_;
    std::vector<cv::Mat> mats_;
    std::vector<float> times_;
};

// Both merges get the generator's true response: ours (merge_exposures, defaults) and OpenCV's
// MergeDebevec with the same curve as its 256x1 f^-1 table. This compares the merges alone.
TEST_P(MergeAccuracy, WithTheTrueResponseOursIsWithinFourPercentAndBeatsOpenCvMerge) {
    const AccuracyCase& ac = GetParam();
    auto ours = merge_exposures(stack_.frames, stack_.exposure_values, stack_.truth);
    ASSERT_TRUE(ours.ok()) << ours.error();
    EXPECT_LT(test::log_rms_after_scale(ours->radiance, truth_, mask_), 0.04) << ac.file;
    cv::Mat cv_response(256, 1, CV_32FC3);
    for (int z = 0; z < 256; ++z) {
        for (int c = 0; c < 3; ++c) {
            cv_response.at<cv::Vec3f>(z)[2 - c] = static_cast<float>(
                std::exp(stack_.truth.g[static_cast<size_t>(c)][static_cast<size_t>(z)]));
        }
    }
    cv::Mat cv_hdr;
    cv::createMergeDebevec()->process(mats_, cv_hdr, times_, cv_response);
    const auto [ours_err, cv_err] = errors(ours->radiance, cv_hdr);
    std::printf(
        "[ %s, %d frames ] log-RMS vs truth, both merging with the true response: "
        "ours %.4f, OpenCV MergeDebevec %.4f\n",
        ac.file,
        ac.frames,
        ours_err,
        cv_err);
    EXPECT_LT(ours_err, cv_err);
}

// Both recover their response from the frames: ours the default pipeline (merge_frames:
// Debevec-Malik recovery, refinement, merge), OpenCV CalibrateDebevec + MergeDebevec at their
// defaults. Neither sees the true response.
TEST_P(MergeAccuracy, WithRecoveredResponsesOursIsWithinFivePercentAndBeatsOpenCvPipeline) {
    const AccuracyCase& ac = GetParam();
    auto ours = merge_frames(stack_.frames, stack_.exposure_values);
    ASSERT_TRUE(ours.ok()) << ours.error();
    EXPECT_LT(test::log_rms_after_scale(ours->merged.radiance, truth_, mask_), 0.05) << ac.file;
    cv::Mat cv_response;
    cv::Mat cv_hdr;
    cv::createCalibrateDebevec()->process(mats_, cv_response, times_);
    cv::createMergeDebevec()->process(mats_, cv_hdr, times_, cv_response);
    const auto [ours_err, cv_err] = errors(ours->merged.radiance, cv_hdr);
    std::printf(
        "[ %s, %d frames ] log-RMS vs truth, both recovering the response: "
        "ours (merge_frames) %.4f, OpenCV CalibrateDebevec + MergeDebevec %.4f\n",
        ac.file,
        ac.frames,
        ours_err,
        cv_err);
    EXPECT_LT(ours_err, cv_err);
}

INSTANTIATE_TEST_SUITE_P(RealRadianceMaps,
                         MergeAccuracy,
                         ::testing::Values(AccuracyCase{"grace.hdr", 9, 2.0},
                                           AccuracyCase{"uffizi.hdr", 5, 2.0},
                                           AccuracyCase{"uffizi.hdr", 7, 1.0}),
                         [](const auto& p) {
                             std::string n = p.param.file;
                             n = n.substr(0, n.find('.'));
                             return n + "_" + std::to_string(p.param.frames) + "f";
                         });

// --- Held-out score on the real brackets (tests/support/held_out.h). --------------------------

struct HeldOutCase {
    size_t stack;   // index in test::real_stacks()
    int downscale;  // the same reduced frames for both pipelines
    // Bound on ours / OpenCV's pooled score. Measured at these sizes (docs/measurements.md
    // #15): ours is lower on all four, as at full resolution (bench_merge --held-out). The
    // Nikon runs at 1/4, not 1/8: DCT-scaling its ISO 6400 JPEGs by 8 averages 64 pixels, which
    // removes the noise that decides the score at full size (at 1/8 ours was 2% higher, at 1/4
    // and at full size 10% and 8% lower).
    double max_ratio;
};

class HeldOut : public ::testing::TestWithParam<HeldOutCase> {};

// Each interior frame is predicted from a merge of the others (response recovered without
// it): ours (merge_frames, defaults) and OpenCV (CalibrateDebevec + MergeDebevec), both on the
// same reduced frames and exposure values. Full resolution: bench/bench_merge --held-out.
TEST_P(HeldOut, InteriorFramesArePredictedFromTheOthers) {
    const test::RealStackSpec& spec = test::real_stacks()[GetParam().stack];
    const int downscale = GetParam().downscale;
    auto stack = test::load_real_stack(test::shared_data("stacks"), spec, downscale);
    ASSERT_TRUE(stack.ok()) << stack.error();
    auto ours = test::held_out_score(*stack, test::ours_default_pipeline);
    auto theirs = test::held_out_score(*stack, test::opencv_default_pipeline);
    ASSERT_TRUE(ours.ok()) << ours.error();
    ASSERT_TRUE(theirs.ok()) << theirs.error();
    ASSERT_EQ(ours->frames.size(), stack->frames.size() - 2);
    std::printf("[ %s, %dx%d, %zu frames ] held-out RMS code-value error: ours %.2f, OpenCV %.2f\n",
                spec.name,
                stack->frames[0].width,
                stack->frames[0].height,
                stack->frames.size(),
                ours->rms,
                theirs->rms);
    for (size_t i = 0; i < ours->frames.size(); ++i) {
        const test::HeldOutFrame& a = ours->frames[i];
        const test::HeldOutFrame& b = theirs->frames[i];
        std::printf("    frame %zu (%s): ours %.2f, OpenCV %.2f over %zu samples\n",
                    a.frame,
                    spec.files[a.frame],
                    a.rms,
                    b.rms,
                    a.samples);
        EXPECT_EQ(a.samples, b.samples);  // the same photograph's pixels for both
        EXPECT_GT(a.samples, stack->frames[0].pixel_count() / 4) << spec.files[a.frame];
        // A prediction within a few codes: a broken merge or response (a wrong exposure
        // value, a flipped curve) misses by tens of codes.
        EXPECT_LT(a.rms, 20.0) << spec.files[a.frame];
    }
    EXPECT_LT(ours->rms, GetParam().max_ratio * theirs->rms);
}

INSTANTIATE_TEST_SUITE_P(SharedStacks,
                         HeldOut,
                         ::testing::Values(HeldOutCase{0, 2, 1.0},
                                           HeldOutCase{1, 2, 1.0},
                                           HeldOutCase{2, 4, 1.0},
                                           HeldOutCase{3, 4, 1.0}),
                         [](const auto& p) {
                             return std::string(test::real_stacks()[p.param.stack].name);
                         });

}  // namespace
}  // namespace hdr::merge
