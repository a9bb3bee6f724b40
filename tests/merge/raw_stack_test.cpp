// SPDX-License-Identifier: MIT
// Raw brackets (issue #17): synthetic DNGs from a known camera-RGB radiance map
// (support/dng_writer), read with LibRaw and merged without any response
// (pipeline::merge_raw_stack, merge::merge_linear), checked against the truth: exposure ratios
// from the metadata, the merged radiance, zero weight for clipped samples per channel, and
// hdr-merge on a DNG bracket.

#include "hdr/pipeline/raw_stack.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "hdr/io/image_io.h"
#include "hdr/merge/linear_merge.h"

#include "merge/merge_test_util.h"
#include "support/dng_writer.h"
#include "support/test_support.h"

namespace hdr::pipeline {
namespace {

constexpr int kW = 128;
constexpr int kH = 96;
// Luminance from 1/1000 to 1 across x (colour factors up to 1.2), and a highlight disc of 4
// at the centre. With e = 1/8, 1/2, 2 the longest frame clips where the luminance passes 0.5
// (the right tenth of the ramp) and in the disc, the middle frame in the disc only, and the
// shortest frame never (the disc reaches X = 0.5 there).
const std::vector<double> kTimes = {1.0 / 8, 1.0 / 2, 2.0};
constexpr double kHighlight = 4.0;

struct Bracket {
    Image truth;  // camera RGB radiance: x / e of a noise-free, unclipped frame
    std::vector<std::string> paths;
    std::vector<test::DngFrame> frames;
};

Bracket write_bracket(const test::TempDir& dir,
                      std::vector<double> times = kTimes,
                      std::vector<int> isos = {},
                      uint64_t seed = 7) {
    Bracket b;
    b.truth = test::make_raw_scene(kW, kH, 1000.0, kHighlight);
    test::RawBracketParams p;
    p.times = std::move(times);
    p.isos = std::move(isos);
    p.seed = seed;
    b.frames = test::make_raw_bracket(b.truth, p);
    for (size_t k = 0; k < b.frames.size(); ++k) {
        b.paths.push_back(dir.file("f" + std::to_string(k) + ".dng"));
        EXPECT_EQ(test::write_dng(b.paths.back(), b.frames[k]), "");
    }
    return b;
}

/// Relative errors |a/b - 1| of one channel (or all when c < 0) over the pixels `keep` selects,
/// at least 4 px from the border (where demosaicing has no neighbours).
template <class Keep>
std::vector<double> rel_errors(const Image& a, const Image& b, int c, Keep keep) {
    std::vector<double> e;
    for (int y = 4; y < a.height() - 4; ++y) {
        for (int x = 4; x < a.width() - 4; ++x) {
            if (!keep(x, y)) {
                continue;
            }
            for (int ch = 0; ch < 3; ++ch) {
                if (c >= 0 && ch != c) {
                    continue;
                }
                e.push_back(std::abs(a.at(x, y, ch) / b.at(x, y, ch) - 1.0));
            }
        }
    }
    return e;
}

double rms(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) {
        s += x * x;
    }
    return v.empty() ? 0 : std::sqrt(s / v.size());
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return 0;
    }
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * (v.size() - 1))];
}

bool in_disc(int x, int y, double margin) {
    return std::hypot(x - 0.5 * kW, y - 0.5 * kH) < 0.12 * std::min(kW, kH) - margin;
}

bool outside_disc(int x, int y) {
    return std::hypot(x - 0.5 * kW, y - 0.5 * kH) > 0.12 * std::min(kW, kH) + 6;
}

/// The merge's relative standard deviation at radiance L (per sample) under the generator's
/// noise model (its defaults: 20000 electrons at the white level at ISO 100, 4 electrons of
/// read noise) with inverse-variance weights: 1 / sqrt(Σ_k e_k² / σ²_k) / L over the frames
/// not clipped there, σ²_k = X g_k / W + (r g_k / W)², g_k = ISO_k / 100.
double predicted_rel_sd(double L, const std::vector<double>& e, const std::vector<double>& g = {}) {
    const double W = 20000;
    const double r = 4;
    double info = 0;
    for (size_t k = 0; k < e.size(); ++k) {
        const double X = L * e[k];
        const double gk = g.empty() ? 1.0 : g[k];
        if (X >= 0.99) {
            continue;
        }
        info += e[k] * e[k] / (X * gk / W + (r * gk / W) * (r * gk / W));
    }
    return 1.0 / std::sqrt(info) / L;
}

/// Per sample over the pixels `keep` selects (4 px from the border): the merge's error in units
/// of its predicted standard deviation, (a/truth - 1) / predicted_rel_sd. Under the noise model
/// these are about N(0, 1), a little narrower where demosaicing interpolated (an average of
/// neighbouring sites); a wrong exposure ratio, weight or unmasked clipped sample widens them.
template <class Keep>
std::vector<double> z_scores(const Image& a,
                             const Image& truth,
                             Keep keep,
                             const std::vector<double>& e,
                             const std::vector<double>& g = {}) {
    std::vector<double> z;
    for (int y = 4; y < a.height() - 4; ++y) {
        for (int x = 4; x < a.width() - 4; ++x) {
            if (!keep(x, y)) {
                continue;
            }
            for (int c = 0; c < 3; ++c) {
                const double L = truth.at(x, y, c);
                z.push_back((a.at(x, y, c) / L - 1.0) / predicted_rel_sd(L, e, g));
            }
        }
    }
    return z;
}

double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) {
        s += x;
    }
    return v.empty() ? 0 : s / v.size();
}

std::vector<double> abs_of(std::vector<double> v) {
    for (double& x : v) {
        x = std::abs(x);
    }
    return v;
}

TEST(RawStack, ExposureRatiosComeFromTheMetadata) {
    test::TempDir dir;
    // Auto ISO: the same time at ISO 100 and 400, then four times longer at ISO 100.
    const Bracket b = write_bracket(dir, {1.0 / 8, 1.0 / 8, 1.0 / 2}, {100, 400, 100});
    auto f = frames_from_raw(b.paths);
    ASSERT_TRUE(f.ok()) << f.error();
    ASSERT_EQ(f->exposures.size(), 3u);
    EXPECT_NEAR(f->exposures[0], 0.125, 1e-9);
    EXPECT_NEAR(f->exposures[1] / f->exposures[0], 4.0, 1e-9);
    EXPECT_NEAR(f->exposures[2] / f->exposures[0], 4.0, 1e-9);
    EXPECT_EQ(*f->infos[1].iso, 400);
    EXPECT_NEAR(*f->infos[2].exposure_time, 0.5, 1e-9);
    EXPECT_NEAR(*f->infos[0].f_number, 8.0, 1e-6);
    EXPECT_TRUE(*is_raw_stack(b.paths));
    EXPECT_FALSE(*is_raw_stack(std::vector<std::string>{"a.jpg", "b.png"}));
    auto mixed = is_raw_stack(std::vector<std::string>{"a.dng", "b.jpg"});
    ASSERT_FALSE(mixed.ok());
    EXPECT_NE(mixed.error().message.find("b.jpg"), std::string::npos);
}

TEST(RawStack, MergedRadianceMatchesTheTruth) {
    test::TempDir dir;
    const Bracket b = write_bracket(dir);
    auto f = frames_from_raw(b.paths);
    ASSERT_TRUE(f.ok()) << f.error();
    RawStackParams p;
    p.white_balance = *io::parse_white_balance("none");
    std::vector<std::string> stages;
    auto r = merge_raw_stack(b.paths, f->exposures, p, [&](std::string_view s, double) {
        if (stages.empty() || stages.back() != s) {
            stages.emplace_back(s);
        }
    });
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(stages, (std::vector<std::string>{"reading", "merging"}));
    EXPECT_EQ(r->report.clipped_samples, 0u);  // the shortest frame clips nowhere
    EXPECT_GT(r->infos[2].clipped_sites, 1000u);
    const Image& m = r->camera_radiance;

    // Away from the disc's edge: the ramp (the right tenth clipped in the longest frame, the
    // left end at 40 electrons in it) and the disc's inside (clipped in two of three frames),
    // in units of the noise the merge must have (z_scores). Measured with seed 7: RMS z 1.06
    // on the ramp and 0.97 in the disc, 99th percentile of |z| 3.01 and 2.65 (a normal law: 1
    // and 2.58), mean z -0.006 and 0.020; relative RMS 6.0 % on the ramp (its dark end) and
    // 0.97 % in the disc. Over seeds 1-5: RMS z 1.04-1.08 and 0.91-0.97, 99th 2.89-3.12 and
    // 2.27-2.78, mean z within 0.031 and 0.16. Bounds: RMS z < 1.2, 99th < 3.3, |mean z| < 0.1
    // on the ramp and < 0.25 in the disc (3 standard errors of its ~180 independent sites).
    const auto zr = z_scores(m, b.truth, outside_disc, f->exposures);
    const auto zd = z_scores(
        m, b.truth, [](int x, int y) { return in_disc(x, y, 4); }, f->exposures);
    std::printf(
        "raw merge vs truth, in predicted noise units: ramp RMS z %.3f, 99th |z| %.2f, "
        "mean z %.3f (relative RMS %.4f); disc RMS z %.3f, 99th |z| %.2f, mean z %.3f "
        "(relative RMS %.4f)\n",
        rms(zr),
        quantile(abs_of(zr), 0.99),
        mean(zr),
        rms(rel_errors(m, b.truth, -1, outside_disc)),
        rms(zd),
        quantile(abs_of(zd), 0.99),
        mean(zd),
        rms(rel_errors(m, b.truth, -1, [](int x, int y) { return in_disc(x, y, 4); })));
    EXPECT_LT(rms(zr), 1.2);
    EXPECT_LT(quantile(abs_of(zr), 0.99), 3.3);
    EXPECT_LT(std::abs(mean(zr)), 0.1);
    EXPECT_LT(rms(zd), 1.2);
    EXPECT_LT(quantile(abs_of(zd), 0.99), 3.3);
    EXPECT_LT(std::abs(mean(zd)), 0.25);

    // Rec.709 is rgb_cam · diag(wb) · camera (wb none: 1).
    const Image expect = io::camera_to_rec709(m, {1, 1, 1}, r->rgb_cam);
    EXPECT_LE(test::max_abs_diff(r->radiance, expect), 1e-6);
}

TEST(RawStack, ClippedSamplesGetZeroWeight) {
    // The same frames merged with and without their clipped masks: in the disc, where the two
    // longer frames clip, the masked merge is right (the shortest frame's value) and the
    // unmasked one is pulled towards the clipped frames' lower bounds (x = 1 at e = 2: 0.5,
    // against 4).
    test::TempDir dir;
    const Bracket b = write_bracket(dir);
    std::vector<io::RawImage> raws;
    for (const std::string& p : b.paths) {
        auto r = io::read_raw(p);
        ASSERT_TRUE(r.ok()) << r.error();
        raws.push_back(std::move(*r));
    }
    auto merge = [&](bool masks) {
        std::vector<merge::LinearFrame> frames;
        for (size_t k = 0; k < raws.size(); ++k) {
            merge::LinearFrame f;
            f.values = &raws[k].camera;
            if (masks) {
                f.clipped = raws[k].clipped;
            }
            f.exposure = kTimes[k];
            frames.push_back(f);
        }
        auto r = merge::merge_linear(frames);
        EXPECT_TRUE(r.ok()) << r.error();
        return std::move(r->radiance);
    };
    const Image masked = merge(true);
    const Image unmasked = merge(false);
    const auto good =
        rel_errors(masked, b.truth, -1, [](int x, int y) { return in_disc(x, y, 4); });
    const auto bad =
        rel_errors(unmasked, b.truth, -1, [](int x, int y) { return in_disc(x, y, 4); });
    std::printf(
        "disc, longest frames clipped: masked RMS %.4f, unmasked RMS %.4f\n", rms(good), rms(bad));
    EXPECT_LT(rms(good), 0.01);
    EXPECT_GT(rms(bad), 0.5);

    // Per channel: where the longest frame's red (or blue) clipped and its green did not, its
    // green keeps its weight. Measured there (seed 7, 117 px): the merged green's RMS error
    // 0.68 %, as predicted with that frame's green (0.70 %), against the 1.43 % of a merge
    // without it (seeds 1-5: 0.59-0.66 %) — so green is not masked with red, and the unmasked
    // green is not biased by the clipped red beside it (the AHD cross-channel terms the mask
    // leaves out).
    const std::vector<uint8_t>& cl = raws[2].clipped;
    auto only_rb = [&](int x, int y) {
        const size_t i = (static_cast<size_t>(y) * kW + x) * 3;
        return outside_disc(x, y) && (cl[i] || cl[i + 2]) && !cl[i + 1];
    };
    size_t count = 0;
    for (int y = 4; y < kH - 4; ++y) {
        for (int x = 4; x < kW - 4; ++x) {
            count += only_rb(x, y);
        }
    }
    ASSERT_GT(count, 100u);
    const auto green = rel_errors(masked, b.truth, 1, only_rb);
    double pred_without = 0;
    double pred_with = 0;
    for (int y = 4; y < kH - 4; ++y) {
        for (int x = 4; x < kW - 4; ++x) {
            if (only_rb(x, y)) {
                const double L = b.truth.at(x, y, 1);
                const double a = predicted_rel_sd(L, kTimes);
                const double w = predicted_rel_sd(L, {kTimes[0], kTimes[1]});
                pred_with += a * a;
                pred_without += w * w;
            }
        }
    }
    pred_with = std::sqrt(pred_with / count);
    pred_without = std::sqrt(pred_without / count);
    std::printf(
        "green where only red/blue clipped (%zu px): RMS %.4f (with the long frame's "
        "green predicted %.4f, without %.4f)\n",
        count,
        rms(green),
        pred_with,
        pred_without);
    EXPECT_LT(rms(green), pred_without);
}

TEST(RawStack, NoiseModelMattersLittleAndTheSecondPassRemovesTheBias) {
    // The frames are made with 20000 electrons at white and 4 of read noise; merge_linear is
    // given wrong models (4x fewer or more electrons, no or 4x more read noise) and a single
    // pass (variance at the observed value). Measured on the ramp (seed 7), RMS z / mean z:
    // the true model 1.061 / -0.006; full well 5000: 1.065 / -0.006, 80000: 1.063 / -0.005;
    // read noise 0: 1.070 / -0.003, 16: 1.077 / -0.005 (so the defaults need no calibration
    // to within a few % of the optimal noise); a single pass 1.066 / -0.058, biased low by
    // weighting the brighter noisy samples less (4 standard errors of the mean), which the
    // second pass removes. Bounds: RMS z < 1.3 for every model, the single pass's mean below
    // -0.03 and the two-pass mean within 0.02.
    test::TempDir dir;
    const Bracket b = write_bracket(dir);
    std::vector<io::RawImage> raws;
    for (const std::string& p : b.paths) {
        auto r = io::read_raw(p);
        ASSERT_TRUE(r.ok()) << r.error();
        raws.push_back(std::move(*r));
    }
    auto run = [&](const merge::LinearMergeParams& p) {
        std::vector<merge::LinearFrame> frames;
        for (size_t k = 0; k < raws.size(); ++k) {
            frames.push_back({&raws[k].camera, raws[k].clipped, kTimes[k], 1.0});
        }
        auto r = merge::merge_linear(frames, p);
        EXPECT_TRUE(r.ok()) << r.error();
        const auto z = z_scores(r->radiance, b.truth, outside_disc, kTimes);
        return std::pair{rms(z), mean(z)};
    };
    const auto [z0, m0] = run({});
    std::printf("noise model: defaults RMS z %.3f mean z %.3f\n", z0, m0);
    for (const auto& [fw, rn] :
         {std::pair{5000.0, 4.0}, {80000.0, 4.0}, {20000.0, 0.0}, {20000.0, 16.0}}) {
        merge::LinearMergeParams p;
        p.noise.full_well = fw;
        p.noise.read_noise = rn;
        const auto [z, m] = run(p);
        std::printf(
            "noise model: full well %.0f, read noise %.0f: RMS z %.3f mean z %.3f\n", fw, rn, z, m);
        EXPECT_LT(z, 1.3);
    }
    merge::LinearMergeParams single;
    single.reestimate = false;
    const auto [z1, m1] = run(single);
    std::printf("noise model: single pass: RMS z %.3f mean z %.3f\n", z1, m1);
    EXPECT_LT(m1, -0.03);
    EXPECT_LT(std::abs(m0), 0.02);
}

TEST(RawStack, IsoChangesOnlyTheNoiseNotTheRadiance) {
    // Auto ISO: frame 2 at ISO 400 and a quarter of the time has frame 1's exposure value;
    // the merge must land on the same radiance (exposure ratio from t · ISO).
    test::TempDir dir;
    const Bracket b = write_bracket(dir, {1.0 / 8, 1.0 / 8, 2.0}, {100, 400, 100});
    auto f = frames_from_raw(b.paths);
    ASSERT_TRUE(f.ok()) << f.error();
    RawStackParams p;
    p.white_balance.mode = io::WhiteBalanceMode::kNone;
    auto r = merge_raw_stack(b.paths, f->exposures, p);
    ASSERT_TRUE(r.ok()) << r.error();
    const auto z = z_scores(r->camera_radiance, b.truth, outside_disc, f->exposures, {1, 4, 1});
    std::printf("auto-ISO bracket: RMS z %.3f, mean z %.3f\n", rms(z), mean(z));
    EXPECT_LT(std::abs(mean(z)), 0.1) << "biased: an exposure ratio is off";
    EXPECT_LT(rms(z), 1.2);
}

TEST(RawStack, BadInputNamesTheFile) {
    test::TempDir dir;
    const Bracket b = write_bracket(dir);
    std::vector<std::string> paths = b.paths;
    const std::string cut = dir.file("cut.dng");
    std::filesystem::copy_file(paths[1], cut);
    std::filesystem::resize_file(cut, std::filesystem::file_size(cut) / 3);
    paths[1] = cut;
    auto r = merge_raw_stack(paths, kTimes);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(cut), std::string::npos) << r.error();
    test::expect_error(frames_from_raw(std::vector<std::string>{b.paths[0], dir.file("no.dng")}),
                       ErrorCode::kIoError,
                       dir.file("no.dng"));
    auto one = merge_raw_stack(std::vector<std::string>{b.paths[0]}, std::vector<double>{1.0});
    test::expect_error(one, ErrorCode::kInvalidData, b.paths[0], "only image");
    // A frame of another size.
    test::DngFrame small = b.frames[0];
    small.width = kW / 2;
    small.cfa.resize(static_cast<size_t>(small.width) * small.height);
    const std::string other = dir.file("small.dng");
    ASSERT_EQ(test::write_dng(other, small), "");
    test::expect_error(
        merge_raw_stack(std::vector<std::string>{b.paths[0], other}, std::vector<double>{1, 2}),
        ErrorCode::kInvalidData,
        other);
}

#ifdef HDR_MERGE_EXE
using test::CliRun;

CliRun run(const std::string& args) {
    return test::run_hdr_merge(args);
}

TEST(RawStackCli, HdrMergeMergesADngBracket) {
    test::TempDir dir;
    const Bracket b = write_bracket(dir);
    const std::string out = dir.file("out.exr");
    CliRun r = run(b.paths[0] + " " + b.paths[1] + " " + b.paths[2] + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("raw"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("ISO"), std::string::npos) << r.out;  // the frame table
    auto img = io::read_image(out);
    ASSERT_TRUE(img.ok()) << img.error();
    // The same as the library's merge (EXR half: within its rounding, 2^-11 relative), and
    // unbiased against the truth in Rec.709, rgb_cam · diag(as-shot of frame 1) · radiance:
    // the mean relative error per channel over the ramp's brighter half (truth > 0.03, where
    // the noise is below 3 %; Rec.709 channels mix the camera's, so a wrong balance or matrix
    // shows as a bias of several %) within 0.3 %.
    auto frames = frames_from_raw(b.paths);
    ASSERT_TRUE(frames.ok());
    auto lib = merge_raw_stack(b.paths, frames->exposures);
    ASSERT_TRUE(lib.ok()) << lib.error();
    EXPECT_LE(test::max_rel_diff(*img, lib->radiance, 1e-3), 1e-3);
    auto info = io::read_raw_info(b.paths[0]);
    ASSERT_TRUE(info.ok());
    const Image truth = io::camera_to_rec709(b.truth, info->as_shot, info->rgb_cam);
    for (int c = 0; c < 3; ++c) {
        std::vector<double> e;
        for (int y = 4; y < kH - 4; ++y) {
            for (int x = 4; x < kW - 4; ++x) {
                if (outside_disc(x, y) && truth.at(x, y, c) > 0.03) {
                    e.push_back(img->at(x, y, c) / truth.at(x, y, c) - 1);
                }
            }
        }
        std::printf(
            "hdr-merge on the DNG bracket, Rec.709 channel %d: mean error %.5f over %zu "
            "px\n",
            c,
            mean(e),
            e.size());
        EXPECT_LT(std::abs(mean(e)), 0.003) << "channel " << c;
    }

    // Flags of response recovery do not apply to raw frames, and are refused.
    const std::string out2 = dir.file("out2.exr");
    for (const char* flag : {"--lambda 10", "--samples 50", "--linear", "--deghost"}) {
        CliRun refused = run(b.paths[0] + " " + b.paths[1] + " -o " + out2 + " " + flag);
        EXPECT_EQ(refused.code, 1) << flag << ": " << refused.out;
        EXPECT_NE(refused.out.find("raw"), std::string::npos) << refused.out;
        EXPECT_FALSE(std::filesystem::exists(out2));
    }
    // --wb: none gives camera RGB through rgb_cam alone; a bad value is a usage error.
    CliRun none = run(b.paths[0] + " " + b.paths[1] + " " + b.paths[2] + " -o " + out2 +
                      " --wb none --float");
    ASSERT_EQ(none.code, 0) << none.out;
    auto img_none = io::read_image(out2);
    ASSERT_TRUE(img_none.ok());
    lib = merge_raw_stack(b.paths, frames->exposures, [] {
        RawStackParams p;
        p.white_balance.mode = io::WhiteBalanceMode::kNone;
        return p;
    }());
    ASSERT_TRUE(lib.ok());
    EXPECT_LE(test::max_rel_diff(*img_none, lib->radiance, 1e-6), 1e-6);
    EXPECT_EQ(run(b.paths[0] + " " + b.paths[1] + " -o " + dir.file("o3.exr") + " --wb auto").code,
              1);
    // A truncated frame: exit 2, the file named, no output.
    const std::string cut = dir.file("cut.dng");
    std::filesystem::copy_file(b.paths[2], cut);
    std::filesystem::resize_file(cut, std::filesystem::file_size(cut) / 3);
    const std::string out4 = dir.file("o4.exr");
    CliRun bad = run(b.paths[0] + " " + cut + " -o " + out4);
    EXPECT_EQ(bad.code, 2) << bad.out;
    EXPECT_NE(bad.out.find("cut.dng"), std::string::npos) << bad.out;
    EXPECT_FALSE(std::filesystem::exists(out4));
}
#endif

}  // namespace
}  // namespace hdr::pipeline
