// SPDX-License-Identifier: MIT
#pragma once

// Reference veils for the glare tests (ward_test.cpp): the direct O(n²) sum that the library's
// FFT veil (tonemap/ward_impl.h compute_veil_fft) computes by convolution, and pcond's veil,
// transcribed independently of the library's exact veil (compute_veil_exact). Test code only.

#include <opencv2/core.hpp>

#include "tonemap/ward_impl.h"

namespace hdr::test {

/// compute_veil_fft's veil by the direct O(n²) double sum: kVeilFraction · Σ_j w_ij L_j /
/// Σ_j w_ij with w_ij = veil_kernel(offset of j from i, sx, sy) on the foveal grid (j ≠ i).
/// `foveal` is CV_32FC3.
cv::Mat compute_veil_direct(const cv::Mat& foveal, double sx, double sy);

/// pcond's own veil (pcond4.c compveil), O(n²), as the reference our approximation is checked
/// against: weights cos θ_ij · 0.5 / (1 - cos θ_ij) (≈ cos θ / θ² for small θ; pcond's
/// `t2 *= .5 / (1. - t2)` with t2 the cosine) from the true angle between the
/// view directions of foveal samples i and j, pairs 90° or more apart left out, normalised by
/// the sum of the weights, times kVeilFraction. Directions: the perspective view of `g`, or
/// for other views an equal-angle (longitude/latitude) grid.
cv::Mat compute_veil_pcond(const cv::Mat& foveal, const tonemap::detail::ViewGeometry& g);

}  // namespace hdr::test
