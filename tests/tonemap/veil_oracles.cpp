// SPDX-License-Identifier: MIT
#include "veil_oracles.h"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "hdr/core/error.h"

namespace hdr::test {

using tonemap::detail::kVeilFraction;

cv::Mat compute_veil_direct(const cv::Mat& foveal, double sx, double sy) {
    HDR_CHECK(foveal.type() == CV_32FC3);
    cv::Mat veil(foveal.rows, foveal.cols, CV_32FC3);
    for (int py = 0; py < foveal.rows; ++py) {
        for (int px = 0; px < foveal.cols; ++px) {
            double sum[3] = {0, 0, 0};
            double wsum = 0.0;
            for (int y = 0; y < foveal.rows; ++y) {
                for (int x = 0; x < foveal.cols; ++x) {
                    if (x == px && y == py) {
                        continue;
                    }
                    const double w = tonemap::detail::veil_kernel(x - px, y - py, sx, sy);
                    const cv::Vec3f& l = foveal.at<cv::Vec3f>(y, x);
                    for (int c = 0; c < 3; ++c) {
                        sum[c] += w * l[c];
                    }
                    wsum += w;
                }
            }
            for (int c = 0; c < 3; ++c) {
                veil.at<cv::Vec3f>(py, px)[c] =
                    wsum > 0.0 ? static_cast<float>(kVeilFraction * sum[c] / wsum) : 0.0f;
            }
        }
    }
    return veil;
}

cv::Mat compute_veil_pcond(const cv::Mat& foveal, const tonemap::detail::ViewGeometry& g) {
    HDR_CHECK(foveal.type() == CV_32FC3);
    constexpr double kDeg = std::numbers::pi / 180.0;
    const int w = foveal.cols;
    const int h = foveal.rows;
    std::vector<std::array<double, 3>> dir(static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const double u = (x + 0.5) / w - 0.5;
            const double v = (y + 0.5) / h - 0.5;
            std::array<double, 3> d;
            if (g.perspective) {
                d = {u * 2.0 * std::tan(g.fov_h * kDeg / 2.0),
                     v * 2.0 * std::tan(g.fov_v * kDeg / 2.0),
                     1.0};
            } else {
                const double az = u * g.fov_h * kDeg;
                const double el = v * g.fov_v * kDeg;
                d = {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
            }
            const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            dir[static_cast<size_t>(y) * w + x] = {d[0] / n, d[1] / n, d[2] / n};
        }
    }
    cv::Mat veil(h, w, CV_32FC3);
    for (size_t i = 0; i < dir.size(); ++i) {
        double sum[3] = {0, 0, 0};
        double wsum = 0.0;
        for (size_t j = 0; j < dir.size(); ++j) {
            if (j == i) {
                continue;
            }
            const double c = dir[i][0] * dir[j][0] + dir[i][1] * dir[j][1] + dir[i][2] * dir[j][2];
            if (c <= 1e-7) {  // FTINY
                continue;
            }
            const double wt = c * 0.5 / (1.0 - c);  // t2 *= .5 / (1. - t2), t2 = cos θ
            const cv::Vec3f& l =
                foveal.at<cv::Vec3f>(static_cast<int>(j) / w, static_cast<int>(j) % w);
            for (int k = 0; k < 3; ++k) {
                sum[k] += wt * l[k];
            }
            wsum += wt;
        }
        for (int k = 0; k < 3; ++k) {
            veil.at<cv::Vec3f>(static_cast<int>(i) / w, static_cast<int>(i) % w)[k] =
                wsum > 0.0 ? static_cast<float>(kVeilFraction * sum[k] / wsum) : 0.0f;
        }
    }
    return veil;
}

}  // namespace hdr::test
