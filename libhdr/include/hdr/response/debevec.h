// SPDX-License-Identifier: MIT
#pragma once

/// Camera response recovery after Debevec & Malik, "Recovering High Dynamic Range Radiance
/// Maps from Photographs", SIGGRAPH 1997 (referred to below as D&M).
///
/// Use this for: recovering g(z) = ln f⁻¹(z) per colour channel from a registered bracketed
/// stack of 8- or 16-bit frames with known relative exposures, before merging them into a
/// radiance map. Not for: unregistered stacks (align first), raw sensor data (take the response
/// as linear), or stacks with fewer than two distinct exposures.
///
/// The model (D&M eq. 2): Z_ij = f(E_i Δt_j), so g(Z_ij) = ln E_i + ln Δt_j. We minimise
/// (D&M eq. 3, with the weighting of eq. 5)
///
///     O = Σ_i Σ_j [w(Z_ij) (g(Z_ij) − ln E_i − ln Δt_j)]²  +  λ Σ_z [w(z) g''(z)]²,
///     g''(z) = g(z−1) − 2 g(z) + g(z+1),   subject to g(z_mid) = 0,
///
/// over the unknowns g(0..L−1) and ln E_i for each sample pixel i, with Ceres in double
/// precision. Unlike a dense SVD of the whole system (the paper's Matlab code, OpenCV's
/// CalibrateDebevec), the ln E_i are eliminated with a Schur complement (each touches only its
/// own P equations), so the cost grows linearly in the number of samples and thousands of
/// samples are cheap. The anchor g(z_mid) = 0 is exact (the parameter is held constant)
/// rather than a weighted extra equation. Note λ multiplies w(z) g''(z) *inside* the square,
/// as in D&M's gsolve.m and OpenCV, so the effective smoothness weight is λ² w(z)².
///
/// Options beyond the paper: a robust loss on the data terms (for pixels that moved, or
/// flare), a monotonicity constraint (g non-decreasing; a stiff penalty in the solve, then
/// exact), a choice of weighting, and 16-bit input on a reduced set of levels.
///
/// Thread-safety: the function is reentrant; it may use `threads` threads internally.

#include <span>
#include <string>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/progress.h"
#include "hdr/response/response_curve.h"
#include "hdr/response/sample_selection.h"
#include "hdr/response/weighting.h"

namespace hdr::response {

/// Robust loss applied to each data term's unweighted residual e = g(Z) − ln E − ln Δt.
/// The cost of a term becomes w(Z)² ρ(e²) instead of w(Z)² e² (Ceres' HuberLoss/CauchyLoss,
/// with `loss_scale` in ln-exposure units: e.g. 0.1 ≈ 10 % deviation is where it kicks in).
enum class RobustLoss { kNone, kHuber, kCauchy };

/// "none", "huber", "cauchy"; an unknown name is an error listing them.
Result<RobustLoss> parse_robust_loss(const std::string& name);
const char* to_string(RobustLoss loss);

/// How to treat 16-bit input.
enum class SixteenBitMode {
    /// Recover g on `levels_16bit` bins of 65536 / levels_16bit consecutive codes each, then
    /// interpolate linearly (in z) between bin centres to all 65536 codes. A full 65536-level
    /// solve would have far fewer observations than unknowns per code (g would be set by the
    /// smoothness prior alone) and be slow; 1024 bins of 64 codes resolve any real response
    /// curve far more finely than it varies.
    kBinned,
    /// Return the linear response ResponseCurve::linear(65536) without solving: right for
    /// linear data (raw converters, scientific cameras), whose 16-bit files have no curve to
    /// recover and whose dark codes would only add noise to the fit.
    kLinear,
};

struct DebevecParams {
    /// w(z) of D&M eq. (4) by default (the hat).
    Weighting weighting = Weighting::kHat;
    /// Smoothness λ (>= 0, finite), as in D&M eq. (3) (OpenCV's default is 10 with 70
    /// samples). With the hat, whose peak is (L−1)/2, λ is relative to data weights of up to
    /// 127.5. The default 30 with 1000 samples is a weaker prior relative to the data than
    /// OpenCV's (λ²/samples is smaller); it was chosen on synthetic stacks
    /// (tests/response/debevec_sweep_test.cpp) as the best of 10, 30, 100 over 1- and 2-stop
    /// and irregular brackets, and then checked on scenes and seeds that did not choose it.
    /// Note: with uniformly spaced exposures the data cannot tell g from g + p(g) for any p
    /// periodic in ln exposure with period ln(ratio) (Grossberg & Nayar, "Determining the
    /// camera response from images: what is knowable?", PAMI 2003), so only λ fixes that
    /// component (and, for the part that differs between channels, `cross_channel` below),
    /// and noise excites it: wide uniform spacings are least accurate, and
    /// irregular spacings avoid it. The sweep, the validation and the accuracy of each bracket
    /// are in docs/measurements.md #15 with their commands.
    double lambda = 30.0;
    /// Sample pixels (see sample_selection.h). The default count, 1000, came from the same
    /// sweep (docs/measurements.md #15): more samples cost time linearly and, on noisy
    /// uniformly spaced brackets, let noise drive the ambiguity above.
    SampleSelectionParams samples;
    /// Cross-channel shape prior μ (>= 0, finite; 0 = off, the default). With μ > 0 and
    /// three channels, the channels are solved jointly and eq. (3) gains (eq. X1)
    ///
    ///     μ² Σ_{a<b} Σ_z [w(z) (g_a''(z) − g_b''(z))]²,
    ///
    /// i.e. the channels' curves are assumed to share their shape up to a difference that is
    /// linear in z (in the convention of λ: μ multiplies w(z) inside the square). The
    /// periodic component of the ambiguity above is excited partly by each channel's own
    /// noise, a part that differs between channels, while a camera's tone curves differ
    /// slowly; the prior damps the first and barely touches the second (the part common to
    /// the channels it cannot see). This is not from a paper; it follows
    /// the structure of D&M eq. (3)'s smoothness term. No effect on one-channel input. Its
    /// measured effect: docs/measurements.md #17 ("response at 3 stops").
    double cross_channel = 0.0;
    RobustLoss loss = RobustLoss::kNone;
    /// ρ's scale in ln-exposure units (> 0, finite); ignored for kNone.
    double loss_scale = 0.1;
    /// Constrain g to be non-decreasing, by an active set of ties between neighbouring levels
    /// (see debevec.cpp). On by default: a camera response is monotone, and the free fit can
    /// dip where data are few (the ends) or inconsistent; it costs nothing when the free fit
    /// is already monotone.
    bool monotonic = true;
    /// 16-bit input handling, and the number of bins for kBinned (a power of two in
    /// [16, 65536]).
    SixteenBitMode sixteen_bit = SixteenBitMode::kBinned;
    int levels_16bit = 1024;
    /// Ceres limits: trust-region iterations (>= 1) and threads (>= 1, the channels are
    /// solved in parallel; 0 = all cores).
    int max_iterations = 50;
    int threads = 0;

    Result<void> validate() const;
};

/// What the solver did (Ceres' Summary, per channel folded together).
struct ResponseReport {
    /// True when Ceres reported CONVERGENCE for every channel. A false value is a result,
    /// not an error: the curve is still the best one found (and finite).
    bool converged = false;
    int iterations = 0;         ///< largest over channels
    double initial_cost = 0.0;  ///< sum over channels of ½ Σ residual², at the initial guess
    double final_cost = 0.0;    ///< the same at the solution
    std::string message;        ///< Ceres' message per channel, "R: ...; G: ...; B: ..."
    size_t samples_used = 0;    ///< sample pixels in the problem
    size_t equations = 0;       ///< data terms with non-zero weight, all channels
    int levels_solved = 0;      ///< unknown g levels per channel (256, or the 16-bit bins)
    /// RMS over data terms of the unweighted residual g(Z) − ln E − ln Δt, per channel (ln
    /// units): the inconsistency of the stack with the fitted model.
    double rms_residual[3] = {0.0, 0.0, 0.0};
    /// Largest decrease g(z) − g(z+1) before the final clean-up when `monotonic` (ln units;
    /// ~1e-6 when the constraint held in the solve), and the active-set rounds (largest over
    /// channels; 0 when the free fit was already monotone).
    double max_monotonic_violation = 0.0;
    int monotonic_rounds = 0;
    SampleSelectionReport selection;
    double seconds = 0.0;  ///< wall time of the whole call
    std::string to_string() const;
};

struct DebevecResult {
    ResponseCurve curve;  ///< levels = 2^bits of the input (256 or 65536)
    ResponseReport report;
};

/// Recovers g per channel from `frames` (all the same size, channel count 1 or 3, and bit
/// depth; one-channel input gives the same curve in R, G and B) taken with relative exposures
/// `exposure_values` (Δt_j, or t·ISO/N² from io::exposure_value(); only ratios matter, > 0
/// and finite).
///
/// The free additive constant of g is fixed by g(z_mid) = 0, z_mid = L/2 (128 for 8-bit).
///
/// Errors, with a message naming the frame: kInvalidData for the data (fewer than 2 frames,
/// non-finite or non-positive exposure values, all exposure values equal, frames of
/// different size/channels/bits, data of the wrong length or with codes beyond 2^bits − 1, a
/// frame that is entirely black (code 0) or entirely clipped (2^bits − 1), too few usable
/// sample pixels); kInvalidArgument for a different number of exposure values than frames
/// and for invalid params (e.g. non-finite λ).
/// kNotConverged if the solver produced a non-finite curve; kInternal if Ceres failed.
/// The curve is never NaN. `progress` (optional) is called with the fraction done.
Result<DebevecResult> recover_response_debevec(std::span<const CodeImage> frames,
                                               std::span<const double> exposure_values,
                                               const DebevecParams& params = {},
                                               const ProgressFn& progress = {});

/// The same for frames held elsewhere (core/code_image.h's CodeView, read in place, e.g. 8-bit
/// codes stored as bytes): the same curve, report and errors as for CodeImages of the same codes.
Result<DebevecResult> recover_response_debevec(std::span<const CodeView> frames,
                                               std::span<const double> exposure_values,
                                               const DebevecParams& params = {},
                                               const ProgressFn& progress = {});

}  // namespace hdr::response
