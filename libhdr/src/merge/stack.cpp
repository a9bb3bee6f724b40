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

Result<void> check_counts(size_t frames, size_t exposures) {
    if (frames != exposures) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(exposures) + " exposure values for " +
                              std::to_string(frames) + " frames");
    }
    if (frames < 2) {
        return make_error(
            ErrorCode::kInvalidData,
            "",
            "merging needs at least two exposures, got " + std::to_string(frames) + " frame(s)");
    }
    return {};
}

/// kGiven checked against the frames' depth, or kLinear.
Result<response::ResponseCurve> fixed_curve(const StackMergeParams& params, int bits) {
    if (params.response == ResponseSource::kLinear) {
        return response::ResponseCurve::linear(1 << bits);
    }
    if (Result<void> fit = check_response(params.response_curve, bits); !fit.ok()) {
        return Error{ErrorCode::kInvalidData, fit.error().message}.with_context("response");
    }
    return params.response_curve;
}

}  // namespace

Result<StackMergeResult> merge_frames(std::span<const CodeView> frames,
                                      std::span<const double> exposures,
                                      const StackMergeParams& params,
                                      const StageProgressFn& progress) {
    HDR_RETURN_IF_ERROR(check_counts(frames.size(), exposures.size()));
    if (params.response == ResponseSource::kRecover || params.align) {
        std::vector<CodeImage> copies;
        copies.reserve(frames.size());
        for (const CodeView& v : frames) {
            CodeImage c;
            c.width = v.width;
            c.height = v.height;
            c.channels = v.channels;
            c.bits = v.bits;
            const size_t n = v.codes8 || v.codes16 ? v.size : 0;
            c.data = v.codes8 ? std::vector<uint16_t>(v.codes8, v.codes8 + n)
                              : std::vector<uint16_t>(v.codes16, v.codes16 + n);
            copies.push_back(std::move(c));
        }
        return merge_frames(std::span<const CodeImage>(copies), exposures, params, progress);
    }
    StackMergeResult out;
    HDR_ASSIGN_OR_RETURN(out.curve, fixed_curve(params, frames[0].bits));
    HDR_ASSIGN_OR_RETURN(
        out.merged,
        merge_exposures(frames, exposures, out.curve, params.merge, stage(progress, "merging")));
    return out;
}

Result<StackMergeResult> merge_frames(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const StackMergeParams& params,
                                      const StageProgressFn& progress) {
    HDR_RETURN_IF_ERROR(check_counts(frames.size(), exposures.size()));

    StackMergeResult out;
    MergeParams mp = params.merge;
    if (params.align) {
        HDR_ASSIGN_OR_RETURN(AlignResult aligned, align_translation(frames, exposures));
        mp.shifts = std::move(aligned.shifts);
        out.alignment = std::move(aligned.report);
    }

    if (params.response == ResponseSource::kRecover) {
        // Recovery sees the aligned crops: every pixel of a crop is the same scene point in
        // every frame.
        std::vector<CodeImage> crops;
        if (!mp.shifts.empty()) {
            crops = aligned_crops(frames, mp.shifts);
        }
        const std::span<const CodeImage> fit =
            crops.empty() ? frames : std::span<const CodeImage>(crops);
        HDR_RETURN_IF_ERROR(recover_response(fit, exposures, params, mp, progress, &out));
    } else {
        HDR_ASSIGN_OR_RETURN(out.curve, fixed_curve(params, frames[0].bits));
    }

    HDR_ASSIGN_OR_RETURN(
        out.merged, merge_exposures(frames, exposures, out.curve, mp, stage(progress, "merging")));
    return out;
}

}  // namespace hdr::merge
