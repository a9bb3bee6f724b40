// SPDX-License-Identifier: MIT
#include "hdr/merge/linear_merge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/parallel_impl.h"

namespace hdr::merge {
namespace {

bool positive(double v) {
    return std::isfinite(v) && v > 0;
}

}  // namespace

Result<void> LinearMergeParams::validate() const {
    if (!positive(noise.full_well)) {
        return make_error(ErrorCode::kInvalidArgument, "", "noise.full_well must be > 0");
    }
    if (!(std::isfinite(noise.read_noise) && noise.read_noise >= 0)) {
        return make_error(ErrorCode::kInvalidArgument, "", "noise.read_noise must be >= 0");
    }
    if (threads < 0) {
        return make_error(ErrorCode::kInvalidArgument, "", "threads must be >= 0");
    }
    return {};
}

std::string LinearMergeReport::to_string() const {
    std::ostringstream s;
    s << pixels << " pixels, " << clipped_samples
      << " samples clipped in every frame (shortest frame's value, a lower bound), radiance "
      << min_radiance << " to " << max_radiance;
    return s.str();
}

Result<LinearMergeResult> merge_linear(std::span<const LinearFrame> frames,
                                       const LinearMergeParams& params,
                                       const ProgressFn& progress) {
    HDR_RETURN_IF_ERROR(params.validate());
    if (frames.empty()) {
        return make_error(ErrorCode::kInvalidData, "", "no frames to merge");
    }
    for (size_t k = 0; k < frames.size(); ++k) {
        const LinearFrame& f = frames[k];
        const std::string where = "frame " + std::to_string(k);
        if (f.values == nullptr || f.values->data.empty()) {
            return make_error(ErrorCode::kInvalidData, where, "no values");
        }
        const CodeImage& a = *f.values;
        const CodeImage& b = *frames[0].values;
        if (a.width != b.width || a.height != b.height || a.channels != b.channels) {
            return make_error(ErrorCode::kInvalidData,
                              where,
                              std::to_string(a.width) + "x" + std::to_string(a.height) + "x" +
                                  std::to_string(a.channels) + ", not " + std::to_string(b.width) +
                                  "x" + std::to_string(b.height) + "x" +
                                  std::to_string(b.channels) + " as frame 0");
        }
        if (a.data.size() != a.pixel_count() * static_cast<size_t>(a.channels)) {
            return make_error(ErrorCode::kInvalidData, where, "value count does not match W·H·C");
        }
        if (!f.clipped.empty() && f.clipped.size() != a.data.size()) {
            return make_error(ErrorCode::kInvalidData,
                              where,
                              "clipped mask has " + std::to_string(f.clipped.size()) +
                                  " values, not one per sample (" + std::to_string(a.data.size()) +
                                  ")");
        }
        if (!positive(f.exposure) || !positive(f.gain)) {
            return make_error(
                ErrorCode::kInvalidData, where, "exposure value and gain must be finite and > 0");
        }
    }
    const int width = frames[0].values->width;
    const int height = frames[0].values->height;
    const int nc = frames[0].values->channels;
    const size_t nf = frames.size();

    // Per frame: code -> x, 1/e, and the two variance coefficients of (L1) in x units.
    struct FrameConst {
        double to_x, inv_e, e, shot, read;
    };

    std::vector<FrameConst> fc(nf);
    size_t shortest = 0;
    for (size_t k = 0; k < nf; ++k) {
        const LinearFrame& f = frames[k];
        const double g = f.gain;
        const double w = params.noise.full_well;
        fc[k] = {1.0 / ((1 << f.values->bits) - 1),
                 1.0 / f.exposure,
                 f.exposure,
                 g / w,
                 (params.noise.read_noise * g / w) * (params.noise.read_noise * g / w)};
        if (f.exposure < frames[shortest].exposure) {
            shortest = k;
        }
    }
    LinearMergeResult result;
    result.radiance = Image(width, height, nc);
    std::mutex mutex;
    size_t clipped_total = 0;
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    int rows_done = 0;
    const int tile_rows = std::max(1, 65536 / std::max(1, width * nc / 3));
    const int tiles = (height + tile_rows - 1) / tile_rows;
    hdr::detail::run_in_arena(params.threads, [&] {
        tbb::parallel_for(0, tiles, [&](int t) {
            const int y0 = t * tile_rows;
            const int y1 = std::min(height, y0 + tile_rows);
            size_t clipped = 0;
            double tlo = std::numeric_limits<double>::infinity();
            double thi = -tlo;
            for (int y = y0; y < y1; ++y) {
                float* out = result.radiance.row(y);
                const size_t base = static_cast<size_t>(y) * width * nc;
                for (size_t i = 0; i < static_cast<size_t>(width) * nc; ++i) {
                    const size_t s = base + i;
                    // Pass 1: variance at the observation; pass 2 at the estimate (L1).
                    double sum = 0;
                    double wsum = 0;
                    for (size_t k = 0; k < nf; ++k) {
                        if (!frames[k].clipped.empty() && frames[k].clipped[s]) {
                            continue;
                        }
                        const double x = frames[k].values->data[s] * fc[k].to_x;
                        const double var = std::max(x, 0.0) * fc[k].shot + fc[k].read;
                        const double w = fc[k].e * fc[k].e / std::max(var, 1e-30);
                        sum += w * x * fc[k].inv_e;
                        wsum += w;
                    }
                    double L;
                    if (wsum <= 0) {
                        L = frames[shortest].values->data[s] * fc[shortest].to_x *
                            fc[shortest].inv_e;
                        ++clipped;
                    } else {
                        L = sum / wsum;
                        if (params.reestimate) {
                            sum = 0;
                            wsum = 0;
                            for (size_t k = 0; k < nf; ++k) {
                                if (!frames[k].clipped.empty() && frames[k].clipped[s]) {
                                    continue;
                                }
                                const double x = frames[k].values->data[s] * fc[k].to_x;
                                const double X = std::max(L, 0.0) * fc[k].e;
                                const double var = X * fc[k].shot + fc[k].read;
                                const double w = fc[k].e * fc[k].e / std::max(var, 1e-30);
                                sum += w * x * fc[k].inv_e;
                                wsum += w;
                            }
                            L = sum / wsum;
                        }
                    }
                    out[i] = static_cast<float>(L);
                    tlo = std::min(tlo, L);
                    thi = std::max(thi, L);
                }
            }
            std::lock_guard<std::mutex> lock(mutex);
            clipped_total += clipped;
            lo = std::min(lo, tlo);
            hi = std::max(hi, thi);
            rows_done += y1 - y0;
            if (progress) {
                progress(static_cast<double>(rows_done) / height);
            }
        });
    });
    result.report.pixels = static_cast<size_t>(width) * height;
    result.report.clipped_samples = clipped_total;
    result.report.min_radiance = lo;
    result.report.max_radiance = hi;
    return result;
}

}  // namespace hdr::merge
