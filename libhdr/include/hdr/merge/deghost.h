// SPDX-License-Identifier: MIT
#pragma once

/// Ghost-free merging: per-frame, per-pixel weights that keep what moved between the frames
/// from being blended, for MergeParams::frame_weights.
///
/// Use this for: stacks of a scene in which things move (people, leaves, cars, water), after
/// alignment and once the response is known. Not for: camera shake (hdr/merge/align.h), or
/// stacks of a static scene, which it leaves unchanged within noise (measured in
/// tests/merge/deghost_test.cpp) at the cost of one extra pass over the frames.
///
/// Method. A reference frame R (the best exposed by default) defines the scene; every other
/// frame is kept only where it agrees with R through the response, and the merge falls back to
/// R where nothing agrees. This follows Granados, Kim, Tompkin & Theobalt 2013 ("Automatic
/// noise modeling for ghost-free HDR reconstruction", SIGGRAPH Asia, ACM TOG 32(6)) in its two
/// essentials: a noise model of the camera estimated from the stack itself (their section 4),
/// and a consistency test of each frame against the reference under that model (their
/// section 5.1: two exposures are consistent when their irradiance estimates differ by no
/// more than the noise predicts). Where they then label consistent subsets with a Markov
/// random field, we decide per patch, as Gallo, Gelfand, Chen, Tico & Pulli 2009
/// ("Artifact-free high dynamic range imaging", ICCP) do, and turn the decision into a smooth
/// weight that shrinks towards the reference, in the manner of the robust merge of Hasinoff et
/// al. 2016 ("Burst photography for high dynamic range and low-light imaging on mobile
/// cameras", SIGGRAPH Asia, eq. 7), rather than a hard label.
///
/// In symbols, per frame k, pixel p and channel c, with X(z) = exp(g_c(z)) the response's
/// relative exposure and Δt_k the exposure value:
///  - Each code is an interval of radiance (eq. D1): a well-exposed code z is the point
///    E = X(z)/Δt_k; a code at or above the merge's saturation cutoff says only E >= X(z_top)/Δt_k
///    (clipped), and a code at or below the black level z_bot says only E <= X(z_bot)/Δt_k.
///    This is the "predicted code vs observed" test in radiance units: frame k's code is
///    consistent with the reference when some radiance produces both.
///  - Noise (eq. D2): var X = a·X + b + c·X² + q(z)², the Poisson-Gaussian model of
///    Granados et al. 2010/2013 (a: photon noise, b: read noise) plus c, a relative error term
///    that absorbs response error and JPEG processing, and q(z)² = (X(z+½) − X(z−½))²/12, the
///    quantisation of code z. var E = var X / Δt². a, b, c are fitted to the stack (eq. D4).
///  - The normalised gap (eq. D3): d = gap(I_k, I_A) / sqrt(var E_k + var E_A), where gap is the
///    distance between the two intervals (0 when they overlap) and A is the pixel's anchor:
///    the reference, or, where the reference is clipped (or black) in that channel, the
///    nearest frame towards shorter (longer) exposures that was itself accepted there and is
///    well exposed (a chain outwards from R in exposure order, as hdr/merge/align.h walks).
///  - Patch statistic: m_k(p) = the mean of d² over the (2r+1)² patch around p and the
///    channels (a χ²/n statistic; E m = 1 for consistent, well-exposed samples under a right
///    noise model, less where samples are censored).
///  - Weight (eq. D5): w_k = 1 for m <= accept, 0 for m >= reject, smoothstep in between;
///    then eroded by `dilate` pixels (so the rim of a moving object, which a patch only half
///    covers, is rejected too) and blurred with a Gaussian of `smooth_sigma` (no seams). An
///    anchor moves on to frame k only where w_k >= 0.5, so a frame is never judged against a
///    rejected one. The reference's weight is 1.
///
/// Calibration: per frame, the upper quartile of d² over the samples both it and its anchors
/// expose well is compared with that of χ²₁ (1.32); if larger, the frame's d² are divided by
/// the ratio (DeghostReport::noise_factor). The fitted model is a property of the sensor, but
/// real stacks also disagree systematically between exposures (a response that fits some
/// frames worse, film scans, per-frame JPEG processing), which would otherwise reject static
/// pixels wholesale in the frames furthest from the reference.
///
/// Noise fit (eq. D4): on up to `noise_samples` pixels where both frame k and the reference are
/// well exposed, the gaps E_k − E_R are binned by the reference's level; a robust variance per
/// bin and frame, (1.4826 · median |gap|)² (moving pixels are outliers; the residual is not
/// centred, so response bias counts as noise), is fitted with a·u + b·v + c·s (u, v, s the
/// exposure-weighted X, 1, X² terms of both frames) by non-negative least squares.
///
/// Cost: per non-reference frame, one pass computing d², a box filter, an erosion and a
/// Gaussian blur (merge/filters_impl.h), a few times a merge pass; memory: one float map per frame
/// (the result) and one byte per sample (the anchors).

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/merge/merge.h"
#include "hdr/response/response_curve.h"

namespace hdr::merge {

/// The camera noise model of eq. D2, in units of the response's relative exposure X = exp(g):
/// var X = photon·X + read + relative·X² (plus quantisation, which is computed, not fitted).
struct NoiseModel {
    double photon = 0;    ///< a
    double read = 0;      ///< b
    double relative = 0;  ///< c

    std::string to_string() const;
};

struct DeghostParams {
    /// The reference frame (input index), or -1 for the best exposed: the frame with the
    /// largest sum of merge weights w(Z) over its samples (most well-exposed pixels).
    int reference = -1;
    /// Patch half-width r (patches of (2r+1)² pixels). 0..16.
    int patch_radius = 2;
    /// Patch statistic m (mean d², see the file comment) at or below which a frame is fully
    /// kept, and at or above which it is dropped. 0 < accept < reject.
    double accept = 6.0;
    double reject = 16.0;
    /// Rejected regions grow by this many pixels (erosion of the weights). 0..64.
    int dilate = 2;
    /// Standard deviation of the Gaussian that smooths the weight maps, pixels (0: none). 0..32.
    double smooth_sigma = 1.5;
    /// The noise model to test with; nullopt: fitted to the stack (eq. D4).
    std::optional<NoiseModel> noise;
    /// Multiplies the fitted (or given) noise variance. > 0.
    double noise_scale = 1.0;
    /// Pixels sampled for the noise fit (spread evenly over the frame). >= 1000.
    int noise_samples = 200000;
    /// Worker threads; 0 uses oneTBB's default (all cores). Must be >= 0.
    int threads = 0;

    Result<void> validate() const;
};

/// What deghosting found.
struct DeghostReport {
    int reference = 0;  ///< the reference frame's input index
    NoiseModel noise;   ///< the model tested with (after noise_scale)
    /// Per input frame: the fraction of the pixels it covers where its weight is below 0.5
    /// (0 for the reference).
    std::vector<double> rejected_fraction;
    /// Per input frame: the factor its test variance was scaled by (>= 1; see "Calibration").
    std::vector<double> noise_factor;
    /// Why the noise model is a default rather than fitted (too little data), else empty.
    std::string note;

    std::string to_string() const;
};

struct DeghostResult {
    /// Per input frame, a 1-channel map of the frames' size, in [0, 1], for
    /// MergeParams::frame_weights (already multiplied by the merge's own frame_weights when
    /// there were any). The reference's is 1 wherever the merge's own weights are.
    std::vector<Image> weights;
    DeghostReport report;
};

/// Computes the ghost weights of `frames` (taken with `exposures`, any order) under
/// `response`, for a merge with `merge` (its weighting, saturation_cutoff, shifts and
/// frame_weights are honoured: shifted-out or zero-weight samples are "not seen", and the
/// returned maps include the given ones). Feed the result to merge.frame_weights.
/// Errors: whatever merge_exposures rejects for these inputs (same codes and messages), and
/// kInvalidArgument for invalid params or a reference index out of range.
/// Deterministic; multithreaded over rows.
Result<DeghostResult> deghost_weights(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const response::ResponseCurve& response,
                                      const MergeParams& merge = {},
                                      const DeghostParams& params = {});

/// Where things moved, found without a response, for recovering one from a moving scene
/// (moving objects otherwise corrupt it: on the synthetic moving stacks of the tests the
/// recovered curve is 0.2 ln units off, against 0.01 on the same stack without them). In the
/// manner of Pece & Kautz 2010 ("Bitmap movement detection: HDR for dynamic scenes", CVMP),
/// who compare median threshold bitmaps across exposures: a monotone response keeps the order
/// of a static scene's pixels, so each frame's mid-rank image (align.h) agrees with the
/// reference's wherever neither is clipped or black; the mask is 1 where the patch mean of
/// the rank difference (the gap between the two pixels' rank intervals, clipped and black
/// pixels having open ones) exceeds both `threshold` and 4 times its median over the frame,
/// for some frame k, grown by `dilate` pixels.
/// Reference as DeghostParams::reference (-1: best exposed); merge.shifts are honoured.
/// Returns a 1-channel mask of the frames' size. Errors: as deghost_weights (without a
/// response), kInvalidArgument for threshold outside (0, 1) or dilate outside 0..64.
Result<Image> rank_motion_mask(std::span<const CodeImage> frames,
                               std::span<const double> exposures,
                               const MergeParams& merge = {},
                               int reference = -1,
                               double threshold = 0.08,
                               int dilate = 4);

/// An image to look at (`hdr-merge --ghost-mask`): 1 channel, the frames' size, the fraction
/// of the non-reference frames rejected at each pixel, Σ_{k≠R} (1 − w_k) / (N − 1): 0 where
/// every frame agrees with the reference, 1 where the merge used the reference alone.
/// Precondition (HDR_CHECK): at least two weight maps of one size.
Image ghost_mask(const DeghostResult& result);

}  // namespace hdr::merge
