// SPDX-License-Identifier: MIT
#pragma once

/// Merging frames whose values are already linear in exposure (camera raw data, black level
/// subtracted, e.g. from io::read_raw): no response to recover, one radiance estimate per
/// frame, x_k / e_k, averaged with inverse-variance weights, and zero weight for samples that
/// sensor clipping reached.
///
/// Use this for: raw brackets (hdr/pipeline/raw_stack.h reads them and calls this), or any
/// linear sensor data with a clipping mask. Not for: frames through a camera response (JPEG,
/// 8/16-bit TIFF: merge_exposures in merge.h), alignment or deghosting (align.h, deghost.h
/// work on code images through a response; raw stacks do not use them yet).
///
/// The estimator, per pixel and channel, over frames k with normalised value x_k (1 = the
/// white level), exposure value e_k and gain g_k (ISO_k / 100), following Granados, Ajdin,
/// Wand, Theobalt, Seidel & Lensch, "Optimal HDR reconstruction with linear digital cameras",
/// CVPR 2010 (the maximum-likelihood radiance under their camera noise model: photon noise,
/// gain, read noise):
///
///   L̂ = Σ_k w_k · x_k / e_k  /  Σ_k w_k,   over the frames where the sample is not clipped
///   w_k = e_k² / σ²_k,    σ²_k = X_k · g_k / W + (σ_R · g_k / W)²          (L1)
///
/// with W the electrons at the white level at gain 1 (full well) and σ_R the read noise in
/// electrons: σ²_k is the variance of x_k (photon noise of X_k · W / g_k electrons plus read
/// noise, scaled back by g_k / W), and w_k that of x_k / e_k inverted. The variance needs the
/// expected value X_k = L · e_k, not the observed x_k (weighting by the observation biases the
/// estimate low, since brighter noisy samples get less weight): as in Granados et al.'s
/// iterative estimate, a first pass takes X_k = max(x_k, 0), and a second X_k = L̂₁ · e_k from
/// the first (LinearMergeParams::reestimate). For photon-noise-limited samples w_k ∝ e_k / L,
/// so longer frames dominate wherever they are not clipped, as the `weight_by_exposure` weights
/// of merge.h do for code images; read noise matters only in the darkest samples.
///
/// Clipped samples get weight 0, per channel (a frame whose red clipped still gives its green
/// and blue). A sample clipped in every frame takes the shortest frame's x / e (a lower bound on
/// the radiance) and is counted in the report.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "hdr/core/code_image.h"
#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/core/progress.h"

namespace hdr::merge {

/// One linear frame, read in place.
struct LinearFrame {
    /// Linear values: code / (2^bits − 1) is x, the fraction of the white level (0 = black).
    const CodeImage* values = nullptr;
    /// One byte per sample of `values` (same layout): nonzero where the sample is clipped.
    /// Empty: nothing is clipped.
    std::span<const uint8_t> clipped;
    double exposure = 1;  ///< e_k: relative exposure value (t · ISO/ISO_0 · (N_0/N)²), > 0
    double gain = 1;      ///< g_k: ISO_k / 100 (scales the noise model), > 0
};

/// The camera noise model (L1). Its defaults are typical of current sensors, not calibrated
/// for a camera: only σ_R² / W (read-noise variance against the full well) affects the
/// weights (a common factor cancels), and only in the darkest samples (how much:
/// docs/measurements.md #17).
struct LinearNoiseModel {
    double full_well = 20000;  ///< W: electrons at the white level at ISO 100, > 0
    double read_noise = 4;     ///< σ_R: electrons, >= 0
};

struct LinearMergeParams {
    LinearNoiseModel noise;
    /// A second pass with the variance at the first pass's estimate (see the file comment).
    bool reestimate = true;
    /// Worker threads; 0 uses oneTBB's default (all cores). Must be >= 0.
    int threads = 0;

    Result<void> validate() const;
};

struct LinearMergeReport {
    size_t pixels = 0;
    /// Samples (pixel and channel) clipped in every frame: they took the shortest frame's value.
    size_t clipped_samples = 0;
    double min_radiance = 0;
    double max_radiance = 0;

    std::string to_string() const;
};

struct LinearMergeResult {
    /// Radiance in the frames' channels (for raw data: camera RGB), float, in units of x / e:
    /// fractions of the white level per unit exposure value.
    Image radiance;
    LinearMergeReport report;
};

/// Merges `frames` (any order; at least one). Errors: kInvalidData naming the frame index for
/// frames of different size or channels, a null or empty frame, a mask whose size is not the
/// frame's, or a non-positive or non-finite exposure or gain; invalid params
/// (kInvalidArgument). Deterministic; rows in parallel. `progress` as in merge_exposures.
Result<LinearMergeResult> merge_linear(std::span<const LinearFrame> frames,
                                       const LinearMergeParams& params = {},
                                       const ProgressFn& progress = {});

}  // namespace hdr::merge
