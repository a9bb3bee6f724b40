// SPDX-License-Identifier: MIT
// Debevec–Malik response recovery on synthetic stacks with a known response (built by
// tests/support/synthetic_stack.h from real radiance maps), against the truth and against
// OpenCV 4.6's CalibrateDebevec on the same stack; options, bad input and determinism.

#include "hdr/response/debevec.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/io/image_io.h"

#include "response/response_test_util.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::response {
namespace {

using test::rms_after_offset;

Image read_or_empty(const std::string& path) {
    Result<Image> r = io::read_image(path);
    EXPECT_TRUE(r.ok()) << r.error();
    return r.ok() ? std::move(r).value() : Image();
}

// The two Radiance maps of the shared data (256x128 lat-long probes: Uffizi, max 15.9, and
// Grace Cathedral, max 3504 with a black border: a hard, very high dynamic range case).
const Image& radiance(const std::string& name) {
    static const Image uffizi = read_or_empty(test::shared_data("hdr/uffizi.hdr"));
    static const Image grace = read_or_empty(test::shared_data("hdr/grace.hdr"));
    return name == "uffizi" ? uffizi : grace;
}

struct Bracket {
    const char* name;
    double stops;
    int frames;
    std::vector<double> offsets;
    double full_well = 10000.0;  // electrons: photon noise of a small-sensor camera
};

// 1-stop and 2-stop uniform brackets and an irregular one (mean spacing 2.3 stops) with the
// photon noise of a small sensor (10,000 e- full well, plus 2 e- read noise), and a uniform
// 3-stop bracket with that of a DSLR-class sensor (40,000 e-). Uniform 3-stop brackets are
// the hard case: their data cannot fix a component of g periodic in ln exposure with period
// ln 8 (see DebevecParams::lambda), and noise excites it; with 10,000 e- we reach ~0.03
// (ThreeStopBracketStillBeatsOpenCV below), noise-free 0.005.
const Bracket kBrackets[] = {
    {"1 stop x10", 1.0, 10, {}},
    {"2 stops x6", 2.0, 6, {}},
    {"irregular", 1.0, 4, {-4.5, -1.5, 0.0, 2.5}},
    {"3 stops x4", 3.0, 4, {}, 40000.0},
};

TEST(DebevecSynthetic, WithinTwoHundredthsAndBetterThanOpenCV) {
    for (const char* scene : {"uffizi", "grace"}) {
        const Image& rad = radiance(scene);
        ASSERT_FALSE(rad.empty()) << scene;
        for (const Bracket& b : kBrackets) {
            test::SyntheticStackParams sp;
            sp.stops = b.stops;
            sp.frames = b.frames;
            sp.stop_offsets = b.offsets;
            sp.full_well = b.full_well;
            const test::SyntheticStack s = test::make_synthetic_stack(rad, sp);
            auto r = recover_response_debevec(s.frames, s.exposure_values);
            ASSERT_TRUE(r.ok()) << r.error();
            EXPECT_TRUE(r->report.converged) << r->report.to_string();
            const ResponseCurve cv = test::opencv_debevec(s.frames, s.exposure_values);
            for (int c = 0; c < 3; ++c) {
                const double ours = rms_after_offset(r->curve, s.truth, c);
                const double theirs = rms_after_offset(cv, s.truth, c);
                SCOPED_TRACE(std::string(scene) + ", " + b.name + ", channel " + std::to_string(c));
                EXPECT_LT(ours, 0.02);
                EXPECT_LT(ours, theirs);
                std::printf("%-7s %-11s ch %d  rms ours %.4f  opencv %.4f\n",
                            scene,
                            b.name,
                            c,
                            ours,
                            theirs);
            }
        }
    }
}

TEST(DebevecSynthetic, ThreeStopBracketStillBeatsOpenCV) {
    test::SyntheticStackParams sp;
    sp.stops = 3.0;
    sp.frames = 4;
    sp.full_well = 10000.0;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    auto r = recover_response_debevec(s.frames, s.exposure_values);
    ASSERT_TRUE(r.ok()) << r.error();
    const ResponseCurve cv = test::opencv_debevec(s.frames, s.exposure_values);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(rms_after_offset(r->curve, s.truth, c), rms_after_offset(cv, s.truth, c));
        EXPECT_LT(rms_after_offset(r->curve, s.truth, c), 0.05);
    }
}

TEST(DebevecSynthetic, NoiseFreeStackIsRecoveredClosely) {
    test::SyntheticStackParams sp;
    sp.stops = 1.0;
    sp.frames = 8;
    sp.full_well = 0.0;
    sp.read_noise = 0.0;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    auto r = recover_response_debevec(s.frames, s.exposure_values);
    ASSERT_TRUE(r.ok()) << r.error();
    for (int c = 0; c < 3; ++c) {
        EXPECT_LT(rms_after_offset(r->curve, s.truth, c), 0.01);
    }
    // The anchor is exact: g(128) = 0.
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(r->curve.g[static_cast<size_t>(c)][128], 0.0);
    }
}

TEST(DebevecSynthetic, SixteenBitBinnedAndLinear) {
    test::SyntheticStackParams sp;
    sp.bits = 16;
    sp.stops = 1.0;
    sp.frames = 8;
    sp.full_well = 10000.0;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    auto r = recover_response_debevec(s.frames, s.exposure_values);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->curve.levels, 65536);
    EXPECT_EQ(r->report.levels_solved, 1024);
    ASSERT_TRUE(r->curve.validate().ok());
    EXPECT_EQ(r->curve.g[1][32768], 0.0);
    // Compare on the 8-bit grid z * 257 (z = 5..250), after removing the constant.
    for (int c = 0; c < 3; ++c) {
        double mean = 0.0;
        for (int z = 5; z <= 250; ++z) {
            mean += r->curve.g[static_cast<size_t>(c)][static_cast<size_t>(z * 257)] -
                    s.truth.g[static_cast<size_t>(c)][static_cast<size_t>(z * 257)];
        }
        mean /= 246.0;
        double ss = 0.0;
        for (int z = 5; z <= 250; ++z) {
            const double d = r->curve.g[static_cast<size_t>(c)][static_cast<size_t>(z * 257)] -
                             s.truth.g[static_cast<size_t>(c)][static_cast<size_t>(z * 257)] - mean;
            ss += d * d;
        }
        EXPECT_LT(std::sqrt(ss / 246.0), 0.02) << "channel " << c;
    }
    DebevecParams lin;
    lin.sixteen_bit = SixteenBitMode::kLinear;
    auto l = recover_response_debevec(s.frames, s.exposure_values, lin);
    ASSERT_TRUE(l.ok()) << l.error();
    EXPECT_EQ(l->curve.g[0], ResponseCurve::linear(65536).g[0]);
}

TEST(Debevec, MonotonicConstraintHolds) {
    // Few samples, a weak prior and heavy noise: the unconstrained fit wiggles downwards.
    test::SyntheticStackParams sp;
    sp.stops = 2.0;
    sp.frames = 4;
    sp.full_well = 300.0;
    sp.read_noise = 8.0;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    DebevecParams p;
    p.lambda = 0.3;
    p.samples.count = 60;
    p.monotonic = false;
    auto free_fit = recover_response_debevec(s.frames, s.exposure_values, p);
    ASSERT_TRUE(free_fit.ok()) << free_fit.error();
    int decreases = 0;
    for (const auto& g : free_fit->curve.g) {
        for (size_t z = 0; z + 1 < g.size(); ++z) {
            decreases += g[z + 1] < g[z] ? 1 : 0;
        }
    }
    ASSERT_GT(decreases, 0) << "the unconstrained fit should be non-monotone for this test";
    p.monotonic = true;
    auto mono = recover_response_debevec(s.frames, s.exposure_values, p);
    ASSERT_TRUE(mono.ok()) << mono.error();
    EXPECT_LT(mono->report.max_monotonic_violation, 1e-3) << mono->report.to_string();
    EXPECT_GE(mono->report.monotonic_rounds, 1);
    for (const auto& g : mono->curve.g) {
        for (size_t z = 0; z + 1 < g.size(); ++z) {
            EXPECT_LE(g[z], g[z + 1]) << "z " << z;
        }
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(mono->curve.g[static_cast<size_t>(c)][128], 0.0);
        // On such a noisy stack the constraint is a useful prior: closer to the truth.
        EXPECT_LT(rms_after_offset(mono->curve, s.truth, c),
                  rms_after_offset(free_fit->curve, s.truth, c))
            << "channel " << c;
    }
}

TEST(Debevec, CrossChannelJointSolveReducesToSeparateAndKeepsTheConstraints) {
    // The joint solve with a vanishing cross-channel weight is the separate solve; with the
    // robust loss and the monotonicity rounds of MonotonicConstraintHolds' noisy stack it
    // keeps both (a monotone, anchored, finite curve).
    test::SyntheticStackParams sp;
    sp.stops = 2.0;
    sp.frames = 4;
    sp.full_well = 300.0;
    sp.read_noise = 8.0;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    DebevecParams p;
    p.lambda = 0.3;
    p.samples.count = 60;
    auto separate = recover_response_debevec(s.frames, s.exposure_values, p);
    p.cross_channel = 1e-9;
    auto joint = recover_response_debevec(s.frames, s.exposure_values, p);
    ASSERT_TRUE(separate.ok()) << separate.error();
    ASSERT_TRUE(joint.ok()) << joint.error();
    ASSERT_GE(separate->report.monotonic_rounds, 1);
    for (int c = 0; c < 3; ++c) {
        for (int z = 0; z < 256; ++z) {
            // 1e-4: the ties hold pairs to ~1e-6 and the joint problem's stopping tolerances
            // are relative to a cost three times larger (measured: up to 2.1e-5).
            EXPECT_NEAR(joint->curve.g[c][z], separate->curve.g[c][z], 1e-4)
                << "channel " << c << " z " << z;
        }
    }
    p.cross_channel = 30.0;
    p.loss = RobustLoss::kHuber;
    auto robust = recover_response_debevec(s.frames, s.exposure_values, p);
    ASSERT_TRUE(robust.ok()) << robust.error();
    EXPECT_LT(robust->report.max_monotonic_violation, 1e-3) << robust->report.to_string();
    for (const auto& g : robust->curve.g) {
        EXPECT_EQ(g[128], 0.0);
        for (size_t z = 0; z + 1 < g.size(); ++z) {
            EXPECT_LE(g[z], g[z + 1]) << "z " << z;
            EXPECT_TRUE(std::isfinite(g[z]));
        }
    }
}

TEST(Debevec, RobustLossResistsAMovingObject) {
    test::SyntheticStackParams sp;
    sp.stops = 1.0;
    sp.frames = 6;
    test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    // A "moving object": in frame 2, the left third of the image is replaced by frame 4's codes
    // (a 2-stop brighter view), about a third of the equations of that frame being wrong.
    CodeImage& f = s.frames[2];
    for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width / 3; ++x) {
            for (int c = 0; c < 3; ++c) {
                f.data[(static_cast<size_t>(y) * f.width + x) * 3 + c] = s.frames[4].at(x, y, c);
            }
        }
    }
    DebevecParams p;
    auto plain = recover_response_debevec(s.frames, s.exposure_values, p);
    ASSERT_TRUE(plain.ok()) << plain.error();
    for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy}) {
        p.loss = loss;
        p.loss_scale = 0.1;
        auto robust = recover_response_debevec(s.frames, s.exposure_values, p);
        ASSERT_TRUE(robust.ok()) << robust.error();
        for (int c = 0; c < 3; ++c) {
            const double e_plain = rms_after_offset(plain->curve, s.truth, c);
            const double e_robust = rms_after_offset(robust->curve, s.truth, c);
            std::printf(
                "%s ch %d: plain %.4f robust %.4f\n", to_string(loss), c, e_plain, e_robust);
            EXPECT_LT(e_robust, 0.7 * e_plain) << to_string(loss) << " channel " << c;
        }
    }
}

TEST(Debevec, DeterministicAndThreadCountIndependent) {
    test::SyntheticStackParams sp;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("grace"), sp);
    DebevecParams p;
    p.threads = 1;
    auto a = recover_response_debevec(s.frames, s.exposure_values, p);
    p.threads = 2;
    auto b = recover_response_debevec(s.frames, s.exposure_values, p);
    p.samples.seed = 99;
    auto c = recover_response_debevec(s.frames, s.exposure_values, p);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(a->curve.g, b->curve.g);
    EXPECT_NE(a->curve.g, c->curve.g);
}

TEST(Debevec, GreyInputGivesOneCurveInAllChannels) {
    test::SyntheticStackParams sp;
    sp.response = {test::ChannelResponseModel{2.2, 1.2},
                   test::ChannelResponseModel{2.2, 1.2},
                   test::ChannelResponseModel{2.2, 1.2}};
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    std::vector<CodeImage> grey;
    for (const CodeImage& f : s.frames) {
        CodeImage g;
        g.width = f.width;
        g.height = f.height;
        g.channels = 1;
        g.bits = 8;
        for (size_t i = 1; i < f.data.size(); i += 3) {
            g.data.push_back(f.data[i]);  // the G channel
        }
        grey.push_back(std::move(g));
    }
    auto r = recover_response_debevec(grey, s.exposure_values);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->curve.g[0], r->curve.g[1]);
    EXPECT_EQ(r->curve.g[1], r->curve.g[2]);
    EXPECT_LT(rms_after_offset(r->curve, s.truth, 1), 0.02);
}

TEST(Debevec, ProgressReachesOne) {
    test::SyntheticStackParams sp;
    sp.frames = 3;
    const test::SyntheticStack s = test::make_synthetic_stack(radiance("uffizi"), sp);
    std::vector<double> seen;
    DebevecParams p;
    p.samples.count = 200;
    auto r = recover_response_debevec(
        s.frames, s.exposure_values, p, [&](double f) { seen.push_back(f); });
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(seen.size(), 3u);
    EXPECT_DOUBLE_EQ(seen.back(), 1.0);
}

// ---- Bad input: each a clear error naming the fault, never a NaN curve.

class DebevecBadInput : public ::testing::Test {
protected:
    void SetUp() override {
        test::SyntheticStackParams sp;
        sp.frames = 3;
        stack_ = test::make_synthetic_stack(test::make_procedural_radiance(48, 32), sp);
    }

    /// Bad data (kInvalidData) unless `code` says otherwise.
    void expect_error(std::span<const CodeImage> frames,
                      std::span<const double> evs,
                      const std::string& fragment,
                      ErrorCode code = ErrorCode::kInvalidData) {
        auto r = recover_response_debevec(frames, evs, {});
        expect(r, fragment, code);
    }

    /// A bad parameter (kInvalidArgument) on the good stack.
    void expect_param_error(const std::string& fragment, const DebevecParams& p) {
        auto r = recover_response_debevec(stack_.frames, stack_.exposure_values, p);
        expect(r, fragment, ErrorCode::kInvalidArgument);
    }

    static void expect(const Result<DebevecResult>& r,
                       const std::string& fragment,
                       ErrorCode code) {
        ASSERT_FALSE(r.ok()) << "expected an error containing '" << fragment << "'";
        EXPECT_EQ(r.error().code, code) << r.error();
        EXPECT_NE(r.error().message.find(fragment), std::string::npos) << r.error();
    }

    test::SyntheticStack stack_;
};

TEST_F(DebevecBadInput, FewerThanTwoExposures) {
    expect_error(std::span(stack_.frames).first(1),
                 std::span(stack_.exposure_values).first(1),
                 "at least 2 exposures, got 1");
    expect_error({}, {}, "at least 2 exposures, got 0");
}

TEST_F(DebevecBadInput, ExposureValues) {
    std::vector<double> ev = stack_.exposure_values;
    expect_error(stack_.frames,
                 std::span(ev).first(2),
                 "got 2 exposure values for 3 frames",
                 ErrorCode::kInvalidArgument);
    ev = {1.0, 1.0, 1.0};
    expect_error(stack_.frames, ev, "all 3 exposure values are equal (1)");
    ev = {0.5, std::nan(""), 2.0};
    expect_error(stack_.frames, ev, "frame 1: exposure value nan is not finite and positive");
    ev = {0.5, 1.0, -2.0};
    expect_error(stack_.frames, ev, "frame 2: exposure value -2 is not finite and positive");
    ev = {0.5, 1.0, INFINITY};
    expect_error(stack_.frames, ev, "frame 2: exposure value inf");
}

TEST_F(DebevecBadInput, MismatchedFrames) {
    std::vector<CodeImage> f = stack_.frames;
    f[1].width = 47;
    f[1].data.resize(47 * 32 * 3);
    expect_error(
        f, stack_.exposure_values, "frame 1: is 47x32x3 8-bit but frame 0 is 48x32x3 8-bit");
    f = stack_.frames;
    f[2].bits = 16;
    expect_error(f, stack_.exposure_values, "frame 2: is 48x32x3 16-bit");
    f = stack_.frames;
    f[2].channels = 1;
    f[2].data.resize(48 * 32);
    expect_error(f, stack_.exposure_values, "frame 2: is 48x32x1 8-bit");
    f = stack_.frames;
    f[0].channels = 4;
    expect_error(f, stack_.exposure_values, "frame 0: 4 channels; expected 1 or 3");
    f = stack_.frames;
    f[1].data.pop_back();
    expect_error(f, stack_.exposure_values, "frame 1: holds 4607 values, expected 4608");
    f = stack_.frames;
    f[1].data[5] = 256;
    expect_error(
        f, stack_.exposure_values, "frame 1: code value 256 exceeds the 8-bit maximum 255");
}

TEST_F(DebevecBadInput, BlackOrClippedFrames) {
    std::vector<CodeImage> f = stack_.frames;
    std::fill(f[0].data.begin(), f[0].data.end(), 0);
    expect_error(f, stack_.exposure_values, "frame 0: is entirely black (every code is 0)");
    f = stack_.frames;
    std::fill(f[2].data.begin(), f[2].data.end(), 255);
    expect_error(f, stack_.exposure_values, "frame 2: is entirely clipped (every code is 255)");
    // Every pixel clipped in some channel of every frame: nothing to sample.
    f = stack_.frames;
    for (CodeImage& fr : f) {
        for (size_t i = 0; i < fr.data.size(); i += 3) {
            fr.data[i] = 255;
        }
    }
    expect_error(f, stack_.exposure_values, "no usable sample pixels");
}

TEST_F(DebevecBadInput, InvalidParams) {
    DebevecParams p;
    p.lambda = std::nan("");
    expect_param_error("lambda must be finite and >= 0, got nan", p);
    p.lambda = INFINITY;
    expect_param_error("lambda must be finite and >= 0, got inf", p);
    p = {};
    p.lambda = -1.0;
    expect_param_error("lambda must be finite and >= 0, got -1", p);
    p = {};
    p.cross_channel = -1.0;
    expect_param_error("cross-channel weight must be finite and >= 0, got -1", p);
    p.cross_channel = std::nan("");
    expect_param_error("cross-channel weight must be finite and >= 0, got nan", p);
    p = {};
    p.loss = RobustLoss::kHuber;
    p.loss_scale = 0.0;
    expect_param_error("robust loss scale must be finite and > 0", p);
    p = {};
    p.levels_16bit = 1000;
    expect_param_error("levels_16bit must be a power of two", p);
    p = {};
    p.samples.count = 0;
    expect_param_error("sample count must be >= 1, got 0", p);
    p = {};
    p.max_iterations = 0;
    expect_param_error("max_iterations must be >= 1", p);
}

TEST(Debevec, ParseRobustLoss) {
    EXPECT_EQ(*parse_robust_loss("none"), RobustLoss::kNone);
    EXPECT_EQ(*parse_robust_loss("huber"), RobustLoss::kHuber);
    EXPECT_EQ(*parse_robust_loss("cauchy"), RobustLoss::kCauchy);
    auto bad = parse_robust_loss("tukey");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(bad.error().message.find("valid: none, huber, cauchy"), std::string::npos);
    for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
        EXPECT_EQ(*parse_robust_loss(to_string(l)), l);
    }
}

/// `frames` as bytes (CodeView::codes8) in `bytes`.
std::vector<CodeView> byte_views(const std::vector<CodeImage>& frames,
                                 std::vector<std::vector<uint8_t>>& bytes) {
    bytes.clear();
    std::vector<CodeView> views;
    for (const CodeImage& f : frames) {
        bytes.emplace_back(f.data.begin(), f.data.end());
    }
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeImage& f = frames[k];
        views.push_back(
            {f.width, f.height, f.channels, f.bits, bytes[k].data(), nullptr, bytes[k].size()});
    }
    return views;
}

TEST(DebevecViews, BytesGiveTheCodeImageCurveAndErrors) {
    // Frames of 98,304 values: two of the input check's blocks, whose scan may stop after the
    // first (debevec.cpp code_range): a frame black or clipped but for its last code is not
    // "entirely" so, and a whole one still is.
    test::SyntheticStackParams sp;
    sp.frames = 3;
    const test::SyntheticStack s =
        test::make_synthetic_stack(test::make_procedural_radiance(256, 128), sp);
    std::vector<std::vector<uint8_t>> bytes;
    const std::vector<CodeView> views = byte_views(s.frames, bytes);
    auto a = recover_response_debevec(s.frames, s.exposure_values);
    auto b = recover_response_debevec(std::span<const CodeView>(views), s.exposure_values);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->curve.g, b->curve.g);
    EXPECT_EQ(a->report.samples_used, b->report.samples_used);
    for (const uint16_t fill : {uint16_t{0}, uint16_t{255}}) {
        std::vector<CodeImage> f = s.frames;
        std::fill(f[1].data.begin(), f[1].data.end(), fill);
        for (const bool whole : {true, false}) {
            if (!whole) {
                f[1].data.back() = 128;
            }
            auto wide = recover_response_debevec(f, s.exposure_values);
            auto in_bytes = recover_response_debevec(
                std::span<const CodeView>(byte_views(f, bytes)), s.exposure_values);
            ASSERT_EQ(wide.ok(), in_bytes.ok()) << fill << " " << whole;
            if (!wide.ok()) {
                EXPECT_EQ(wide.error().to_string(), in_bytes.error().to_string());
            }
            const std::string entirely = fill == 0 ? "entirely black" : "entirely clipped";
            EXPECT_EQ(!wide.ok() && wide.error().message.find(entirely) != std::string::npos, whole)
                << fill << " " << whole;
        }
    }
}

}  // namespace
}  // namespace hdr::response
