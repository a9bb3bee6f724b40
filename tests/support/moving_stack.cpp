// SPDX-License-Identifier: MIT
#include "support/moving_stack.h"

#include <algorithm>
#include <cmath>

#include "hdr/core/error.h"

namespace hdr::test {
namespace {

double median_luminance(const Image& im) {
    std::vector<double> lum;
    lum.reserve(im.pixel_count());
    for (int y = 0; y < im.height(); ++y) {
        for (int x = 0; x < im.width(); ++x) {
            const float* p = im.pixel(x, y);
            lum.push_back(0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]);
        }
    }
    auto mid = lum.begin() + static_cast<std::ptrdiff_t>(lum.size() / 2);
    std::nth_element(lum.begin(), mid, lum.end());
    return *mid;
}

/// `scene` above height + 1 rows of constant luminance `v`: the median of the result is v.
Image padded(const Image& scene, double v) {
    Image out(scene.width(), 2 * scene.height() + 1, 3, static_cast<float>(v));
    std::copy(scene.data().begin(), scene.data().end(), out.data().begin());
    return out;
}

CodeImage top_rows(const CodeImage& f, int height) {
    CodeImage c = f;
    c.height = height;
    c.data.resize(c.pixel_count() * c.channels);
    return c;
}

}  // namespace

MovingStack make_moving_stack(const Image& background,
                              const std::vector<MovingObject>& objects,
                              const SyntheticStackParams& camera) {
    HDR_CHECK(background.channels() == 3 && !background.empty());
    const int frames =
        camera.stop_offsets.empty() ? camera.frames : static_cast<int>(camera.stop_offsets.size());
    const double centre = 0.5 * (frames - 1);
    const int w = background.width();
    const int h = background.height();
    const double v = median_luminance(background);

    MovingStack out;
    out.moving.assign(background.pixel_count(), 0);
    const SyntheticStack still = make_synthetic_stack(padded(background, v), camera);
    for (int j = 0; j < frames; ++j) {
        Image scene = background;
        std::vector<uint8_t> foot(background.pixel_count(), 0);
        for (const MovingObject& o : objects) {
            if (o.only_frame >= 0 && o.only_frame != j) {
                continue;
            }
            const double cx = o.cx + (j - centre) * o.vx;
            const double cy = o.cy + (j - centre) * o.vy;
            for (int y = 0; y < h; ++y) {
                for (int x = 0; x < w; ++x) {
                    const double r = std::hypot(x - cx, y - cy);
                    const double a = std::clamp(o.radius + 0.5 - r, 0.0, 1.0);
                    if (a <= 0.0) {
                        continue;
                    }
                    foot[static_cast<size_t>(y) * w + x] = 1;
                    const double tex = 1.0 + 0.3 * std::sin(0.5 * x) * std::sin(0.4 * y);
                    float* p = scene.pixel(x, y);
                    for (int c = 0; c < 3; ++c) {
                        const double obj = v * o.rgb[static_cast<size_t>(c)] * tex;
                        p[c] = static_cast<float>((1.0 - a) * p[c] + a * obj);
                    }
                }
            }
        }
        SyntheticStack s = make_synthetic_stack(padded(scene, v), camera);
        if (j == 0) {
            out.stack = s;
            out.stack.frames.clear();
            out.still = still;
            out.still.frames.clear();
        }
        out.stack.frames.push_back(top_rows(s.frames[static_cast<size_t>(j)], h));
        out.still.frames.push_back(top_rows(still.frames[static_cast<size_t>(j)], h));
        for (size_t i = 0; i < foot.size(); ++i) {
            out.moving[i] = out.moving[i] || foot[i];
        }
        out.footprint.push_back(std::move(foot));
        out.scenes.push_back(std::move(scene));
    }
    return out;
}

}  // namespace hdr::test
