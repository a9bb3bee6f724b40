// SPDX-License-Identifier: MIT
// The whole pipeline (response recovery, then merging) against the truth on synthetic stacks
// and against OpenCV's CalibrateDebevec + MergeDebevec on the same frames, synthetic and real.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "hdr/io/ldr.h"
#include "hdr/io/stack_file.h"
#include "hdr/merge/align.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/refine.h"
#include "hdr/pipeline/response_csv.h"
#include "hdr/pipeline/stack.h"
#include "hdr/response/debevec.h"

#include "merge/merge_test_util.h"
#include "support/held_out.h"
#include "support/reexposure.h"
#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::merge {
namespace {

using response::ResponseCurve;

/// OpenCV's linear response Mat (256x1 CV_32FC3, BGR, f^-1(z)) as a ResponseCurve.
ResponseCurve from_cv_response(const cv::Mat& r) {
    ResponseCurve c;
    c.levels = 256;
    for (int z = 0; z < 256; ++z) {
        const cv::Vec3f v = r.at<cv::Vec3f>(z);
        for (int ch = 0; ch < 3; ++ch) {
            c.g[static_cast<size_t>(ch)].push_back(std::log(std::max(v[2 - ch], 1e-12f)));
        }
    }
    return c;
}

struct OpenCvPipeline {
    ResponseCurve curve;
    Image radiance;
};

OpenCvPipeline opencv_pipeline(const std::vector<CodeImage>& frames, const std::vector<double>& t) {
    std::vector<cv::Mat> mats;
    std::vector<float> times;
    for (size_t k = 0; k < frames.size(); ++k) {
        mats.push_back(test::to_mat_bgr8(frames[k]));
        times.push_back(static_cast<float>(t[k]));
    }
    cv::Mat response;
    cv::Mat hdr;
    cv::createCalibrateDebevec()->process(mats, response, times);
    cv::createMergeDebevec()->process(mats, hdr, times, response);
    return {from_cv_response(response), test::from_mat_bgr32(hdr)};
}

using test::reexposure_rms;  // support/reexposure.h

TEST(Pipeline, RecoveredResponseMergeIsCloseToTruthAndBeatsOpenCv) {
    // Frames two stops apart.
    for (auto [file, nframes] : {std::pair{"hdr/grace.hdr", 7}, std::pair{"hdr/uffizi.hdr", 5}}) {
        Image truth = test::load_radiance_hdr(test::shared_data(file));
        ASSERT_FALSE(truth.empty());
        test::SyntheticStackParams sp;
        sp.frames = nframes;
        sp.full_well = 10000;  // as in merge_test.cpp
        test::SyntheticStack s = test::make_synthetic_stack(truth, sp);
        // The default pipeline (merge_stack, hdr-merge): recovery, refinement, merge.
        auto rec = response::recover_response_debevec(s.frames, s.exposure_values);
        ASSERT_TRUE(rec.ok()) << rec.error();
        auto refined = refine_response(s.frames, s.exposure_values, rec->curve);
        ASSERT_TRUE(refined.ok()) << refined.error();
        auto ours = merge_exposures(s.frames, s.exposure_values, refined->curve);
        auto unrefined = merge_exposures(s.frames, s.exposure_values, rec->curve);
        auto ideal = merge_exposures(s.frames, s.exposure_values, s.truth);
        ASSERT_TRUE(ours.ok() && unrefined.ok() && ideal.ok());
        OpenCvPipeline cv = opencv_pipeline(s.frames, s.exposure_values);
        std::vector<uint8_t> mask = test::exposed_samples(truth, s);
        for (size_t i = 0; i < mask.size(); ++i) {
            mask[i] = mask[i] && cv.radiance.data()[i] > 0;
        }
        const double e_ours = test::log_rms_after_scale(ours->radiance, truth, mask);
        const double e_unrefined = test::log_rms_after_scale(unrefined->radiance, truth, mask);
        const double e_ideal = test::log_rms_after_scale(ideal->radiance, truth, mask);
        const double e_cv = test::log_rms_after_scale(cv.radiance, truth, mask);
        std::printf(
            "[ %s ] log-RMS vs truth: recovered and refined %.4f (unrefined %.4f), true "
            "response %.4f, OpenCV %.4f\n",
            file,
            e_ours,
            e_unrefined,
            e_ideal,
            e_cv);
        EXPECT_LT(e_ours, 0.04) << file;
        EXPECT_LT(e_ours, e_ideal + 0.01) << file;
        EXPECT_LT(e_ours, e_cv) << file;
    }
}

TEST(Pipeline, WithinFourPercentAtSmallSensorNoise) {
    // The photon noise of a 4,000 e- full well (a small-sensor compact at base ISO) plus 2 e-
    // read noise, frames two stops apart: the 4% bound holds with the default frame weights
    // (by exposure), and D&M's equal frame weights are worse.
    for (const char* file : {"hdr/grace.hdr", "hdr/uffizi.hdr"}) {
        Image truth = test::load_radiance_hdr(test::shared_data(file));
        ASSERT_FALSE(truth.empty());
        test::SyntheticStackParams sp;
        sp.frames = 6;
        sp.full_well = 4000;
        test::SyntheticStack s = test::make_synthetic_stack(truth, sp);
        auto rec = response::recover_response_debevec(s.frames, s.exposure_values);
        ASSERT_TRUE(rec.ok()) << rec.error();
        MergeParams equal;
        equal.weight_by_exposure = false;
        auto ours = merge_exposures(s.frames, s.exposure_values, rec->curve);
        auto plain = merge_exposures(s.frames, s.exposure_values, rec->curve, equal);
        ASSERT_TRUE(ours.ok() && plain.ok());
        const std::vector<uint8_t> mask = test::exposed_samples(truth, s);
        const double e = test::log_rms_after_scale(ours->radiance, truth, mask);
        const double e_plain = test::log_rms_after_scale(plain->radiance, truth, mask);
        std::printf("[ %s, 4000 e- ] log-RMS vs truth: %.4f (equal frame weights %.4f)\n",
                    file,
                    e,
                    e_plain);
        EXPECT_LT(e, 0.04) << file;
        EXPECT_LT(e, e_plain) << file;
    }
}

TEST(Pipeline, SixteenBitTiffStackThroughFilesRecoveryAndMerge) {
    // 16-bit frames written as TIFF, read back as a stack, response recovered on bins.
    Image truth = test::load_radiance_hdr(test::shared_data("hdr/uffizi.hdr"));
    ASSERT_FALSE(truth.empty());
    test::SyntheticStackParams sp;
    sp.bits = 16;
    sp.full_well = 10000;
    test::SyntheticStack s = test::make_synthetic_stack(truth, sp);
    test::TempDir dir;
    std::vector<std::string> paths;
    for (size_t k = 0; k < s.frames.size(); ++k) {
        paths.push_back(dir.file("f" + std::to_string(k) + ".tif"));
        ASSERT_TRUE(io::write_ldr(paths.back(), s.frames[k]).ok());
    }
    auto frames = io::read_stack_images(paths);
    ASSERT_TRUE(frames.ok()) << frames.error();
    ASSERT_EQ((*frames)[0].bits, 16);
    auto rec = response::recover_response_debevec(*frames, s.exposure_values);
    ASSERT_TRUE(rec.ok()) << rec.error();
    auto merged = merge_exposures(*frames, s.exposure_values, rec->curve);
    ASSERT_TRUE(merged.ok()) << merged.error();
    const std::vector<uint8_t> mask = test::exposed_samples(truth, s);
    const double err = test::log_rms_after_scale(merged->radiance, truth, mask);
    std::printf(
        "[ 16-bit uffizi ] log-RMS vs truth: %.4f (response levels %d)\n", err, rec->curve.levels);
    EXPECT_LT(err, 0.04);
}

#ifdef HDR_MERGE_EXE
/// The largest |g_a(z) − g_b(z)| over channels and levels.
double max_curve_difference(const ResponseCurve& a, const ResponseCurve& b) {
    double d = 0;
    for (size_t c = 0; c < 3; ++c) {
        for (size_t z = 0; z < a.g[c].size() && z < b.g[c].size(); ++z) {
            d = std::max(d, std::abs(a.g[c][z] - b.g[c][z]));
        }
    }
    return d;
}

// hdr-merge --cross-channel[=MU] recovers the response the library does with
// DebevecParams::cross_channel = MU (30 without a value), different from the default's; it is
// refused where no response is recovered.
TEST(MergeCli, CrossChannelFlagGivesTheLibrarysJointResponse) {
    test::TempDir dir;
    const std::string data = std::string(HDR_SAMPLES_DATA) + "/";
    std::vector<std::string> images;
    std::string args;
    for (int k = 0; k < 6; ++k) {
        images.push_back(data + "bracket_" + std::to_string(k) + ".jpg");
        args += images.back() + " ";
    }
    const std::vector<double> times = {1.0 / 1024, 1.0 / 256, 1.0 / 64, 1.0 / 16, 0.25, 1.0};
    args += "--times 1/1024,1/256,1/64,1/16,1/4,1 --quiet ";
    auto cli_curve = [&](const std::string& flags, const std::string& name) {
        const test::CliRun r = test::run_hdr_merge(args + flags + " -o " + dir.file(name + ".hdr") +
                                                   " --response-out " + dir.file(name + ".csv"));
        EXPECT_EQ(r.code, 0) << r.out;
        return pipeline::read_response_csv(dir.file(name + ".csv"));
    };
    auto lib_curve = [&](double mu) {
        pipeline::StackParams sp;  // hdr-merge's defaults
        sp.merge.weighting = sp.debevec.weighting;
        sp.debevec.cross_channel = mu;
        auto r = pipeline::merge_stack(images, times, sp);
        EXPECT_TRUE(r.ok()) << r.error();
        return r.ok() ? r->curve : ResponseCurve{};
    };
    const auto joint = cli_curve("--cross-channel", "joint");
    const auto joint10 = cli_curve("--cross-channel=10", "joint10");
    ASSERT_TRUE(joint.ok() && joint10.ok());
    const ResponseCurve lib_plain = lib_curve(0);
    const ResponseCurve lib_joint = lib_curve(30);
    const ResponseCurve lib_joint10 = lib_curve(10);
    // The CSV keeps 10 significant digits.
    EXPECT_LT(max_curve_difference(*joint, lib_joint), 1e-6);
    EXPECT_LT(max_curve_difference(*joint10, lib_joint10), 1e-6);
    const double changed = max_curve_difference(lib_plain, lib_joint);
    std::printf("[ cross-channel ] demo bracket: largest change of g by mu = 30: %.4f ln units\n",
                changed);
    EXPECT_GT(changed, 1e-3);
    EXPECT_GT(max_curve_difference(lib_joint10, lib_joint), 1e-4);
    for (const char* other : {"--linear", "--response-in "}) {
        std::string flags = other;
        if (flags.find("response-in") != std::string::npos) {
            flags += dir.file("joint.csv");
        }
        const test::CliRun r =
            test::run_hdr_merge(args + flags + " --cross-channel -o " + dir.file("no.hdr"));
        EXPECT_EQ(r.code, 1) << r.out;
        EXPECT_NE(r.out.find("--cross-channel"), std::string::npos) << r.out;
        EXPECT_FALSE(std::filesystem::exists(dir.file("no.hdr")));
    }
}
#endif

/// A real stack of support/held_out.h (its frames, exposure values and whether it needs
/// aligning) and the size this test loads it at.
struct RealStack {
    const char* name;
    int downscale;
};

class RealStacks : public ::testing::TestWithParam<RealStack> {};

TEST_P(RealStacks, ReexposureReproducesThePhotographsBetterThanOpenCv) {
    const RealStack& rs = GetParam();
    const test::RealStackSpec& spec = test::real_stack(rs.name);
    std::vector<CodeImage> frames;
    for (const char* f : spec.files) {
        frames.push_back(test::load_codes(
            test::shared_data(std::string("stacks/") + rs.name + "/" + f), rs.downscale));
        ASSERT_GT(frames.back().width, 0) << f;
    }
    std::vector<double> t = spec.exposures;
    if (spec.align) {
        auto a = align_translation(frames, t);
        ASSERT_TRUE(a.ok());
        frames = aligned_crops(frames, a->shifts);
    }
    // Memorial's frames are padded with pure blue (0, 0, 255): not part of the scene.
    std::vector<uint8_t> mask(frames[0].pixel_count(), 1);
    for (const CodeImage& f : frames) {
        for (size_t i = 0; i < mask.size(); ++i) {
            if (f.data[3 * i] == 0 && f.data[3 * i + 1] == 0 && f.data[3 * i + 2] == 255) {
                mask[i] = 0;
            }
        }
    }
    // Our default pipeline (merge_stack, hdr-merge): recovery, refinement (refine.h), merge
    // (arithmetic mean, frames weighted by exposure: MergeParams); and for the record the
    // unrefined curve, the log-domain mean and D&M's equal frame weights.
    auto rec = response::recover_response_debevec(frames, t);
    ASSERT_TRUE(rec.ok()) << rec.error();
    auto refined = refine_response(frames, t, rec->curve);
    ASSERT_TRUE(refined.ok()) << refined.error();
    const ResponseCurve& curve = refined->curve;
    auto ours = merge_exposures(frames, t, curve);
    auto unrefined = merge_exposures(frames, t, rec->curve);
    MergeParams log_mean;
    log_mean.mean = MergeMean::kLog;
    auto ours_log = merge_exposures(frames, t, curve, log_mean);
    MergeParams equal;
    equal.weight_by_exposure = false;
    auto ours_equal = merge_exposures(frames, t, curve, equal);
    ASSERT_TRUE(ours.ok() && unrefined.ok() && ours_log.ok() && ours_equal.ok());
    OpenCvPipeline cv = opencv_pipeline(frames, t);
    const double e_ours = reexposure_rms(ours->radiance, curve, frames, t, mask);
    const double e_unrefined = reexposure_rms(unrefined->radiance, rec->curve, frames, t, mask);
    const double e_log = reexposure_rms(ours_log->radiance, curve, frames, t, mask);
    const double e_equal = reexposure_rms(ours_equal->radiance, curve, frames, t, mask);
    const double e_cv = reexposure_rms(cv.radiance, cv.curve, frames, t, mask);
    std::printf(
        "[ %s ] re-exposure RMS code-value error: ours %.2f (default), %.2f (unrefined curve), "
        "%.2f (log mean), %.2f (equal frame weights); OpenCV %.2f; ratio %.2f\n",
        rs.name,
        e_ours,
        e_unrefined,
        e_log,
        e_equal,
        e_cv,
        e_ours / e_cv);
    EXPECT_LT(e_ours, e_cv);
    // The refinement helps on every real stack.
    EXPECT_LT(e_ours, e_unrefined);
}

INSTANTIATE_TEST_SUITE_P(SharedData,
                         RealStacks,
                         // The Nikon D90's ISO 2500-6400 JPEGs: without the refinement OpenCV's
                         // pipeline reproduced these frames better (5.19 vs 4.48).
                         ::testing::Values(RealStack{"memorial", 2},
                                           RealStack{"canon_s45", 2},
                                           RealStack{"stlouis_arch", 4},
                                           RealStack{"nikon_d90_night", 8}),
                         [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace hdr::merge
