// SPDX-License-Identifier: MIT
// The whole pipeline (response recovery, then merging) against the truth on synthetic stacks
// and against OpenCV's CalibrateDebevec + MergeDebevec on the same frames, synthetic and real.

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "hdr/io/ldr.h"
#include "hdr/io/stack_file.h"
#include "hdr/merge/align.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/refine.h"
#include "hdr/response/debevec.h"

#include "merge/merge_test_util.h"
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

struct RealStack {
    const char* name;
    std::vector<const char*> files;
    std::vector<double> times;
    int downscale;
    bool align;
};

class RealStacks : public ::testing::TestWithParam<RealStack> {};

TEST_P(RealStacks, ReexposureReproducesThePhotographsBetterThanOpenCv) {
    const RealStack& rs = GetParam();
    std::vector<CodeImage> frames;
    for (const char* f : rs.files) {
        frames.push_back(test::load_codes(
            test::shared_data(std::string("stacks/") + rs.name + "/" + f), rs.downscale));
        ASSERT_GT(frames.back().width, 0) << f;
    }
    std::vector<double> t = rs.times;
    if (rs.align) {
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

INSTANTIATE_TEST_SUITE_P(
    SharedData,
    RealStacks,
    ::testing::Values(RealStack{"memorial",
                                {"memorial0061.png",
                                 "memorial0063.png",
                                 "memorial0065.png",
                                 "memorial0067.png",
                                 "memorial0069.png",
                                 "memorial0071.png",
                                 "memorial0073.png"},
                                {32, 8, 2, 0.5, 0.125, 1.0 / 32, 1.0 / 128},
                                2,
                                false},
                      RealStack{"canon_s45",
                                {"img01.jpg",
                                 "img03.jpg",
                                 "img05.jpg",
                                 "img07.jpg",
                                 "img09.jpg",
                                 "img11.jpg",
                                 "img13.jpg"},
                                {13, 4, 1, 0.3, 1.0 / 60, 1.0 / 320, 1.0 / 1000},
                                2,
                                false},
                      RealStack{"stlouis_arch",
                                {"StLouisArchMultExpEV-4.72.jpeg",
                                 "StLouisArchMultExpEV-1.82.jpeg",
                                 "StLouisArchMultExpEV+1.51.jpeg",
                                 "StLouisArchMultExpEV+4.09.jpeg"},
                                {1.0 / 30, 0.25, 2.5, 15},
                                4,
                                true},
                      // t * ISO / N^2 relative to 0011 (f/16 throughout; 0012 duplicates 0011's
                      // exposure). ISO 2500-6400 JPEGs: without the refinement OpenCV's pipeline
                      // reproduced these frames better (5.19 vs 4.48).
                      RealStack{"nikon_d90_night",
                                {"0011.JPG", "0013.JPG", "0014.JPG", "0015.JPG"},
                                {4.0, 2.56, 1.28, 0.64},
                                8,
                                false}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace hdr::merge
