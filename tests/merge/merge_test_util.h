// SPDX-License-Identifier: MIT
#pragma once

// Helpers for the merge tests: loading test images, downscaling stacks, error measures.

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "hdr/core/code_image.h"
#include "hdr/core/image.h"

#include "support/cv_codes.h"
#include "support/test_support.h"

namespace hdr::test {

/// A Radiance .hdr file as linear RGB (OpenCV's decoder).
inline Image load_radiance_hdr(const std::string& path) {
    cv::Mat m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
    if (m.empty()) {
        return {};
    }
    m.convertTo(m, CV_32F);
    return from_mat_bgr32(m);
}

/// RMS of ln(a) − ln(b) − s_c over the samples where mask is set, with the per-channel
/// constant s_c (a global scale per channel) removed by taking the mean difference.
inline double log_rms_after_scale(const Image& a,
                                  const Image& b,
                                  const std::vector<uint8_t>& mask) {
    const int nc = a.channels();
    double sum_sq = 0;
    size_t n = 0;
    for (int c = 0; c < nc; ++c) {
        double mean = 0;
        size_t m = 0;
        for (size_t i = 0; i < a.pixel_count(); ++i) {
            if (mask[i * nc + c]) {
                mean += std::log(a.data()[i * nc + c]) - std::log(b.data()[i * nc + c]);
                ++m;
            }
        }
        mean /= static_cast<double>(m);
        for (size_t i = 0; i < a.pixel_count(); ++i) {
            if (mask[i * nc + c]) {
                const double d =
                    std::log(a.data()[i * nc + c]) - std::log(b.data()[i * nc + c]) - mean;
                sum_sq += d * d;
                ++n;
            }
        }
    }
    return std::sqrt(sum_sq / static_cast<double>(n));
}

#ifdef HDR_MERGE_EXE
/// Runs the hdr-merge built with the tests (HDR_MERGE_EXE) with `args` through the shell.
inline CliRun run_hdr_merge(const std::string& args) {
    return run_tool(HDR_MERGE_EXE, args);
}
#endif

}  // namespace hdr::test
