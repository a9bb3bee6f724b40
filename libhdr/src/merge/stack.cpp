// SPDX-License-Identifier: MIT
#include "hdr/merge/stack.h"

#include <utility>

#include "hdr/io/exif.h"
#include "hdr/io/stack_file.h"
#include "hdr/response/response_curve.h"

namespace hdr::merge {
namespace {

ProgressFn stage(const StageProgressFn& progress, std::string_view name) {
    if (!progress) {
        return {};
    }
    return [progress, name](double f) { progress(name, f); };
}

}  // namespace

Result<StackMergeResult> merge_stack(std::span<const std::string> images,
                                     std::span<const double> exposures,
                                     const StackMergeParams& params,
                                     const StageProgressFn& progress) {
    if (images.size() != exposures.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(exposures.size()) + " exposure values for " +
                              std::to_string(images.size()) + " images");
    }
    if (images.size() < 2) {
        return make_error(ErrorCode::kInvalidArgument,
                          images.empty() ? "" : images[0],
                          images.empty() ? "no images"
                                         : "is the only image: merging needs at least two "
                                           "exposures");
    }
    HDR_RETURN_IF_ERROR(io::check_exposure_values(images, exposures));
    Result<std::vector<CodeImage>> frames = io::read_stack_images(images);
    if (!frames.ok()) {
        return frames.error();
    }

    StackMergeResult out;
    MergeParams mp = params.merge;
    if (params.align) {
        Result<AlignReport> a = align_translation(*frames, exposures);
        if (!a.ok()) {
            return a.error();
        }
        mp.shifts = a->shifts();
        out.alignment = std::move(*a);
    }

    const int bits = (*frames)[0].bits;
    switch (params.response) {
        case ResponseSource::kLinear:
            out.curve = response::ResponseCurve::linear(1 << bits);
            break;
        case ResponseSource::kFile: {
            Result<response::ResponseCurve> r = response::read_response_csv(params.response_file);
            if (!r.ok()) {
                return r.error();
            }
            if (Result<void> fit = check_response(*r, bits); !fit.ok()) {
                return fit.error().with_context(params.response_file);
            }
            out.curve = std::move(*r);
            break;
        }
        case ResponseSource::kRecover: {
            std::vector<CodeImage> crops;
            if (!mp.shifts.empty()) {
                crops = aligned_crops(*frames, mp.shifts);
            }
            auto r = response::recover_response_debevec(crops.empty() ? *frames : crops,
                                                        exposures,
                                                        params.debevec,
                                                        stage(progress, "calibrating"));
            if (!r.ok()) {
                return r.error();
            }
            out.curve = std::move(r->curve);
            out.calibration = std::move(r->report);
            if (params.refine) {
                RefineParams rp = params.refinement;
                rp.merge = mp;
                rp.merge.shifts.clear();
                auto refined = refine_response(crops.empty() ? *frames : crops,
                                               exposures,
                                               out.curve,
                                               rp,
                                               stage(progress, "refining"));
                if (!refined.ok()) {
                    return refined.error();
                }
                out.curve = std::move(refined->curve);
                out.refinement = refined->report;
            }
            break;
        }
    }

    Result<MergeResult> m =
        merge_exposures(*frames, exposures, out.curve, mp, stage(progress, "merging"));
    if (!m.ok()) {
        return m.error();
    }
    out.merged = std::move(*m);
    return out;
}

}  // namespace hdr::merge
