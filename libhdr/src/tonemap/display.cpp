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
    if (transfer == TransferFunction::kGamma && !(gamma >= 0.2 && gamma <= 10.0)) {
        std::ostringstream os;
        os << "gamma " << gamma << " is outside [0.2, 10]";
        return make_error(ErrorCode::kInvalidArgument, "", os.str());
    }
    return {};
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
    }
    return v;
}

double decode_display(double e, const DisplayParams& display) {
    e = std::clamp(e, 0.0, 1.0);
    switch (display.transfer) {
        case TransferFunction::kLinear:
            return e;
        case TransferFunction::kGamma:
            return std::pow(e, display.gamma);
        case TransferFunction::kSrgb:
            return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
    }
    return e;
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

void sanitize_in_place(Image* image, float inf_value) {
    Image& out = *image;
    const int nc = out.channels();
    const int cc = colour_channels(out);
    tbb::parallel_for(tbb::blocked_range<int>(0, out.height()),
                      [&](const tbb::blocked_range<int>& r) {
                          for (int y = r.begin(); y < r.end(); ++y) {
                              float* p = out.row(y);
                              for (int x = 0; x < out.width(); ++x, p += nc) {
                                  for (int c = 0; c < cc; ++c) {
                                      if (p[c] == std::numeric_limits<float>::infinity()) {
                                          p[c] = inf_value;
                                      } else if (!std::isfinite(p[c]) || p[c] < 0.0f) {
                                          p[c] = 0.0f;
                                      }
                                  }
                              }
                          }
                      });
}

Encoder::Encoder(const DisplayParams& display) : display_(display) {
    linear_ = display.transfer == TransferFunction::kLinear;
    if (!linear_) {
        table_.build(-20, 0, [&](double v) { return encode_display(v, display_); });
    }
}

float Encoder::tail(float v) const {
    return static_cast<float>(encode_display(v, display_));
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
