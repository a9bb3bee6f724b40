// SPDX-License-Identifier: MIT
#pragma once

// Helpers shared by the response tests: curve comparison and the OpenCV reference.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>

#include "hdr/core/code_image.h"
#include "hdr/response/response_curve.h"

#include "support/cv_codes.h"

namespace hdr::test {

/// RMS difference of channel c of two curves over z = z0..z1, after removing the free additive
/// constant (the mean difference over the range): the accuracy metric.
inline double rms_after_offset(const response::ResponseCurve& a,
                               const response::ResponseCurve& b,
                               int c,
                               int z0 = 5,
                               int z1 = 250) {
    const auto& ga = a.g[static_cast<size_t>(c)];
    const auto& gb = b.g[static_cast<size_t>(c)];
    double mean = 0.0;
    for (int z = z0; z <= z1; ++z) {
        mean += ga[static_cast<size_t>(z)] - gb[static_cast<size_t>(z)];
    }
    mean /= (z1 - z0 + 1);
    double s = 0.0;
    for (int z = z0; z <= z1; ++z) {
        const double d = ga[static_cast<size_t>(z)] - gb[static_cast<size_t>(z)] - mean;
        s += d * d;
    }
    return std::sqrt(s / (z1 - z0 + 1));
}

/// OpenCV 4.6's CalibrateDebevec (defaults: 70 samples on a grid, lambda 10) on the same
/// frames, converted to our convention: ln of its f^-1, RGB order.
inline response::ResponseCurve opencv_debevec(std::span<const CodeImage> frames,
                                              std::span<const double> times,
                                              int samples = 70,
                                              float lambda = 10.0f) {
    std::vector<cv::Mat> mats;
    for (const CodeImage& f : frames) {
        mats.push_back(to_mat_bgr8(f));
    }
    std::vector<float> t(times.begin(), times.end());
    cv::Mat resp;
    cv::createCalibrateDebevec(samples, lambda, false)->process(mats, resp, t);
    response::ResponseCurve out;
    out.levels = 256;
    for (int c = 0; c < 3; ++c) {
        out.g[static_cast<size_t>(c)].resize(256);
        for (int z = 0; z < 256; ++z) {
            const float v = resp.at<cv::Vec3f>(z, 0)[2 - c];
            out.g[static_cast<size_t>(c)][static_cast<size_t>(z)] = std::log(std::max(v, 1e-30f));
        }
    }
    return out;
}

}  // namespace hdr::test
