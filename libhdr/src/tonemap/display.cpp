// SPDX-License-Identifier: MIT
#include "hdr/tonemap/display.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "core/parallel_impl.h"
#include "tonemap/tonemap_impl.h"

namespace hdr::tonemap {

Result<void> DisplayParams::validate() const {
    std::ostringstream os;
    if (transfer == TransferFunction::kGamma && !(gamma >= 0.2 && gamma <= 10.0)) {
        os << "gamma " << gamma << " is outside [0.2, 10]";
    } else if ((transfer == TransferFunction::kPq || transfer == TransferFunction::kHlg) &&
               !(black_luminance >= 0.0 && black_luminance < peak_luminance &&
                 peak_luminance <= 10000.0)) {
        os << "display black " << black_luminance << " and peak " << peak_luminance
           << " cd/m2 must satisfy 0 <= black < peak <= 10000";
    } else {
        return {};
    }
    return make_error(ErrorCode::kInvalidArgument, "", os.str());
}

namespace {

// BT.2100 Table 4 (PQ) constants, exact as rationals.
constexpr double kPqM1 = 2610.0 / 16384.0;
constexpr double kPqM2 = 2523.0 / 4096.0 * 128.0;
constexpr double kPqC1 = 3424.0 / 4096.0;
constexpr double kPqC2 = 2413.0 / 4096.0 * 32.0;
constexpr double kPqC3 = 2392.0 / 4096.0 * 32.0;
// BT.2100 Table 5 (HLG) constants.
constexpr double kHlgA = 0.17883277;
constexpr double kHlgB = 0.28466892;  // 1 - 4a
constexpr double kHlgC = 0.55991073;  // 0.5 - a ln(4a)

// Display light (cd/m²) of linear display value v.
double display_light(double v, const DisplayParams& d) {
    return d.black_luminance + (d.peak_luminance - d.black_luminance) * v;
}

}  // namespace

double pq_encode(double cd_m2) {
    const double y = std::clamp(cd_m2 / 10000.0, 0.0, 1.0);
    const double ym = std::pow(y, kPqM1);
    return std::pow((kPqC1 + kPqC2 * ym) / (1.0 + kPqC3 * ym), kPqM2);
}

double pq_decode(double signal) {
    const double ep = std::pow(std::clamp(signal, 0.0, 1.0), 1.0 / kPqM2);
    return 10000.0 * std::pow(std::max(ep - kPqC1, 0.0) / (kPqC2 - kPqC3 * ep), 1.0 / kPqM1);
}

double hlg_oetf(double e) {
    e = std::clamp(e, 0.0, 1.0);
    return e <= 1.0 / 12.0 ? std::sqrt(3.0 * e) : kHlgA * std::log(12.0 * e - kHlgB) + kHlgC;
}

double hlg_inverse_oetf(double signal) {
    signal = std::clamp(signal, 0.0, 1.0);
    return signal <= 0.5 ? signal * signal / 3.0
                         : (std::exp((signal - kHlgC) / kHlgA) + kHlgB) / 12.0;
}

double hlg_system_gamma(double peak_cd_m2) {
    return 1.2 + 0.42 * std::log10(peak_cd_m2 / 1000.0);
}

double encode_display(double v, const DisplayParams& display) {
    v = std::clamp(v, 0.0, 1.0);
    switch (display.transfer) {
        case TransferFunction::kLinear:
            return v;
        case TransferFunction::kGamma:
            return std::pow(v, 1.0 / display.gamma);
        case TransferFunction::kSrgb:
            return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
        case TransferFunction::kPq:
            return pq_encode(display_light(v, display));
        case TransferFunction::kHlg: {
            // Grey: Y_D = F, so E_S = (F / L_W)^(1/γ) (the inverse OOTF with zero black).
            const double lw = display.peak_luminance;
            const double f = display_light(v, display);
            return hlg_oetf(std::pow(f / lw, 1.0 / hlg_system_gamma(lw)));
        }
    }
    return v;
}

double decode_display(double e, const DisplayParams& display) {
    e = std::clamp(e, 0.0, 1.0);
    double f = 0.0;
    switch (display.transfer) {
        case TransferFunction::kLinear:
            return e;
        case TransferFunction::kGamma:
            return std::pow(e, display.gamma);
        case TransferFunction::kSrgb:
            return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
        case TransferFunction::kPq:
            f = pq_decode(e);
            break;
        case TransferFunction::kHlg: {
            const double lw = display.peak_luminance;
            f = lw * std::pow(hlg_inverse_oetf(e), hlg_system_gamma(lw));
            break;
        }
    }
    return std::clamp(
        (f - display.black_luminance) / (display.peak_luminance - display.black_luminance),
        0.0,
        1.0);
}

std::array<double, 8> chromaticities(DisplayPrimaries p) {
    switch (p) {
        case DisplayPrimaries::kDisplayP3:
            return {0.680, 0.320, 0.265, 0.690, 0.150, 0.060, 0.3127, 0.3290};
        case DisplayPrimaries::kRec2020:
            return {0.708, 0.292, 0.170, 0.797, 0.131, 0.046, 0.3127, 0.3290};
        case DisplayPrimaries::kRec709:
            break;
    }
    return {0.640, 0.330, 0.300, 0.600, 0.150, 0.060, 0.3127, 0.3290};
}

namespace {

using Mat3 = std::array<double, 9>;

Mat3 multiply(const Mat3& a, const Mat3& b) {
    Mat3 m{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            for (int k = 0; k < 3; ++k) {
                m[static_cast<size_t>(3 * i + j)] +=
                    a[static_cast<size_t>(3 * i + k)] * b[static_cast<size_t>(3 * k + j)];
            }
        }
    }
    return m;
}

Mat3 invert(const Mat3& m) {
    const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7],
                 i = m[8];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    return {(e * i - f * h) / det,
            (c * h - b * i) / det,
            (b * f - c * e) / det,
            (f * g - d * i) / det,
            (a * i - c * g) / det,
            (c * d - a * f) / det,
            (d * h - e * g) / det,
            (b * g - a * h) / det,
            (a * e - b * d) / det};
}

// SMPTE RP 177: the RGB -> XYZ matrix whose columns are the primaries' XYZ, scaled so that
// RGB (1, 1, 1) is the white with Y = 1.
Mat3 rgb_to_xyz(const std::array<double, 8>& c) {
    const Mat3 p = {c[0] / c[1],
                    c[2] / c[3],
                    c[4] / c[5],
                    1.0,
                    1.0,
                    1.0,
                    (1 - c[0] - c[1]) / c[1],
                    (1 - c[2] - c[3]) / c[3],
                    (1 - c[4] - c[5]) / c[5]};
    const double wx = c[6] / c[7];
    const double wz = (1 - c[6] - c[7]) / c[7];
    const Mat3 inv = invert(p);
    const double s[3] = {inv[0] * wx + inv[1] + inv[2] * wz,
                         inv[3] * wx + inv[4] + inv[5] * wz,
                         inv[6] * wx + inv[7] + inv[8] * wz};
    Mat3 m = p;
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) {
            m[static_cast<size_t>(3 * r + k)] *= s[k];
        }
    }
    return m;
}

}  // namespace

std::array<double, 9> rec709_to(DisplayPrimaries p) {
    if (p == DisplayPrimaries::kRec709) {
        return {1, 0, 0, 0, 1, 0, 0, 0, 1};
    }
    return multiply(invert(rgb_to_xyz(chromaticities(p))),
                    rgb_to_xyz(chromaticities(DisplayPrimaries::kRec709)));
}

void describe_encoding(const DisplayParams& display, Metadata* meta) {
    const std::array<double, 8> c = chromaticities(display.primaries);
    std::ostringstream os;
    for (size_t i = 0; i < c.size(); ++i) {
        os << (i > 0 ? " " : "") << c[i];
    }
    meta->set(kMetaPrimaries, os.str());
    // ITU-T H.273 ColourPrimaries: 1 BT.709, 12 SMPTE EG 432-1 (P3-D65), 9 BT.2020.
    const int primaries = display.primaries == DisplayPrimaries::kRec709      ? 1
                          : display.primaries == DisplayPrimaries::kDisplayP3 ? 12
                                                                              : 9;
    // TransferCharacteristics: 13 IEC 61966-2-1, 16 ST 2084 (PQ), 18 ARIB STD-B67 (HLG),
    // 8 linear, 4 gamma 2.2, 5 gamma 2.8; none for other gammas.
    int transfer = 0;
    switch (display.transfer) {
        case TransferFunction::kSrgb:
            transfer = 13;
            break;
        case TransferFunction::kPq:
            transfer = 16;
            break;
        case TransferFunction::kHlg:
            transfer = 18;
            break;
        case TransferFunction::kLinear:
            transfer = 8;
            break;
        case TransferFunction::kGamma:
            transfer = display.gamma == 2.2 ? 4 : display.gamma == 2.8 ? 5 : 0;
            break;
    }
    if (transfer == 0) {
        meta->erase(kMetaCicp);
        return;
    }
    meta->set(kMetaCicp, std::to_string(primaries) + " " + std::to_string(transfer) + " 0 1");
}

std::string InputFaults::to_string() const {
    std::ostringstream os;
    const char* sep = "";
    auto pixels = [](size_t n) { return n == 1 ? " pixel" : " pixels"; };
    if (clamped_pixels > 0) {
        os << clamped_pixels << " +inf" << pixels(clamped_pixels) << " clamped to " << clamped_to;
        sep = ", ";
    }
    if (nonfinite_pixels > 0) {
        os << sep << nonfinite_pixels << " NaN/-inf" << pixels(nonfinite_pixels)
           << " replaced by 0";
        sep = ", ";
    }
    if (negative_pixels > 0) {
        os << sep << negative_pixels << " negative" << pixels(negative_pixels) << " replaced by 0";
    }
    return total() == 0 ? std::string("no bad pixels") : os.str();
}

std::ostream& operator<<(std::ostream& os, const InputFaults& f) {
    return os << f.to_string();
}

double LogHistogram::total() const {
    double t = 0.0;
    for (double c : counts) {
        t += c;
    }
    return t;
}

namespace detail {

namespace {

int colour_channels(const Image& image) {
    return std::min(image.channels(), 3);
}

}  // namespace

InputFaults scan_faults(const Image& image) {
    const int nc = image.channels();
    const int cc = colour_channels(image);
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, image.height()),
        InputFaults{},
        [&](const tbb::blocked_range<int>& r, InputFaults acc) {
            for (int y = r.begin(); y < r.end(); ++y) {
                const float* p = image.row(y);
                for (int x = 0; x < image.width(); ++x, p += nc) {
                    count_pixel_faults(p, cc, &acc);
                }
            }
            return acc;
        },
        [](InputFaults a, const InputFaults& b) {
            a.negative_pixels += b.negative_pixels;
            a.nonfinite_pixels += b.nonfinite_pixels;
            a.clamped_pixels += b.clamped_pixels;
            return a;
        });
}

float max_finite_colour(const Image& image) {
    const int nc = image.channels();
    const int cc = colour_channels(image);
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, image.height()),
        0.0f,
        [&](const tbb::blocked_range<int>& r, float m) {
            for (int y = r.begin(); y < r.end(); ++y) {
                const float* p = image.row(y);
                for (int x = 0; x < image.width(); ++x, p += nc) {
                    for (int c = 0; c < cc; ++c) {
                        // NaN and +inf fail the comparison with the largest float.
                        if (p[c] > m && p[c] <= std::numeric_limits<float>::max()) {
                            m = p[c];
                        }
                    }
                }
            }
            return m;
        },
        [](float a, float b) { return std::max(a, b); });
}

Image sanitized_copy(const Image& image, float inf_value) {
    Image out = image;
    sanitize_in_place(&out, inf_value);
    return out;
}

void sanitize_row(float* p, int w, int nc, float inf_value) {
    const int cc = std::min(nc, 3);
    for (int x = 0; x < w; ++x, p += nc) {
        for (int c = 0; c < cc; ++c) {
            if (p[c] == std::numeric_limits<float>::infinity()) {
                p[c] = inf_value;
            } else if (!std::isfinite(p[c]) || p[c] < 0.0f) {
                p[c] = 0.0f;
            }
        }
    }
}

void sanitize_in_place(Image* image, float inf_value) {
    Image& out = *image;
    tbb::parallel_for(tbb::blocked_range<int>(0, out.height()),
                      [&](const tbb::blocked_range<int>& r) {
                          for (int y = r.begin(); y < r.end(); ++y) {
                              sanitize_row(out.row(y), out.width(), out.channels(), inf_value);
                          }
                      });
}

Encoder::Encoder(const DisplayParams& display) : display_(display) {
    linear_ = display.transfer == TransferFunction::kLinear;
    if (!linear_) {
        table_.build(-20, 0, [&](double v) { return encode_display(v, display_); });
    }
    convert_ = display.primaries != DisplayPrimaries::kRec709;
    const std::array<double, 9> m = rec709_to(display.primaries);
    for (size_t i = 0; i < m.size(); ++i) {
        m_[i] = static_cast<float>(m[i]);
    }
    hlg_ = display.transfer == TransferFunction::kHlg;
    if (hlg_) {
        // Per pixel: F_c = L_W (b + s v_c); E_S,c = F_c / L_W (Y_D / L_W)^((1 - γ) / γ), the
        // luminance Y_D with the target primaries' weights (the Y row of their RGB -> XYZ
        // matrix: the Y row of Rec.709's times the inverse conversion).
        const double lw = display.peak_luminance;
        const double gamma = hlg_system_gamma(lw);
        hlg_black_ = static_cast<float>(display.black_luminance / lw);
        hlg_span_ = static_cast<float>((display.peak_luminance - display.black_luminance) / lw);
        hlg_exp_ = static_cast<float>((1.0 - gamma) / gamma);
        const double y709[3] = {0.2126390059, 0.7151686788, 0.0721923154};
        // Y weights of the target RGB: y709 · M^-1, M = rec709_to(primaries).
        const Mat3 inv = invert(m);
        for (int k = 0; k < 3; ++k) {
            y_[static_cast<size_t>(k)] =
                static_cast<float>(y709[0] * inv[k] + y709[1] * inv[3 + k] + y709[2] * inv[6 + k]);
        }
        oetf_.build(-24, 0, [](double v) { return hlg_oetf(v); });
    }
}

float Encoder::tail(float v) const {
    return static_cast<float>(encode_display(v, display_));
}

float Encoder::oetf(float e) const {
    if (e >= 1.0f) {
        return 1.0f;
    }
    if (!(e > oetf_.lo())) {
        return e > 0.0f ? std::sqrt(3.0f * e) : 0.0f;  // BT.2100: sqrt(3E) below 1/12
    }
    return oetf_.in_range(e);
}

void Encoder::encode_rgb(float* r, float* g, float* b, float* out, int n) const {
    if (convert_) {
        const std::array<float, 9> m = m_;
        for (int x = 0; x < n; ++x) {
            const float r0 = r[x];
            const float g0 = g[x];
            const float b0 = b[x];
            r[x] = m[0] * r0 + m[1] * g0 + m[2] * b0;
            g[x] = m[3] * r0 + m[4] * g0 + m[5] * b0;
            b[x] = m[6] * r0 + m[7] * g0 + m[8] * b0;
        }
    }
    float* planes[3] = {r, g, b};
    if (linear_) {
        for (int c = 0; c < 3; ++c) {
            for (int x = 0; x < n; ++x) {
                out[3 * x + c] = std::clamp(planes[c][x], 0.0f, 1.0f);
            }
        }
        return;
    }
    if (hlg_) {
        for (int x = 0; x < n; ++x) {
            float rgb[3] = {r[x], g[x], b[x]};
            hlg_pixel(rgb, out + 3 * x);
        }
        return;
    }
    const float lo = table_.lo();
    for (int x = 0; x < n; ++x) {
        for (int c = 0; c < 3; ++c) {
            const float v = planes[c][x];
            out[3 * x + c] =
                v >= lo ? table_.in_range(std::min(v, 1.0f)) : (v > 0.0f ? tail(v) : 0.0f);
        }
    }
}

void Encoder::hlg_pixel(const float* rgb, float* out) const {
    float f[3];
    for (int c = 0; c < 3; ++c) {
        f[c] = hlg_black_ + hlg_span_ * std::clamp(rgb[c], 0.0f, 1.0f);  // F_c / L_W
    }
    const float yd = std::max(y_[0] * f[0] + y_[1] * f[1] + y_[2] * f[2], 1e-12f);
    const float k = std::pow(yd, hlg_exp_);
    for (int c = 0; c < 3; ++c) {
        out[c] = oetf(std::min(1.0f, f[c] * k));
    }
}

void Encoder::encode_pixel(const float* rgb, float* out) const {
    float v[3] = {rgb[0], rgb[1], rgb[2]};
    if (convert_) {
        const std::array<float, 9>& m = m_;
        v[0] = m[0] * rgb[0] + m[1] * rgb[1] + m[2] * rgb[2];
        v[1] = m[3] * rgb[0] + m[4] * rgb[1] + m[5] * rgb[2];
        v[2] = m[6] * rgb[0] + m[7] * rgb[1] + m[8] * rgb[2];
    }
    if (hlg_) {
        hlg_pixel(v, out);
        return;
    }
    for (int c = 0; c < 3; ++c) {
        out[c] = (*this)(v[c]);
    }
}

LogHistogram log_histogram(const std::vector<float>& values, int bins) {
    LogHistogram h;
    h.counts.assign(static_cast<size_t>(bins), 0.0);
    float lo = 0.0f;
    float hi = 0.0f;
    bool any = false;
    for (float v : values) {
        if (v > 0.0f) {
            lo = any ? std::min(lo, v) : v;
            hi = any ? std::max(hi, v) : v;
            any = true;
        }
    }
    if (!any) {
        return h;
    }
    h.log_min = std::log(static_cast<double>(lo));
    h.log_max = std::log(static_cast<double>(hi) * 1.01);  // the maximum falls inside
    if (h.log_max - h.log_min < 1e-6) {
        h.log_min -= 0.5;
        h.log_max += 0.5;
    }
    const double inv = bins / (h.log_max - h.log_min);
    for (float v : values) {
        if (v > 0.0f) {
            int i = static_cast<int>((std::log(static_cast<double>(v)) - h.log_min) * inv);
            h.counts[static_cast<size_t>(std::clamp(i, 0, bins - 1))] += 1.0;
        }
    }
    return h;
}

std::vector<float> subsample_luminance(const Image& image, size_t max_samples) {
    const size_t n = image.pixel_count();
    const int nc = image.channels();
    size_t step = std::max<size_t>(1, (n + max_samples - 1) / std::max<size_t>(1, max_samples));
    std::vector<float> out;
    out.reserve(n / step + 1);
    const float* d = image.data().data();
    for (size_t i = 0; i < n; i += step) {
        const float* p = d + i * nc;
        float y = nc >= 3 ? luma(p) : p[0];
        if (y > 0.0f) {
            out.push_back(y);
        }
    }
    return out;
}

}  // namespace detail
}  // namespace hdr::tonemap
