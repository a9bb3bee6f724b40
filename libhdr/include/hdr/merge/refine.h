// SPDX-License-Identifier: MIT
#pragma once

/// Refining a recovered camera response so that the merged radiance map predicts the
/// photographs: a forward (code-domain) refit after Debevec & Malik's inverse fit.
///
/// Use this for: real bracketed stacks after recover_response_debevec, before the final
/// merge (merge_frames, pipeline::merge_stack and `hdr-merge` do it by default). Not for: a
/// response you trust more than the data (loaded from a file, or linear), or hand-held stacks
/// before alignment (pass the aligned crops).
///
/// Where it lives. It refines a response (and returns a response::ResponseCurve), but every
/// round is a merge (merge_exposures) of the frames with the current curve, so it belongs to
/// merge, which uses response; response stays below merge and never includes it. That edge,
/// merge -> response, is the one STYLE.md §1 lists, and tests/layers/check_layers.py fails if
/// response includes merge. merge_frames (stack.h) runs it after recovery.
///
/// Why. Debevec & Malik's eq. (3) fits the inverse direction: ln E + ln Δt as a function of
/// the observed code Z, so the noise of Z sits inside g(Z). Where the codes are noisy (high-ISO
/// JPEGs, shadows) that regression is pulled toward the bulk of the pixels, and the map it
/// yields no longer predicts the frames: on the Nikon D90 night stack (ISO 2500–6400) the
/// re-exposed frames come out too bright over the dark mid-tones. The model's noise is
/// in the code values, Z = f(E Δt) + n, so the least-squares estimate of f given the exposures
/// is the conditional mean of Z given u = ln E + ln Δt: a forward regression.
///
/// The method, per channel, alternating as in Robertson, Borman & Stevenson, "Dynamic range
/// improvement through multiple exposures", ICIP 1999 (who update f⁻¹ from the radiance map
/// and the radiance map from f⁻¹, but average exposures per code, the inverse direction):
///  1. merge the frames with the current curve (merge_exposures, with its confidence map);
///  2. accumulate every frame's code Z at u = ln L + ln Δt_k over all merged pixels, weighted
///     by the pixel's confidence Σ_k w_k (a map built mostly from one dark, noisy code has a
///     noisy u, and regressing on a noisy u would flatten f the way the inverse fit does), in
///     fine bins of u;
///  3. make the binned conditional means non-decreasing in u by isotonic regression
///     (pool-adjacent-violators, Ayer et al., Ann. Math. Stat. 26, 1955) and invert them at
///     each level: the forward estimate ĝ(z);
///  4. smooth the correction δ = ĝ − g with a Whittaker smoother (second differences, weights
///     from the data behind each level; Eilers, "A perfect smoother", Anal. Chem. 75, 2003),
///     over the levels the data reach except the outer 4% at each end, where clipping biases
///     the mean code; δ is held constant beyond them;
///  5. g ← g + δ, made non-decreasing, with g at the anchor level (levels/2) unchanged;
///  6. keep the new curve only if its map predicts the frames better (RefineReport::rms_after
///     below the previous round's), else return the previous one.
///
/// What it changes (tests/merge/pipeline_test.cpp, tests/merge/refine_test.cpp print it; the
/// figures and their commands are in docs/measurements.md #15): the re-exposure error of the
/// four real stacks, and the held-out score, which refinement does not see; on synthetic
/// stacks, whose response is exactly pointwise, the merged radiance stays as accurate (or
/// the recovered curve is kept, step 6), and a curve given a bump in the shadows is pulled
/// back toward the truth.
///
/// Cost: per round one merge and one pass over the frames (2 rounds and a final residual
/// pass by default), on at most RefineParams::max_pixels pixels; multithreaded with oneTBB,
/// deterministic for any thread count.

#include <cstddef>
#include <span>
#include <string>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/merge/merge.h"
#include "hdr/response/response_curve.h"

namespace hdr::merge {

struct RefineParams {
    /// Merge-and-refit rounds at most (>= 1). A round whose refit does not lower the
    /// re-exposure error is undone and ends the refinement (step 6).
    int iterations = 2;
    /// Whittaker smoothness μ (>= 0) on the second differences of the correction, for a
    /// 256-level curve whose level weights average 1 (scaled by (N/256)⁴ for N fit levels,
    /// so the smoothing is the same in code-value terms at any depth). 10 keeps the refined
    /// real-stack curves about as smooth as Debevec & Malik's (tests/merge/refine_test.cpp
    /// bounds |g''|); 0 follows the data exactly.
    double smoothness = 10.0;
    /// Bins of u = ln L + ln Δt per channel over the curve's range (>= 64).
    int exposure_bins = 4096;
    /// Fit on at most about this many pixels (>= 0; 0 = all): larger frames are point-sampled
    /// on a regular grid (every s-th pixel in x and y, which keeps each pixel's noise, unlike
    /// averaging). A million pixels give each of the 4096 bins hundreds of samples; the cost
    /// is linear in the pixels fitted. Point-sampled and full fits agree closely
    /// (tests/merge/refine_test.cpp, PointSampledBigFramesGiveTheSameCurve: docs/measurements.md
    /// #15).
    size_t max_pixels = size_t{1} << 20;
    /// How each round merges (weighting, frame weights, threads). `confidence` is forced on;
    /// `shifts` must be empty (refine on aligned crops).
    MergeParams merge;

    Result<void> validate() const;
};

struct RefineReport {
    /// Rounds whose refit was kept: a refit that does not lower rms_after's measure is undone
    /// and ends the refinement (0: the initial curve is returned unchanged).
    int iterations = 0;
    /// RMS of Z − f(L·Δt) in code values over the frames' samples of merged pixels with codes
    /// in 4–96% of the range (10–245 of 8-bit: not clipped, nor nearly), with the initial curve
    /// and with the returned one (each with its own merge): how well the map predicts the
    /// photographs.
    double rms_before = 0.0;
    double rms_after = 0.0;
    /// Frame samples that entered the fit in the last round (all channels).
    size_t observations = 0;
    /// The point-sampling step s (1: every pixel; see RefineParams::max_pixels).
    int pixel_step = 1;
    double seconds = 0.0;

    std::string to_string() const;
};

struct RefineResult {
    response::ResponseCurve curve;  ///< same level count as the initial curve
    RefineReport report;
};

/// Refines `initial` against `frames` (taken with `exposures`), as described above.
///
/// Preconditions (HDR_CHECK): frames.size() == exposures.size().
/// Errors (kInvalidArgument): whatever merge_exposures rejects (sizes, exposure values, a
/// response that does not fit the frames); invalid params (naming the field). A stack with no
/// sample to fit in some channel (clipped or black everywhere) is not an error: the curve is
/// returned as given, with observations 0 in the report.
/// Thread-safety: reentrant; frames are only read. `progress` gets fractions in [0, 1].
Result<RefineResult> refine_response(std::span<const CodeImage> frames,
                                     std::span<const double> exposures,
                                     const response::ResponseCurve& initial,
                                     const RefineParams& params = {},
                                     const ProgressFn& progress = {});

/// The same for frames held elsewhere (CodeView, read in place, e.g. 8-bit codes stored as
/// bytes): the same curve and report as for CodeImages of the same codes (the point sample, or
/// frames small enough to need none, is copied into CodeImages either way).
Result<RefineResult> refine_response(std::span<const CodeView> frames,
                                     std::span<const double> exposures,
                                     const response::ResponseCurve& initial,
                                     const RefineParams& params = {},
                                     const ProgressFn& progress = {});

}  // namespace hdr::merge
