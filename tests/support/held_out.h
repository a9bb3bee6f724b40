// SPDX-License-Identifier: MIT
#pragma once

// The held-out score of a merge pipeline on a real bracket, shared by the merge test (reduced
// size) and bench_merge (full resolution): for each interior frame k of the stack, the
// pipeline gets the other frames only (its response is recovered without frame k), and the
// merged map is re-exposed through the recovered response at frame k's exposure value
// (merge::reexpose). The score is the RMS code-value difference from the photograph over its
// unclipped pixels (every channel in 1..254 of 255). Unlike the re-exposure error of the frames
// the pipeline saw (which refine_response minimises: a self-consistency figure), frame k never
// entered the fit, so this measures prediction.
//
// Both pipelines get the same frames and the same exposure values: ours (merge_frames with its
// defaults: Debevec-Malik recovery, refinement, exposure-weighted arithmetic merge) and
// OpenCV 4.6's CalibrateDebevec + MergeDebevec at their defaults. The St. Louis Arch frames
// are hand-held: all four are aligned once (align_translation, then aligned_crops) before the
// score, so both pipelines see the same pixel-aligned crops (alignment uses the held-out frame's
// geometry, not its codes' values, for either side).

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/merge/align.h"
#include "hdr/merge/merge.h"
#include "hdr/merge/stack.h"
#include "hdr/response/response_curve.h"

#include "support/cv_codes.h"

namespace hdr::test {

/// One of the four real brackets of ../shared/data/stacks, as the merge tests use them: which
/// frames, their exposure values (seconds; t·ISO/N² relative for the Nikon), and whether the
/// frames need aligning.
struct RealStackSpec {
    const char* name;
    std::vector<const char*> files;
    std::vector<double> exposures;
    bool align = false;
};

/// Memorial and the Canon S45: every other frame (two stops apart; seven each). St. Louis:
/// all four. Nikon D90: 0011, 0013-0015 (0012 duplicates 0011's exposure value).
inline const std::vector<RealStackSpec>& real_stacks() {
    static const std::vector<RealStackSpec> stacks = {
        {"memorial",
         {"memorial0061.png",
          "memorial0063.png",
          "memorial0065.png",
          "memorial0067.png",
          "memorial0069.png",
          "memorial0071.png",
          "memorial0073.png"},
         {32, 8, 2, 0.5, 0.125, 1.0 / 32, 1.0 / 128}},
        {"canon_s45",
         {"img01.jpg",
          "img03.jpg",
          "img05.jpg",
          "img07.jpg",
          "img09.jpg",
          "img11.jpg",
          "img13.jpg"},
         {13, 4, 1, 0.3, 1.0 / 60, 1.0 / 320, 1.0 / 1000}},
        {"stlouis_arch",
         {"StLouisArchMultExpEV-4.72.jpeg",
          "StLouisArchMultExpEV-1.82.jpeg",
          "StLouisArchMultExpEV+1.51.jpeg",
          "StLouisArchMultExpEV+4.09.jpeg"},
         {1.0 / 30, 0.25, 2.5, 15},
         true},
        {"nikon_d90_night",
         {"0011.JPG", "0013.JPG", "0014.JPG", "0015.JPG"},
         {4.0, 2.56, 1.28, 0.64}},
    };
    return stacks;
}

/// The real_stacks() entry named `name` (HDR_CHECK: one of the four).
inline const RealStackSpec& real_stack(std::string_view name) {
    for (const RealStackSpec& s : real_stacks()) {
        if (name == s.name) {
            return s;
        }
    }
    HDR_CHECK(false) << "no real stack named " << name;
    return real_stacks().front();
}

/// A loaded real bracket: frames (aligned crops where the spec says so), exposure values, and
/// a per-pixel mask of scene pixels (0 where every frame is Memorial's pure-blue padding).
struct LoadedStack {
    std::vector<CodeImage> frames;
    std::vector<double> exposures;
    std::vector<uint8_t> scene;
};

/// Loads `spec` from `stacks_dir`/<name>/ at 1/`downscale` size (load_codes: JPEG DCT
/// scaling or area averaging). Errors name the file that did not load.
inline Result<LoadedStack> load_real_stack(const std::string& stacks_dir,
                                           const RealStackSpec& spec,
                                           int downscale) {
    LoadedStack s;
    for (const char* f : spec.files) {
        const std::string path = stacks_dir + "/" + spec.name + "/" + f;
        s.frames.push_back(load_codes(path, downscale));
        if (s.frames.back().width == 0) {
            return make_error(ErrorCode::kIoError, path, "cannot read");
        }
    }
    s.exposures = spec.exposures;
    if (spec.align) {
        HDR_ASSIGN_OR_RETURN(const merge::AlignResult a,
                             merge::align_translation(s.frames, s.exposures));
        s.frames = merge::aligned_crops(s.frames, a.shifts);
    }
    s.scene.assign(s.frames[0].pixel_count(), 0);
    for (const CodeImage& f : s.frames) {
        for (size_t i = 0; i < s.scene.size(); ++i) {
            const bool pad =
                f.data[3 * i] == 0 && f.data[3 * i + 1] == 0 && f.data[3 * i + 2] == 255;
            s.scene[i] |= pad ? 0 : 1;
        }
    }
    return s;
}

/// What a merge pipeline returns: the radiance map and the response it used (g = ln f⁻¹).
struct PipelineOutput {
    Image radiance;
    response::ResponseCurve curve;
};

using Pipeline = std::function<Result<PipelineOutput>(const std::vector<CodeImage>& frames,
                                                      const std::vector<double>& exposures)>;

/// Ours: merge_frames with its defaults (what hdr-merge does after reading the files).
inline Result<PipelineOutput> ours_default_pipeline(const std::vector<CodeImage>& frames,
                                                    const std::vector<double>& exposures) {
    HDR_ASSIGN_OR_RETURN(merge::StackMergeResult r, merge::merge_frames(frames, exposures));
    return PipelineOutput{std::move(r.merged.radiance), std::move(r.curve)};
}

/// OpenCV 4.6: CalibrateDebevec and MergeDebevec, both at their defaults, on the same frames
/// and exposure values; its response (f⁻¹, BGR) converted to ln f⁻¹ in RGB order.
inline Result<PipelineOutput> opencv_default_pipeline(const std::vector<CodeImage>& frames,
                                                      const std::vector<double>& exposures) {
    std::vector<cv::Mat> mats;
    std::vector<float> times;
    for (size_t k = 0; k < frames.size(); ++k) {
        mats.push_back(to_mat_bgr8(frames[k]));
        times.push_back(static_cast<float>(exposures[k]));
    }
    cv::Mat response;
    cv::Mat hdr;
    try {
        cv::createCalibrateDebevec()->process(mats, response, times);
        cv::createMergeDebevec()->process(mats, hdr, times, response);
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "OpenCV", e.what());
    }
    PipelineOutput out;
    out.radiance = from_mat_bgr32(hdr);
    out.curve.levels = 256;
    for (int z = 0; z < 256; ++z) {
        const cv::Vec3f v = response.at<cv::Vec3f>(z);
        for (int c = 0; c < 3; ++c) {
            out.curve.g[static_cast<size_t>(c)].push_back(
                std::log(std::max(static_cast<double>(v[2 - c]), 1e-12)));
        }
    }
    return out;
}

/// The score of one held-out frame.
struct HeldOutFrame {
    size_t frame = 0;    ///< index in the stack
    double rms = 0.0;    ///< RMS code-value error over the compared samples
    size_t samples = 0;  ///< compared samples (3 per unclipped scene pixel)
};

struct HeldOutScore {
    std::vector<HeldOutFrame> frames;  ///< one per interior frame, in stack order
    double rms = 0.0;                  ///< pooled over every held-out frame's samples
};

/// The held-out score of `pipeline` on `stack` (see the file comment). Errors: the pipeline's.
inline Result<HeldOutScore> held_out_score(const LoadedStack& stack, const Pipeline& pipeline) {
    HeldOutScore score;
    double pooled_sq = 0.0;
    size_t pooled_n = 0;
    const size_t n = stack.frames.size();
    for (size_t k = 1; k + 1 < n; ++k) {
        std::vector<CodeImage> others;
        std::vector<double> others_t;
        for (size_t j = 0; j < n; ++j) {
            if (j != k) {
                others.push_back(stack.frames[j]);
                others_t.push_back(stack.exposures[j]);
            }
        }
        HDR_ASSIGN_OR_RETURN(const PipelineOutput out, pipeline(others, others_t));
        const CodeImage predicted = merge::reexpose(out.radiance, stack.exposures[k], out.curve);
        const CodeImage& photo = stack.frames[k];
        double sq = 0.0;
        size_t m = 0;
        for (size_t i = 0; i < photo.pixel_count(); ++i) {
            const uint16_t* z = &photo.data[3 * i];
            if (!stack.scene[i] || z[0] < 1 || z[0] > 254 || z[1] < 1 || z[1] > 254 || z[2] < 1 ||
                z[2] > 254) {
                continue;
            }
            for (int c = 0; c < 3; ++c) {
                const double d = double(z[c]) - double(predicted.data[3 * i + c]);
                sq += d * d;
            }
            m += 3;
        }
        score.frames.push_back({k, m > 0 ? std::sqrt(sq / double(m)) : NAN, m});
        pooled_sq += sq;
        pooled_n += m;
    }
    score.rms = pooled_n > 0 ? std::sqrt(pooled_sq / double(pooled_n)) : NAN;
    return score;
}

}  // namespace hdr::test
