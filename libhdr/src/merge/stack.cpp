// SPDX-License-Identifier: MIT
#include "hdr/merge/stack.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "merge/merge_impl.h"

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
template <typename Frame>
Result<void> recover_response(std::span<const Frame> frames,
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
    rp.merge.frame_weights.clear();
    HDR_ASSIGN_OR_RETURN(
        RefineResult refined,
        refine_response(frames, exposures, out->curve, rp, stage(progress, "refining")));
    out->curve = std::move(refined.curve);
    out->refinement = refined.report;
    return {};
}

/// The frames and exposure values that go on to the response and the merge, after alignment.
struct AlignedStack {
    std::vector<CodeImage> storage;  ///< warped or kept copies, when the input does not do
    std::vector<double> exposures;
    std::vector<int> kept;
    std::span<const CodeImage> frames;
    /// For warped frames: the region every one covers (x0, y0, w, h), for response recovery.
    std::optional<std::array<int, 4>> common;
};

/// Whether a measured translation says the stack is misaligned (see detect_misalignment): a
/// frame the bitmaps cannot place, or a pair shifted by at least `px` whose shift removes at
/// least a fifth of the pair's differing bits. Moving objects bias the bitmaps' shift by a pixel
/// or two without explaining the differences (the synthetic moving stacks of
/// tests/merge/deghost_test.cpp); a real shift explains most of them.
bool misaligned(const AlignReport& r, int px) {
    for (size_t k = 0; k < r.frames.size(); ++k) {
        const FrameAlignment& f = r.frames[k];
        if (f.dropped) {
            return true;
        }
        if (!f.trusted || static_cast<int>(k) == r.reference) {
            continue;
        }
        const Shift base = r.frames[static_cast<size_t>(f.aligned_to)].shift;
        const int pair = std::max(std::abs(f.shift.dx - base.dx), std::abs(f.shift.dy - base.dy));
        if (pair >= px && f.bit_error <= 0.8 * f.bit_error_unshifted) {
            return true;
        }
    }
    return false;
}

/// The misalignment check's coarse level (issue #17: at full resolution the check was a large
/// share of a whole merge, docs/measurements.md "#17 (session 5) whole merge"): the factor f by
/// which the frames are reduced before they are measured, 1 for none. f is the largest power of two
/// not above `misalignment_px` (at most 4), so that a shift the full-resolution rule could flag, at
/// least misalignment_px pixels, is at least one whole pixel of the coarse level; and the coarse
/// level must keep at least 256 pixels on its shorter side, or its bitmaps are too few to score a
/// shift (smaller stacks are measured at full resolution as before).
int coarse_factor(int misalignment_px, int width, int height) {
    int f = 1;
    while (f < 4 && 2 * f <= misalignment_px && std::min(width, height) / (2 * f) >= 256) {
        f *= 2;
    }
    return f;
}

/// Ward's grey (align.h: (54 R + 183 G + 19 B) / 256 on 8-bit codes) of `f` averaged over
/// blocks of `factor`×`factor` pixels, rounded: one 8-bit grey channel, a sixteenth to a
/// fourth of the frame's pixels, read in one pass (the frame's rows past the last whole block
/// are left out).
template <int kChannels, typename T>
void add_block_greys(const T* row, int blocks, int factor, int shift, unsigned* sums) {
    for (int cx = 0; cx < blocks; ++cx) {
        const T* p = row + static_cast<size_t>(cx) * factor * kChannels;
        unsigned sum = 0;
        for (int dx = 0; dx < factor; ++dx, p += kChannels) {
            if constexpr (kChannels == 3) {
                sum +=
                    (54u * (p[0] >> shift) + 183u * (p[1] >> shift) + 19u * (p[2] >> shift)) >> 8;
            } else {
                sum += static_cast<unsigned>(p[0] >> shift);
            }
        }
        sums[cx] += sum;
    }
}

template <typename T>
CodeImage coarse_grey(const CodeView& f, const T* codes, int factor) {
    CodeImage g;
    g.width = f.width / factor;
    g.height = f.height / factor;
    g.channels = 1;
    g.bits = 8;
    g.data.resize(g.pixel_count());
    const int shift = f.bits - 8;
    const unsigned area = static_cast<unsigned>(factor * factor);
    // Coarse rows on oneTBB's threads (each is its own: the same level for any thread count),
    // so that five frames do not leave one of two cores idle for the fifth.
    tbb::parallel_for(0, g.height, [&](int cy) {
        std::vector<unsigned> sums(static_cast<size_t>(g.width), 0u);
        for (int y = cy * factor; y < (cy + 1) * factor; ++y) {
            const T* row = codes + static_cast<size_t>(y) * f.width * f.channels;
            if (f.channels == 3) {
                add_block_greys<3>(row, g.width, factor, shift, sums.data());
            } else {
                add_block_greys<1>(row, g.width, factor, shift, sums.data());
            }
        }
        uint16_t* out = g.data.data() + static_cast<size_t>(cy) * g.width;
        for (int x = 0; x < g.width; ++x) {
            out[x] = static_cast<uint16_t>((sums[static_cast<size_t>(x)] + area / 2) / area);
        }
    });
    return g;
}

CodeImage coarse_grey(const CodeView& f, int factor) {
    return f.codes8 ? coarse_grey(f, f.codes8, factor) : coarse_grey(f, f.codes16, factor);
}

/// The coarse level's verdict: true when every pair was measured and trusted and lines up at no
/// shift, so the stack is not misaligned and the full-resolution check is not needed. Anything
/// else (a shift of one coarse pixel or more, a frame too dark, clipped or featureless to
/// measure, a shift at the search limit) sends the stack to the full-resolution check, which
/// decides exactly as before. Why a shift the full-resolution rule flags cannot pass: it is at
/// least misalignment_px >= f pixels, so at least one pixel of the coarse level, where the block
/// average of a shifted frame is the block average shifted (exactly for multiples of f, within
/// half a coarse pixel otherwise); the bitmap search lands within half a pixel of the true shift
/// wherever the full-resolution search can measure one, so a 7-px shift (3.5 coarse pixels at
/// f = 2) would have to be missed by 3.5 pixels to read (0, 0).
bool coarse_level_aligned(const AlignReport& r) {
    for (size_t k = 0; k < r.frames.size(); ++k) {
        const FrameAlignment& f = r.frames[k];
        if (static_cast<int>(k) == r.reference) {
            continue;
        }
        if (f.dropped || !f.trusted) {
            return false;
        }
        const Shift base = r.frames[static_cast<size_t>(f.aligned_to)].shift;
        if (f.shift.dx != base.dx || f.shift.dy != base.dy) {
            return false;
        }
    }
    return true;
}

/// The misalignment check on the coarse level (coarse_factor, coarse_grey,
/// coarse_level_aligned): true when it settles that `frames` are aligned.
Result<bool> aligned_at_coarse_level(std::span<const CodeView> frames,
                                     std::span<const double> exposures,
                                     const StackMergeParams& params) {
    const int factor = coarse_factor(params.misalignment_px, frames[0].width, frames[0].height);
    if (factor == 1 || params.alignment.reference >= static_cast<int>(frames.size())) {
        return false;  // (a bad reference is the full check's error to report)
    }
    for (const CodeView& f : frames) {
        if (f.width != frames[0].width || f.height != frames[0].height ||
            f.channels != frames[0].channels || (f.channels != 1 && f.channels != 3) ||
            f.bits < 8 || f.bits > 16 || (f.codes8 == nullptr && f.codes16 == nullptr) ||
            (f.codes8 != nullptr && f.bits != 8) || f.size != f.pixel_count() * f.channels) {
            return false;  // the full check names the frame
        }
    }
    std::vector<CodeImage> grey(frames.size());
    tbb::parallel_for(
        size_t{0}, frames.size(), [&](size_t k) { grey[k] = coarse_grey(frames[k], factor); });
    AlignParams ap = params.alignment;
    ap.model = AlignModel::kTranslation;
    // The same search range in full-resolution pixels: ±(2^max_bits − 1).
    for (int f = factor; f > 1 && ap.max_bits > 1; f /= 2) {
        --ap.max_bits;
    }
    HDR_ASSIGN_OR_RETURN(const AlignResult coarse, align_translation(grey, exposures, ap));
    return coarse_level_aligned(coarse.report);
}

/// Alignment (asked or detected) of `frames`: fills `mp` (shifts, coverage weights), `out`
/// (report, aligned, kept) and returns the frames to merge.
Result<AlignedStack> align_stack(std::span<const CodeImage> frames,
                                 std::span<const double> exposures,
                                 const StackMergeParams& params,
                                 MergeParams& mp,
                                 StackMergeResult& out) {
    AlignedStack st;
    st.frames = frames;
    st.exposures.assign(exposures.begin(), exposures.end());
    st.kept.resize(frames.size());
    std::iota(st.kept.begin(), st.kept.end(), 0);
    if (!params.align && !params.detect_misalignment) {
        return st;
    }
    AlignParams ap = params.alignment;
    if (!params.align) {
        ap.model = AlignModel::kTranslation;
        std::vector<CodeView> views;
        for (const CodeImage& f : frames) {
            views.push_back(CodeView::of(f));
        }
        HDR_ASSIGN_OR_RETURN(const bool settled, aligned_at_coarse_level(views, exposures, params));
        if (settled) {
            return st;  // measured_shift_px stays 0: no shift at the coarse level
        }
    }
    HDR_ASSIGN_OR_RETURN(AlignResult aligned, align_frames(frames, exposures, ap));
    if (!params.align) {
        for (const FrameAlignment& f : aligned.report.frames) {
            if (f.trusted) {
                out.measured_shift_px =
                    std::max({out.measured_shift_px, std::abs(f.shift.dx), std::abs(f.shift.dy)});
            }
        }
        if (!misaligned(aligned.report, params.misalignment_px)) {
            return st;
        }
        out.misalignment_detected = true;
    }
    out.alignment = aligned.report;
    const AlignReport& rep = aligned.report;
    if (rep.model != AlignModel::kTranslation) {
        HDR_ASSIGN_OR_RETURN(WarpedFrames w, warp_frames(frames, rep));
        st.storage = std::move(w.frames);
        mp.frame_weights = std::move(w.coverage);
        st.kept = std::move(w.kept);
        st.common = common_coverage(mp.frame_weights, frames[0].width, frames[0].height);
    } else {
        st.kept.clear();
        for (size_t k = 0; k < frames.size(); ++k) {
            if (!rep.frames[k].dropped) {
                st.kept.push_back(static_cast<int>(k));
                mp.shifts.push_back(aligned.shifts[k]);
            }
        }
        if (st.kept.size() != frames.size()) {
            for (int k : st.kept) {
                st.storage.push_back(frames[static_cast<size_t>(k)]);
            }
        }
    }
    if (!st.storage.empty()) {
        st.frames = st.storage;
        st.exposures.clear();
        for (int k : st.kept) {
            st.exposures.push_back(exposures[static_cast<size_t>(k)]);
        }
    }
    if (st.kept.size() < 2) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          "the alignment dropped all frames but " + std::to_string(st.kept.size()) +
                              " (merging needs two): " + rep.to_string());
    }
    return st;
}

/// The frames cut to `rect` (x0, y0, w, h).
std::vector<CodeImage> crops_of(std::span<const CodeImage> frames, const std::array<int, 4>& rect) {
    const std::vector<Shift> none(frames.size());
    std::vector<CodeImage> out;
    for (const CodeImage& f : frames) {
        CodeImage c;
        c.width = rect[2];
        c.height = rect[3];
        c.channels = f.channels;
        c.bits = f.bits;
        for (int y = rect[1]; y < rect[1] + rect[3]; ++y) {
            const uint16_t* row =
                f.data.data() + (static_cast<size_t>(y) * f.width + rect[0]) * f.channels;
            c.data.insert(c.data.end(), row, row + static_cast<size_t>(rect[2]) * f.channels);
        }
        out.push_back(std::move(c));
    }
    return out;
}

/// The frames response recovery sees: the aligned crops (every pixel of a crop is the same
/// scene point in every frame) of `frames` (st.frames or a copy of them), or `frames` itself
/// when nothing was aligned (no copy: on 5 x 12 MP frames a copy was 365 MB and about a
/// second of the whole merge, issue #17).
struct FitFrames {
    std::vector<CodeImage> crops;      ///< empty: nothing to crop
    std::span<const CodeImage> input;  ///< the frames given

    std::span<const CodeImage> frames() const {
        return crops.empty() ? input : std::span<const CodeImage>(crops);
    }
};

FitFrames fit_frames(const AlignedStack& st,
                     const MergeParams& mp,
                     std::span<const CodeImage> frames) {
    FitFrames f;
    f.input = frames;
    if (!mp.shifts.empty()) {
        f.crops = aligned_crops(frames, mp.shifts);
    } else if (st.common) {
        f.crops = crops_of(frames, *st.common);
    }
    return f;
}

/// A copy of the frames with every scene point where `mask` (output coordinates) is set put to
/// code 0 in every frame, which response recovery ignores (sample selection drops pixels
/// clipped in every frame, and refinement pixels of zero confidence).
std::vector<CodeImage> without(const AlignedStack& st, const MergeParams& mp, const Image& mask) {
    std::vector<CodeImage> out(st.frames.begin(), st.frames.end());
    const int w = out[0].width;
    const int h = out[0].height;
    const int nc = out[0].channels;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            if (mask.at(x, y) <= 0.0f) {
                continue;
            }
            for (size_t k = 0; k < out.size(); ++k) {
                const Shift s = mp.shifts.empty() ? Shift{} : mp.shifts[k];
                const int sx = x - s.dx;
                const int sy = y - s.dy;
                if (sx >= 0 && sy >= 0 && sx < w && sy < h) {
                    std::fill_n(
                        out[k].data.begin() + (static_cast<std::ptrdiff_t>(sy) * w + sx) * nc,
                        nc,
                        uint16_t{0});
                }
            }
        }
    }
    return out;
}

/// The deghosting reference as an index into the kept frames (-1: best exposed), or -2 when
/// the alignment dropped it.
int reference_index(const AlignedStack& st, const StackMergeParams& params) {
    if (params.deghosting.reference < 0) {
        return -1;
    }
    const auto it = std::find(st.kept.begin(), st.kept.end(), params.deghosting.reference);
    return it == st.kept.end() ? -2 : static_cast<int>(it - st.kept.begin());
}

/// Deghosting of the kept frames: the weights go to mp.frame_weights (replacing the coverage,
/// which they include), the result to `out` with input indices.
Result<void> deghost_stack(const AlignedStack& st,
                           size_t inputs,
                           const StackMergeParams& params,
                           MergeParams& mp,
                           StackMergeResult& out) {
    DeghostParams dp = params.deghosting;
    dp.reference = reference_index(st, params);
    HDR_ASSIGN_OR_RETURN(DeghostResult dg,
                         deghost_weights(st.frames, st.exposures, out.curve, mp, dp));
    mp.frame_weights = dg.weights;
    // Back to input indices.
    dg.report.reference = st.kept[static_cast<size_t>(dg.report.reference)];
    std::vector<double> rejected(inputs, 1.0);
    for (size_t i = 0; i < st.kept.size(); ++i) {
        rejected[static_cast<size_t>(st.kept[i])] = dg.report.rejected_fraction[i];
    }
    dg.report.rejected_fraction = std::move(rejected);
    out.deghost = std::move(dg);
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

/// Whether every view holds codes (non-empty, 1 or 3 channels) of frame 0's shape: a map of
/// that shape can be made ahead. Anything else is left to the checks of the steps, which name it.
bool frames_alike(std::span<const CodeView> frames) {
    const CodeView& f0 = frames[0];
    return std::all_of(frames.begin(), frames.end(), [&](const CodeView& f) {
        return f.width > 0 && f.height > 0 && (f.channels == 1 || f.channels == 3) &&
               f.width == f0.width && f.height == f0.height && f.channels == f0.channels &&
               (f.codes8 != nullptr || f.codes16 != nullptr) &&
               f.size == f.pixel_count() * static_cast<size_t>(f.channels);
    });
}

}  // namespace

Result<StackMergeResult> merge_frames(std::span<const CodeView> frames,
                                      std::span<const double> exposures,
                                      const StackMergeParams& params,
                                      const StageProgressFn& progress) {
    HDR_RETURN_IF_ERROR(check_counts(frames.size(), exposures.size()));
    if (params.response == ResponseSource::kRecover && !params.align && !params.deghost) {
        // In place when the coarse level settles the misalignment check (or none is asked):
        // then the CodeImage form below would merge the frames as given, without shifts or
        // weights, and so does this.
        bool in_place = !params.detect_misalignment;
        if (!in_place) {
            HDR_ASSIGN_OR_RETURN(in_place, aligned_at_coarse_level(frames, exposures, params));
        }
        if (in_place) {
            StackMergeResult out;
            out.kept.resize(frames.size());
            std::iota(out.kept.begin(), out.kept.end(), 0);
            // The radiance map is made while the response is fitted: the kernel's zeroing of
            // its fresh pages (147 MB for 12 MP, a tenth of a whole merge's CPU) then fills
            // the cores the fit leaves idle (three channel solves on two cores, the serial
            // sample selection) instead of following it (issue #17, docs/measurements.md
            // "#17 (session 6) whole merge"). With one thread asked for, in turn as before.
            Image map;
            tbb::task_group ahead;
            if (params.merge.threads != 1 && frames_alike(frames)) {
                ahead.run(
                    [&map, &f0 = frames[0]] { map = Image(f0.width, f0.height, f0.channels); });
            }
            Result<void> fitted =
                recover_response(frames, exposures, params, params.merge, progress, &out);
            ahead.wait();
            HDR_RETURN_IF_ERROR(fitted);
            HDR_ASSIGN_OR_RETURN(out.merged,
                                 detail::merge_exposures_into(frames,
                                                              exposures,
                                                              out.curve,
                                                              params.merge,
                                                              stage(progress, "merging"),
                                                              std::move(map)));
            return out;
        }
    }
    if (params.response == ResponseSource::kRecover || params.align || params.detect_misalignment ||
        params.deghost) {
        std::vector<CodeImage> copies;
        copies.reserve(frames.size());
        for (const CodeView& v : frames) {
            copies.push_back(v.copy());
        }
        return merge_frames(std::span<const CodeImage>(copies), exposures, params, progress);
    }
    StackMergeResult out;
    out.kept.resize(frames.size());
    std::iota(out.kept.begin(), out.kept.end(), 0);  // nothing aligned, nothing dropped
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
    HDR_ASSIGN_OR_RETURN(const AlignedStack st, align_stack(frames, exposures, params, mp, out));
    out.kept = st.kept;
    if (params.deghost && reference_index(st, params) == -2) {
        return make_error(ErrorCode::kInvalidData,
                          "deghost",
                          "reference frame " + std::to_string(params.deghosting.reference) +
                              " was dropped by the alignment or does not exist");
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
        case ResponseSource::kRecover:
            if (params.deghost) {
                // Moving objects corrupt the recovered response (the sample selection fills its
                // rare brightness bins with them): recover it without the pixels that the
                // response-free rank test finds moving.
                HDR_ASSIGN_OR_RETURN(
                    const Image moving,
                    rank_motion_mask(st.frames, st.exposures, mp, reference_index(st, params)));
                const std::vector<CodeImage> still = without(st, mp, moving);
                const FitFrames fit = fit_frames(st, mp, still);
                HDR_RETURN_IF_ERROR(
                    recover_response(fit.frames(), st.exposures, params, mp, progress, &out));
            } else {
                const FitFrames fit = fit_frames(st, mp, st.frames);
                HDR_RETURN_IF_ERROR(
                    recover_response(fit.frames(), st.exposures, params, mp, progress, &out));
            }
            break;
    }
    if (params.deghost) {
        HDR_RETURN_IF_ERROR(deghost_stack(st, frames.size(), params, mp, out));
    }

    HDR_ASSIGN_OR_RETURN(
        out.merged,
        merge_exposures(st.frames, st.exposures, out.curve, mp, stage(progress, "merging")));
    return out;
}

}  // namespace hdr::merge
