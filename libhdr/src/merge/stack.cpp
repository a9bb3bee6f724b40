// SPDX-License-Identifier: MIT
#include "hdr/merge/stack.h"

#include <string>
#include <utility>
#include <vector>

namespace hdr::merge {
namespace {

ProgressFn stage(const StageProgressFn& progress, std::string_view name) {
    if (!progress) {
        return {};
    }
    return [progress, name](double f) { progress(name, f); };
}

/// kRecover: Debevec & Malik on `frames` (the aligned crops when aligned), then, if asked,
/// the forward refit of refine.h, merging as `mp` does but without shifts.
Result<void> recover_response(std::span<const CodeImage> frames,
                              std::span<const double> exposures,
                              const StackMergeParams& params,
                              const MergeParams& mp,
                              const StageProgressFn& progress,
                              StackMergeResult* out) {
    HDR_ASSIGN_OR_RETURN(response::DebevecResult recovered,
                         response::recover_response_debevec(
                             frames, exposures, params.debevec, stage(progress, "calibrating")));
    out->curve = std::move(recovered.curve);
    out->calibration = std::move(recovered.report);
    if (!params.refine) {
        return {};
    }
    RefineParams rp = params.refinement;
    rp.merge = mp;
    rp.merge.shifts.clear();
    HDR_ASSIGN_OR_RETURN(
        RefineResult refined,
        refine_response(frames, exposures, out->curve, rp, stage(progress, "refining")));
    out->curve = std::move(refined.curve);
    out->refinement = refined.report;
    return {};
}

}  // namespace

Result<StackMergeResult> merge_frames(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const StackMergeParams& params,
                                      const StageProgressFn& progress) {
    if (frames.size() != exposures.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(exposures.size()) + " exposure values for " +
                              std::to_string(frames.size()) + " frames");
    }
    if (frames.size() < 2) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          "merging needs at least two exposures, got " +
                              std::to_string(frames.size()) + " frame(s)");
    }

    StackMergeResult out;
    MergeParams mp = params.merge;
    if (params.align) {
        HDR_ASSIGN_OR_RETURN(AlignResult aligned, align_translation(frames, exposures));
        mp.shifts = std::move(aligned.shifts);
        out.alignment = std::move(aligned.report);
    }

    const int bits = frames[0].bits;
    switch (params.response) {
        case ResponseSource::kLinear:
            out.curve = response::ResponseCurve::linear(1 << bits);
            break;
        case ResponseSource::kGiven:
            if (Result<void> fit = check_response(params.response_curve, bits); !fit.ok()) {
                return Error{ErrorCode::kInvalidData, fit.error().message}.with_context("response");
            }
            out.curve = params.response_curve;
            break;
        case ResponseSource::kRecover: {
            // Recovery sees the aligned crops: every pixel of a crop is the same scene point
            // in every frame.
            std::vector<CodeImage> crops;
            if (!mp.shifts.empty()) {
                crops = aligned_crops(frames, mp.shifts);
            }
            const std::span<const CodeImage> fit =
                crops.empty() ? frames : std::span<const CodeImage>(crops);
            HDR_RETURN_IF_ERROR(recover_response(fit, exposures, params, mp, progress, &out));
            break;
        }
    }

    HDR_ASSIGN_OR_RETURN(
        out.merged, merge_exposures(frames, exposures, out.curve, mp, stage(progress, "merging")));
    return out;
}

}  // namespace hdr::merge
