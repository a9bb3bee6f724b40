// SPDX-License-Identifier: MIT
#include "support/warped_stack.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "hdr/core/error.h"

namespace hdr::test {
namespace {

cv::Matx33d mat(const merge::Warp& w) {
    return cv::Matx33d(w.data());
}

merge::Warp warp(const cv::Matx33d& m) {
    merge::Warp w;
    for (int i = 0; i < 9; ++i) {
        w[static_cast<size_t>(i)] = m.val[i] / m.val[8];
    }
    return w;
}

}  // namespace

merge::Warp make_warp(double x0,
                      double y0,
                      int width,
                      int height,
                      double degrees,
                      double scale,
                      double tx,
                      double ty,
                      double px,
                      double py) {
    const double cx = 0.5 * (width - 1);
    const double cy = 0.5 * (height - 1);
    const double a = degrees * std::numbers::pi / 180.0;
    const cv::Matx33d c(1, 0, cx, 0, 1, cy, 0, 0, 1);
    const cv::Matx33d ci(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
    const cv::Matx33d r(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1);
    const cv::Matx33d s(scale, 0, 0, 0, scale, 0, 0, 0, 1);
    const cv::Matx33d p(1, 0, 0, 0, 1, 0, px, py, 1);
    const cv::Matx33d t(1, 0, x0 + tx, 0, 1, y0 + ty, 0, 0, 1);
    return warp(t * c * r * s * p * ci);
}

WarpedStack make_warped_stack(const Image& scene,
                              const std::vector<merge::Warp>& to_scene,
                              int width,
                              int height,
                              const SyntheticStackParams& camera) {
    HDR_CHECK(scene.channels() == 3);
    HDR_CHECK(camera.stop_offsets.empty() ? camera.frames == static_cast<int>(to_scene.size())
                                          : camera.stop_offsets.size() == to_scene.size());
    const cv::Mat src(
        scene.height(), scene.width(), CV_32FC3, const_cast<float*>(scene.data().data()));
    WarpedStack out;
    out.to_scene = to_scene;
    for (size_t k = 0; k < to_scene.size(); ++k) {
        Image im(width, height, 3);
        cv::Mat dst(height, width, CV_32FC3, im.data().data());
        cv::warpPerspective(src,
                            dst,
                            cv::Mat(mat(to_scene[k])),
                            dst.size(),
                            cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                            cv::BORDER_REFLECT);
        for (float& v : im.data()) {
            v = std::max(v, 0.0f);
        }
        SyntheticStack s = make_synthetic_stack(im, camera);
        out.frames.push_back(std::move(s.frames[k]));
        out.exposure_values = s.exposure_values;
    }
    return out;
}

merge::Warp true_alignment(const WarpedStack& s, int k, int reference) {
    return warp(mat(s.to_scene[static_cast<size_t>(k)]).inv() *
                mat(s.to_scene[static_cast<size_t>(reference)]));
}

double corner_rms(const merge::Warp& a, const merge::Warp& b, int width, int height) {
    const cv::Matx33d ma = mat(a);
    const cv::Matx33d mb = mat(b);
    double sum = 0;
    for (const cv::Vec3d& p : {cv::Vec3d(0, 0, 1),
                               cv::Vec3d(width - 1, 0, 1),
                               cv::Vec3d(0, height - 1, 1),
                               cv::Vec3d(width - 1, height - 1, 1)}) {
        const cv::Vec3d qa = ma * p;
        const cv::Vec3d qb = mb * p;
        const double dx = qa[0] / qa[2] - qb[0] / qb[2];
        const double dy = qa[1] / qa[2] - qb[1] / qb[2];
        sum += dx * dx + dy * dy;
    }
    return std::sqrt(sum / 4.0);
}

}  // namespace hdr::test
