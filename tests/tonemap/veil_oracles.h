// SPDX-License-Identifier: MIT
#pragma once

// Reference veils for the glare tests (ward_test.cpp): the O(n²) sums that the library's FFT
// veil (tonemap/ward_impl.h compute_veil) approximates. Test code only, not shipped.

#include <opencv2/core.hpp>

#include "tonemap/ward_impl.h"

namespace hdr::test {

/// The library's veil by the direct O(n²) double sum: kVeilFraction · Σ_j w_ij L_j / Σ_j w_ij
/// with w_ij = 1 / |p_i - p_j|² on the foveal grid (j ≠ i). `foveal` is CV_32FC3.
cv::Mat compute_veil_direct(const cv::Mat& foveal);

/// pcond's own veil (pcond4.c compveil), O(n²), as the reference our approximation is checked
/// against: weights 0.5 / (1 - cos θ_ij) (≈ 1/θ² for small θ) from the true angle between the
/// view directions of foveal samples i and j, pairs 90° or more apart left out, normalised by
/// the sum of the weights, times kVeilFraction. Directions: the perspective view of `g`, or
/// for other views an equal-angle (longitude/latitude) grid.
cv::Mat compute_veil_pcond(const cv::Mat& foveal, const tonemap::detail::ViewGeometry& g);

}  // namespace hdr::test
