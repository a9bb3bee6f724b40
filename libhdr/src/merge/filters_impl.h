// SPDX-License-Identifier: MIT
#pragma once

// Internal to the merge module: the few neighbourhood filters that deghosting needs (a box
// sum, erosion and dilation by a disc, a Gaussian blur) on one-channel planes. Written here
// because OpenCV belongs to the alignment only (STYLE section 1, tests/layers). Borders as
// OpenCV's that they replace: the box sum reflects (BORDER_REFLECT, "fedcba|abcdef"), the
// others replicate the edge; the disc is cv::getStructuringElement(MORPH_ELLIPSE)'s, and the
// Gaussian's radius is 4σ (OpenCV's for float images). Multithreaded over rows (oneTBB).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <tbb/parallel_for.h>

namespace hdr::merge::detail {

/// A one-channel image, row-major, unpadded.
template <typename T>
struct Plane {
    int width = 0;
    int height = 0;
    std::vector<T> v;

    Plane() = default;

    Plane(int w, int h, T fill = T{})
        : width(w), height(h), v(static_cast<size_t>(w) * static_cast<size_t>(h), fill) {}

    T* ptr(int y) { return v.data() + static_cast<size_t>(y) * static_cast<size_t>(width); }

    const T* ptr(int y) const {
        return v.data() + static_cast<size_t>(y) * static_cast<size_t>(width);
    }
};

/// i reflected into [0, n) as BORDER_REFLECT does (-1 -> 0, n -> n - 1), for any i.
inline int reflect_index(int i, int n) {
    if (n == 1) {
        return 0;
    }
    while (i < 0 || i >= n) {
        i = i < 0 ? -i - 1 : 2 * n - i - 1;
    }
    return i;
}

/// The unnormalised sum over the (2r+1)² box around each pixel (cv::boxFilter with
/// normalize = false, BORDER_REFLECT): separable, rows then columns.
inline Plane<float> box_sum(const Plane<float>& in, int r) {
    const int w = in.width;
    const int h = in.height;
    Plane<float> rows(w, h);
    tbb::parallel_for(0, h, [&](int y) {
        const float* s = in.ptr(y);
        float* d = rows.ptr(y);
        for (int x = 0; x < w; ++x) {
            double acc = 0;
            for (int dx = -r; dx <= r; ++dx) {
                acc += s[reflect_index(x + dx, w)];
            }
            d[x] = static_cast<float>(acc);
        }
    });
    Plane<float> out(w, h);
    tbb::parallel_for(0, h, [&](int y) {
        float* d = out.ptr(y);
        for (int dy = -r; dy <= r; ++dy) {
            const float* s = rows.ptr(reflect_index(y + dy, h));
            for (int x = 0; x < w; ++x) {
                d[x] += s[x];
            }
        }
    });
    return out;
}

/// Half-widths of the rows of cv::getStructuringElement(MORPH_ELLIPSE, (2r+1, 2r+1)): row
/// dy in [-r, r] covers dx in [-half[dy + r], half[dy + r]].
inline std::vector<int> disc_rows(int r) {
    std::vector<int> half(static_cast<size_t>(2 * r + 1), 0);
    if (r == 0) {
        return half;
    }
    const double inv_r2 = 1.0 / (static_cast<double>(r) * r);
    for (int dy = -r; dy <= r; ++dy) {
        half[static_cast<size_t>(dy + r)] =
            static_cast<int>(std::lround(r * std::sqrt(std::max(0.0, (r * r - dy * dy) * inv_r2))));
    }
    return half;
}

/// Minimum (erode = true) or maximum over the disc of radius r around each pixel, edges
/// replicated (cv::erode / cv::dilate with an elliptic element, BORDER_REPLICATE).
template <typename T>
Plane<T> disc_filter(const Plane<T>& in, int r, bool erode) {
    const int w = in.width;
    const int h = in.height;
    const std::vector<int> half = disc_rows(r);
    Plane<T> out(w, h);
    tbb::parallel_for(0, h, [&](int y) {
        T* d = out.ptr(y);
        for (int x = 0; x < w; ++x) {
            T best = in.ptr(y)[x];
            for (int dy = -r; dy <= r; ++dy) {
                const T* s = in.ptr(std::clamp(y + dy, 0, h - 1));
                const int hw = half[static_cast<size_t>(dy + r)];
                for (int dx = -hw; dx <= hw; ++dx) {
                    const T v = s[std::clamp(x + dx, 0, w - 1)];
                    best = erode ? std::min(best, v) : std::max(best, v);
                }
            }
            d[x] = best;
        }
    });
    return out;
}

/// Gaussian blur of standard deviation sigma (pixels), radius ceil(4σ), edges replicated
/// (cv::GaussianBlur with BORDER_REPLICATE, to float rounding): separable.
inline Plane<float> gaussian_blur(const Plane<float>& in, double sigma) {
    const int w = in.width;
    const int h = in.height;
    const int r = std::max(1, static_cast<int>(std::ceil(4.0 * sigma)));
    std::vector<float> k(static_cast<size_t>(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i) {
        const double g = std::exp(-0.5 * i * i / (sigma * sigma));
        k[static_cast<size_t>(i + r)] = static_cast<float>(g);
        sum += g;
    }
    for (float& v : k) {
        v = static_cast<float>(v / sum);
    }
    Plane<float> rows(w, h);
    tbb::parallel_for(0, h, [&](int y) {
        const float* s = in.ptr(y);
        float* d = rows.ptr(y);
        for (int x = 0; x < w; ++x) {
            float acc = 0;
            for (int i = -r; i <= r; ++i) {
                acc += k[static_cast<size_t>(i + r)] * s[std::clamp(x + i, 0, w - 1)];
            }
            d[x] = acc;
        }
    });
    Plane<float> out(w, h);
    tbb::parallel_for(0, h, [&](int y) {
        float* d = out.ptr(y);
        for (int i = -r; i <= r; ++i) {
            const float* s = rows.ptr(std::clamp(y + i, 0, h - 1));
            const float kv = k[static_cast<size_t>(i + r)];
            for (int x = 0; x < w; ++x) {
                d[x] += kv * s[x];
            }
        }
    });
    return out;
}

}  // namespace hdr::merge::detail
