// SPDX-License-Identifier: MIT
#include "hdr/tonemap/linear.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "tonemap/tonemap_impl.h"

namespace hdr::tonemap {

Result<void> LinearParams::validate() const {
    std::ostringstream os;
    if (mode == LinearMode::kLowerRange && !(range_fraction > 0.0 && range_fraction <= 1.0)) {
        os << "range fraction " << range_fraction << " is outside (0, 1]";
    } else if (mode == LinearMode::kPercentile && !(percentile > 0.0 && percentile <= 100.0)) {
        os << "percentile " << percentile << " is outside (0, 100]";
    } else if (!(std::abs(exposure_stops) <= 64.0)) {
        os << "exposure " << exposure_stops << " stops is outside [-64, 64]";
    } else if (threads < 0) {
        os << "threads " << threads << " is negative";
    } else {
        return display.validate();
    }
    return make_error(ErrorCode::kInvalidArgument, "", os.str());
}

namespace {

float pixel_luminance(const float* p, int nc) {
    return nc >= 3 ? detail::luma(p) : p[0];
}

// Nearest-rank percentile of the luminance of all pixels. nth_element on a copy of the
// luminances: O(n), and exact (a histogram would quantise the white point).
double luminance_percentile(const Image& im, double p) {
    const size_t n = im.pixel_count();
    std::vector<float> lum(n);
    const int nc = im.channels();
    const float* d = im.data().data();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
            lum[i] = pixel_luminance(d + i * nc, nc);
        }
    });
    size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
    rank = std::clamp<size_t>(rank, 1, n) - 1;
    std::nth_element(lum.begin(), lum.begin() + static_cast<std::ptrdiff_t>(rank), lum.end());
    return lum[rank];
}

// M: the largest colour channel value (alpha left out).
float max_channel(const Image& im) {
    const int nc = im.channels();
    const int cc = std::min(nc, 3);
    return tbb::parallel_reduce(
        tbb::blocked_range<int>(0, im.height()),
        0.0f,
        [&](const tbb::blocked_range<int>& r, float m) {
            for (int y = r.begin(); y < r.end(); ++y) {
                const float* p = im.row(y);
                for (int x = 0; x < im.width(); ++x, p += nc) {
                    for (int c = 0; c < cc; ++c) {
                        m = std::max(m, p[c]);
                    }
                }
            }
            return m;
        },
        [](float a, float b) { return std::max(a, b); });
}

// W, the value mapped to display white (see linear.h), for the largest channel value M.
double white_point(const Image& im, const LinearParams& params, double max_value) {
    switch (params.mode) {
        case LinearMode::kWholeRange:
            return max_value;
        case LinearMode::kLowerRange:
            return params.range_fraction * max_value;
        case LinearMode::kPercentile:
            return luminance_percentile(im, params.percentile);
        case LinearMode::kExposure:
            return 1.0;
    }
    return 0.0;
}

// The mapping v = min(1, scale Y) at the histogram's bin centres.
std::vector<CurvePoint> curve_at_bins(const LogHistogram& histogram, double scale) {
    std::vector<CurvePoint> curve;
    const double dbw = histogram.bin_width();
    for (size_t i = 0; i < histogram.counts.size(); ++i) {
        double w = std::exp(histogram.log_min + (static_cast<double>(i) + 0.5) * dbw);
        double v = std::min(1.0, w * scale);
        curve.push_back({w, v, v});
    }
    return curve;
}

// The per-pixel pass: v = s · pixel, fitted into the gamut and encoded into `out` (1 channel
// for grey input, else 3). Returns how many pixels exceeded 1.
size_t map_pixels(const Image& im, float s, const detail::Encoder& encode, float* out_base) {
    const int nc = im.channels();
    const int oc = nc == 1 ? 1 : 3;
    std::atomic<size_t> clipped{0};
    tbb::parallel_for(tbb::blocked_range<int>(0, im.height()),
                      [&](const tbb::blocked_range<int>& r) {
                          size_t local_clipped = 0;
                          for (int y = r.begin(); y < r.end(); ++y) {
                              const float* p = im.row(y);
                              float* o = out_base + static_cast<size_t>(y) * im.width() * oc;
                              for (int x = 0; x < im.width(); ++x, p += nc, o += oc) {
                                  if (oc == 1) {
                                      float v = p[0] * s;
                                      local_clipped += v > 1.0f;
                                      o[0] = encode(v);
                                      continue;
                                  }
                                  float rgb[3] = {p[0] * s, p[1] * s, p[2] * s};
                                  local_clipped += detail::fit_gamut(rgb, detail::luma(rgb));
                                  o[0] = encode(rgb[0]);
                                  o[1] = encode(rgb[1]);
                                  o[2] = encode(rgb[2]);
                              }
                          }
                          clipped += local_clipped;
                      });
    return clipped.load();
}

// `owned` non-null: the caller gave up `input` (== *owned), so its buffer may be sanitised in
// place and reused for the output (each output pixel depends only on the same input pixel
// once the white point has been found).
Result<LinearResult> tonemap_linear_impl(const Image& input,
                                         Image* owned,
                                         const LinearParams& params) {
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(detail::check_operator_input(input));
    LinearResult result;
    LinearReport& rep = result.report;
    detail::run_in_arena(params.threads, [&] {
        rep.faults = detail::scan_faults(input);
        Image clean;
        const Image& im = detail::sanitised_input(input, owned, &rep.faults, &clean);
        rep.max_value = max_channel(im);
        rep.white = white_point(im, params, rep.max_value);
        rep.scale = rep.white > 0.0 ? std::exp2(params.exposure_stops) / rep.white : 0.0;
        rep.histogram = detail::log_histogram(detail::subsample_luminance(im, 1 << 18), 100);
        rep.curve = curve_at_bins(rep.histogram, rep.scale);
        detail::OutputImage out(im, owned, input.channels() == 1 ? 1 : 3);
        const detail::Encoder encode(params.display);
        rep.clipped_pixels = map_pixels(im, static_cast<float>(rep.scale), encode, out.data());
        result.image = out.take();
    });
    return result;
}

}  // namespace

Result<LinearResult> tonemap_linear(const Image& input, const LinearParams& params) {
    return tonemap_linear_impl(input, nullptr, params);
}

Result<LinearResult> tonemap_linear(Image&& input, const LinearParams& params) {
    Image own = std::move(input);
    return tonemap_linear_impl(own, &own, params);
}

}  // namespace hdr::tonemap
