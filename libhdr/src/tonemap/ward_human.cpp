// SPDX-License-Identifier: MIT
// The human visibility model of Ward Larson, Rushmeier & Piatko 1997 (step 6 of
// ward_histogram.h), and the view geometry that the foveal sampling (step 2) needs.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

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
    // The paper's fit to Shaler's 1937 data ("The relation between visual acuity and
    // illumination", J. Gen. Physiol. 21:165), the same function as pcond4.c hacuity (which
    // interpolated Shaler's points until 1997-01-11 and uses this arctangent since):
    // 17.25 atan(1.4 log10 La + 0.35) + 25.72 cycles/degree, up to 52.8. The fit turns negative
    // below 3e-9 cd/m²; luminances under pcond's visibility floor LMIN = 1e-7 cd/m² (which map
    // to black anyway) are taken at the floor, 0.45 cycles/degree.
    const double l = std::isnan(la) ? detail::kLumMin : std::max(la, detail::kLumMin);
    return 17.25 * std::atan(1.4 * std::log10(l) + 0.35) + 25.72;
}

namespace detail {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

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

namespace {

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
            // A perspective view of 180° or more is not one (Radiance's setview refuses it).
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

std::vector<std::array<double, 3>> foveal_directions(const ViewGeometry& g) {
    // Radiance's viewray (src/common/image.c) at the centre of each foveal sample, with the
    // view plane spanned by unit vectors (only angles between directions matter here).
    const char type = g.perspective ? 'v' : (g.type == 'v' ? 'a' : g.type);
    const double ex = axis_extent(type, true, g.fov_h);
    const double ey = axis_extent(type, false, g.fov_v);
    std::vector<std::array<double, 3>> dirs(static_cast<size_t>(g.fvx) * g.fvy);
    for (int y = 0; y < g.fvy; ++y) {
        for (int x = 0; x < g.fvx; ++x) {
            const double u = (x + 0.5) / g.fvx - 0.5;
            const double v = 0.5 - (y + 0.5) / g.fvy;
            std::array<double, 3> d{0.0, 0.0, 0.0};
            bool normalise = false;
            switch (type) {
                case 'v':
                    d = {u * ex, v * ey, 1.0};
                    normalise = true;
                    break;
                case 'h': {
                    const double z = 1.0 - u * u * ex * ex - v * v * ey * ey;
                    if (z >= 0.0) {
                        d = {u * ex, v * ey, std::sqrt(z)};
                    }
                    break;
                }
                case 'c': {
                    const double a = u * ex;
                    d = {std::sin(a), v * ey, std::cos(a)};
                    normalise = true;
                    break;
                }
                default: {  // 'a', angular fisheye
                    const double px = u * g.fov_h / 180.0;
                    const double py = v * g.fov_v / 180.0;
                    const double r2 = px * px + py * py;
                    if (r2 <= 1.0) {
                        const double r = std::sqrt(r2);
                        const double z = std::cos(std::numbers::pi * r);
                        const double k = r <= 1e-9 ? std::numbers::pi : std::sqrt(1.0 - z * z) / r;
                        d = {px * k, py * k, z};
                    }
                    break;
                }
            }
            if (normalise) {
                const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                d = {d[0] / n, d[1] / n, d[2] / n};
            }
            dirs[static_cast<size_t>(y) * g.fvx + x] = d;
        }
    }
    return dirs;
}

namespace {

// g(u) = 2u / acos(1 - u)², so that 1/θ² = g(u) · 0.5 / u with u = 1 - cos θ: smooth on
// [0, 1] (1 at u = 0, 8/π² at u = 1), tabulated at 512 intervals and interpolated linearly;
// the interpolation error is below 1e-6 (tests/tonemap ward_test.cpp).
class InverseAngleSquared {
public:
    InverseAngleSquared() {
        for (int i = 0; i <= kN; ++i) {
            const double u = static_cast<double>(i) / kN;
            const double t = std::acos(1.0 - u);
            g_[static_cast<size_t>(i)] = i == 0 ? 1.0 : 2.0 * u / (t * t);
        }
    }

    double operator()(double u) const {
        const double x = std::min(u, 1.0) * kN;
        const int i = std::min(static_cast<int>(x), kN - 1);
        const double f = x - i;
        const double g =
            g_[static_cast<size_t>(i)] * (1.0 - f) + g_[static_cast<size_t>(i) + 1] * f;
        return 0.5 * g / u;
    }

private:
    static constexpr int kN = 512;
    std::array<double, kN + 1> g_{};
};

}  // namespace

double inverse_angle_squared(double cos_theta) {
    static const InverseAngleSquared f;
    return f(1.0 - cos_theta);
}

cv::Mat compute_veil_exact(const cv::Mat& foveal, const ViewGeometry& g, bool small_angle) {
    HDR_CHECK(foveal.type() == CV_32FC3 && foveal.cols == g.fvx && foveal.rows == g.fvy);
    const std::vector<std::array<double, 3>> dirs = foveal_directions(g);
    const int n = static_cast<int>(dirs.size());
    const auto* lum = foveal.ptr<cv::Vec3f>(0);  // continuous (created by foveal_scan)
    HDR_CHECK(foveal.isContinuous());
    static const InverseAngleSquared inv_theta2;
    cv::Mat veil(g.fvy, g.fvx, CV_32FC3);
    auto* out = veil.ptr<cv::Vec3f>(0);
    tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i < r.end(); ++i) {
            const std::array<double, 3>& a = dirs[static_cast<size_t>(i)];
            double sum[3] = {0.0, 0.0, 0.0};
            double wsum = 0.0;
            for (int j = 0; j < n; ++j) {
                const std::array<double, 3>& b = dirs[static_cast<size_t>(j)];
                const double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                // pcond's FTINY: pairs 90° or more apart (and samples outside the view, whose
                // direction is zero) add nothing.
                if (j == i || c <= 1e-7) {
                    continue;
                }
                const double u = 1.0 - c;
                if (u <= 1e-15) {
                    continue;  // coincident directions (degenerate views only)
                }
                const double w = c * (small_angle ? 0.5 / u : inv_theta2(u));
                const cv::Vec3f& l = lum[j];
                sum[0] += w * l[0];
                sum[1] += w * l[1];
                sum[2] += w * l[2];
                wsum += w;
            }
            const double k = wsum > 1e-7 ? kVeilFraction / wsum : 0.0;
            for (int ch = 0; ch < 3; ++ch) {
                out[i][ch] = static_cast<float>(k * sum[ch]);
            }
        }
    });
    return veil;
}

double veil_kernel(double dx, double dy, double sx, double sy) {
    const double t2 = dx * dx * sx * sx + dy * dy * sy * sy;
    const double half_pi = std::numbers::pi / 2;
    if (!(t2 > 0.0) || t2 >= half_pi * half_pi) {
        return 0.0;
    }
    return std::cos(std::sqrt(t2)) / t2;
}

cv::Mat compute_veil_fft(const cv::Mat& foveal, double sx, double sy) {
    HDR_CHECK(foveal.type() == CV_32FC3);
    const int w = foveal.cols;
    const int h = foveal.rows;
    // The paper's cos θ / θ² over every offset between two grid points (veil_kernel), 0 at the
    // origin (a sample does not veil itself). filter2D switches to a DFT-based correlation for
    // kernels this large, so the cost is O(n log n) in the number of foveal samples n.
    cv::Mat kernel(2 * h - 1, 2 * w - 1, CV_32F);
    for (int y = 0; y < kernel.rows; ++y) {
        float* k = kernel.ptr<float>(y);
        const double dy = y - (h - 1);
        for (int x = 0; x < kernel.cols; ++x) {
            k[x] = static_cast<float>(veil_kernel(x - (w - 1), dy, sx, sy));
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

cv::Mat compute_veil(const cv::Mat& foveal, const ViewGeometry& g, bool small_angle, bool* exact) {
    *exact = static_cast<size_t>(g.fvx) * g.fvy <= kExactVeilSamples;
    if (*exact) {
        return compute_veil_exact(foveal, g, small_angle);
    }
    const char type = g.perspective ? 'v' : g.type;
    return compute_veil_fft(foveal,
                            axis_extent(type, true, g.fov_h) / g.fvx,
                            axis_extent(type, false, g.fov_v) / g.fvy);
}

}  // namespace detail
}  // namespace hdr::tonemap
