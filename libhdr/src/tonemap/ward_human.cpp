// SPDX-License-Identifier: MIT
// The human visibility model of Ward Larson, Rushmeier & Piatko 1997 (step 6 of
// ward_histogram.h), and the view geometry that the foveal sampling (step 2) needs.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "hdr/tonemap/ward_histogram.h"

#include "tonemap/ward_impl.h"

namespace hdr::tonemap {

double threshold_vs_intensity(double la) {
    // pcond3.c htcontrs (from Ferwerda et al. 1996, "A model of visual adaptation for realistic
    // image synthesis"): log10 ΔLt as a function of log10 La, rods then cones.
    if (la < 1.148e-4) {
        return 1.38e-3;  // 10^-2.86, the absolute rod threshold
    }
    const double l = std::log10(la);
    double t;
    if (l < -1.44) {
        t = std::pow(0.405 * l + 1.6, 2.18) - 2.86;
    } else if (l < -0.0184) {
        t = l - 0.395;
    } else if (l < 1.9) {
        t = std::pow(0.249 * l + 0.65, 2.7) - 0.72;
    } else {
        t = l - 1.255;
    }
    return std::pow(10.0, t);
}

double visual_acuity(double la) {
    // Shaler 1937, "The relation between visual acuity and illumination" (J. Gen. Physiol.
    // 21:165): highest resolvable frequency (cycles/degree) against log10 of the adaptation
    // luminance (cd/m²), the 20 measured points as pcond4.c hacuity lists them; like hacuity we
    // interpolate linearly in log10 La and hold the end values outside (it clamps below
    // 7.85e-4 and above 1.78e3 cd/m², the data's ends).
    static constexpr std::array<double, 20> kLog10Lum = {
        -3.10503, -2.66403, -2.37703, -2.09303, -1.64403, -1.35803, -1.07403,
        -0.67203, -0.38503, -0.10103, 0.29397,  0.58097,  0.86497,  1.25697,
        1.54397,  1.82797,  2.27597,  2.56297,  2.84697,  3.24897};
    static constexpr std::array<double, 20> kCyclesPerDegree = {
        2.09,  3.28,  3.79,  4.39,  6.11,  8.83,  10.94, 18.66, 23.88, 31.05,
        37.42, 37.68, 41.60, 43.16, 45.30, 47.00, 48.43, 48.32, 51.06, 51.09};
    if (!(la > 0.0)) {
        return kCyclesPerDegree.front();
    }
    const double l = std::log10(la);
    if (l <= kLog10Lum.front()) {
        return kCyclesPerDegree.front();
    }
    if (l >= kLog10Lum.back()) {
        return kCyclesPerDegree.back();
    }
    size_t i = static_cast<size_t>(std::upper_bound(kLog10Lum.begin(), kLog10Lum.end(), l) -
                                   kLog10Lum.begin() - 1);
    double t = (l - kLog10Lum[i]) / (kLog10Lum[i + 1] - kLog10Lum[i]);
    return kCyclesPerDegree[i] + t * (kCyclesPerDegree[i + 1] - kCyclesPerDegree[i]);
}

namespace detail {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Extent of one image axis in radians of the view plane (Radiance's setview: the length of
// hvec or vvec, whose square is hn2 or vn2), for a view of type `type` ('v' perspective,
// 'c' cylindrical panorama, 'h' hemispherical fisheye, 'a' angular fisheye) spanning
// `angle_deg` along that axis; `horizontal` matters for 'c' (an angle across, a tangent plane
// down).
double axis_extent(char type, bool horizontal, double angle_deg) {
    const double a = angle_deg * kDeg;
    switch (type) {
        case 'v':
            return 2.0 * std::tan(a / 2.0);
        case 'c':
            return horizontal ? a : 2.0 * std::tan(a / 2.0);
        case 'h':
            return 2.0 * std::sin(a / 2.0);
        default:
            return a;
    }
}

// Foveal samples across an axis: pcond.c getfovimg takes sqrt(hn2) / FOVDIA (1° in radians),
// rounded, at least 2.
int foveal_count(double extent, int pixels) {
    // Clamped as a double: a perspective extent near 180° (2 tan(a/2)) exceeds any int.
    const double k = std::floor(extent / kDeg + 0.5);
    return static_cast<int>(
        std::clamp(k, double(std::min(2, pixels)), double(std::max(1, pixels))));
}

bool parse_number(const std::string& s, double* out) {
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return end != s.c_str() && *end == '\0' && std::isfinite(*out);
}

}  // namespace

Result<ViewGeometry> view_geometry(int width,
                                   int height,
                                   const std::string* view,
                                   const std::optional<double>& fov_degrees) {
    ViewGeometry g;
    const double aspect = static_cast<double>(height) / std::max(1, width);
    bool have = false;
    if (fov_degrees) {
        g.fov_h = *fov_degrees;
        g.perspective = g.fov_h < 180.0;
        g.type = g.perspective ? 'v' : 'a';
        g.fov_v = g.perspective ? 2.0 * std::atan(std::tan(g.fov_h * kDeg / 2.0) * aspect) / kDeg
                                : g.fov_h * aspect;
        g.source = "parameter";
        have = true;
    } else if (view != nullptr) {
        // Radiance's standard view (-vtv -vh 45 -vv 45) fills in what the line leaves out.
        char type = 'v';
        double vh = 45.0;
        double vv = 45.0;
        std::istringstream is(*view);
        std::string tok;
        while (is >> tok) {
            if (tok.rfind("-vt", 0) == 0 && tok.size() == 4) {
                type = tok[3];
            } else if (tok == "-vh" || tok == "-vv") {
                std::string val;
                double d = 0.0;
                if (!(is >> val) || !parse_number(val, &d)) {
                    return make_error(ErrorCode::kInvalidData,
                                      "",
                                      "VIEW '" + *view + "': " + tok + " needs a number");
                }
                (tok == "-vh" ? vh : vv) = d;
            }
        }
        // As pcond: parallel views and tiny angles carry no field of view.
        if (type != 'l' && vh > 5.0 && vv > 5.0) {
            g.perspective = type == 'v' && vh < 180.0 && vv < 180.0;
            // A 'v' view of 180° or more has no tangent plane: equal-angle, as for fov_degrees.
            g.type = g.perspective ? 'v' : (type == 'v' ? 'a' : type);
            g.fov_h = std::min(vh, 360.0);
            g.fov_v = std::min(vv, 180.0);
            g.source = "VIEW metadata";
            have = true;
        }
    }
    if (!have) {
        // pcond's default: a perspective view 40° across the longer side.
        g.perspective = true;
        const double t = std::tan(20.0 * kDeg);
        if (height < width) {
            g.fov_h = 40.0;
            g.fov_v = 2.0 * std::atan(t * aspect) / kDeg;
        } else {
            g.fov_v = 40.0;
            g.fov_h = 2.0 * std::atan(t / aspect) / kDeg;
        }
        g.source = "default";
    }
    const char type = g.perspective ? 'v' : g.type;
    g.fvx = foveal_count(axis_extent(type, true, g.fov_h), width);
    g.fvy = foveal_count(axis_extent(type, false, g.fov_v), height);
    return g;
}

cv::Mat compute_veil(const cv::Mat& foveal) {
    HDR_CHECK(foveal.type() == CV_32FC3);
    const int w = foveal.cols;
    const int h = foveal.rows;
    // Kernel 1/(dx² + dy²) over every offset between two grid points, 0 at the origin (a
    // sample does not veil itself). filter2D switches to a DFT-based correlation for kernels
    // this large, so the cost is O(n log n) in the number of foveal samples n instead of n².
    cv::Mat kernel(2 * h - 1, 2 * w - 1, CV_32F);
    for (int y = 0; y < kernel.rows; ++y) {
        float* k = kernel.ptr<float>(y);
        const double dy = y - (h - 1);
        for (int x = 0; x < kernel.cols; ++x) {
            const double dx = x - (w - 1);
            const double d2 = dx * dx + dy * dy;
            k[x] = d2 > 0.0 ? static_cast<float>(1.0 / d2) : 0.0f;
        }
    }
    const cv::Point anchor(w - 1, h - 1);
    cv::Mat num;
    cv::Mat den;
    cv::filter2D(foveal, num, CV_32F, kernel, anchor, 0.0, cv::BORDER_CONSTANT);
    cv::filter2D(
        cv::Mat::ones(h, w, CV_32F), den, CV_32F, kernel, anchor, 0.0, cv::BORDER_CONSTANT);
    cv::Mat veil(h, w, CV_32FC3);
    for (int y = 0; y < h; ++y) {
        const cv::Vec3f* n = num.ptr<cv::Vec3f>(y);
        const float* d = den.ptr<float>(y);
        cv::Vec3f* v = veil.ptr<cv::Vec3f>(y);
        for (int x = 0; x < w; ++x) {
            // The DFT leaves rounding noise of either sign around exact zeros.
            const float s = d[x] > 0.0f ? static_cast<float>(kVeilFraction) / d[x] : 0.0f;
            for (int c = 0; c < 3; ++c) {
                v[x][c] = std::max(0.0f, n[x][c] * s);
            }
        }
    }
    return veil;
}

}  // namespace detail
}  // namespace hdr::tonemap
