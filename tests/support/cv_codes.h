// SPDX-License-Identifier: MIT
#pragma once

// Test and benchmark helpers: code-value frames to and from OpenCV matrices, so that the same
// frames can be handed to OpenCV's peers (CalibrateDebevec, MergeDebevec) and read with its
// fast reduced-size JPEG decoding.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdr/core/code_image.h"
#include "hdr/core/image.h"

namespace hdr::test {

/// An 8-bit BGR cv::Mat as an RGB CodeImage (copy).
inline CodeImage codes_from_bgr8(const cv::Mat& bgr) {
    CodeImage f;
    f.width = bgr.cols;
    f.height = bgr.rows;
    f.channels = 3;
    f.bits = 8;
    f.data.resize(f.pixel_count() * 3);
    for (int y = 0; y < bgr.rows; ++y) {
        const auto* row = bgr.ptr<cv::Vec3b>(y);
        for (int x = 0; x < bgr.cols; ++x) {
            for (int c = 0; c < 3; ++c) {
                f.data[(static_cast<size_t>(y) * f.width + x) * 3 + c] = row[x][2 - c];
            }
        }
    }
    return f;
}

/// An 8/16-bit file's code values in RGB order (OpenCV's decoder), optionally downscaled by an
/// integer factor with area averaging (rounded back to codes).
inline CodeImage load_codes(const std::string& path, int downscale = 1) {
    const std::string ext = path.substr(path.find_last_of('.') + 1);
    const bool jpeg = ext == "jpg" || ext == "jpeg" || ext == "JPG" || ext == "JPEG";
    cv::Mat m;
    if (jpeg && (downscale == 2 || downscale == 4 || downscale == 8)) {
        // libjpeg's DCT-domain scaling: much faster than decoding the full frame.
        const int flag = downscale == 2   ? cv::IMREAD_REDUCED_COLOR_2
                         : downscale == 4 ? cv::IMREAD_REDUCED_COLOR_4
                                          : cv::IMREAD_REDUCED_COLOR_8;
        m = cv::imread(path, flag | cv::IMREAD_IGNORE_ORIENTATION);
        downscale = 1;
    } else {
        m = cv::imread(path, cv::IMREAD_UNCHANGED | cv::IMREAD_IGNORE_ORIENTATION);
    }
    CodeImage out;
    if (m.empty()) {
        return out;
    }
    if (m.channels() == 3) {
        cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
    }
    if (downscale > 1) {
        cv::resize(m, m, cv::Size(m.cols / downscale, m.rows / downscale), 0, 0, cv::INTER_AREA);
    }
    out.width = m.cols;
    out.height = m.rows;
    out.channels = m.channels();
    out.bits = m.depth() == CV_16U ? 16 : 8;
    cv::Mat m16;
    m.convertTo(m16, CV_16U);
    out.data.assign(m16.ptr<uint16_t>(), m16.ptr<uint16_t>() + m16.total() * m16.channels());
    return out;
}

/// CodeImage -> cv::Mat (BGR, 8U), for handing the same frames to OpenCV.
inline cv::Mat to_mat_bgr8(const CodeImage& f) {
    cv::Mat m(f.height, f.width, CV_8UC3);
    for (size_t i = 0; i < f.data.size(); ++i) {
        m.data[i] = static_cast<uint8_t>(f.data[i] >> (f.bits - 8));
    }
    cv::cvtColor(m, m, cv::COLOR_RGB2BGR);
    return m;
}

/// cv::Mat (BGR float) -> Image (RGB).
inline Image from_mat_bgr32(const cv::Mat& bgr) {
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    Image im(rgb.cols, rgb.rows, 3);
    for (int y = 0; y < rgb.rows; ++y) {
        const float* p = rgb.ptr<float>(y);
        std::copy(p, p + rgb.cols * 3, im.row(y));
    }
    return im;
}

}  // namespace hdr::test
