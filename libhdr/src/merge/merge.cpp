// SPDX-License-Identifier: MIT
#include "hdr/merge/merge.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/parallel_impl.h"
#include "merge/curve_impl.h"
#include "merge/merge_impl.h"

namespace hdr::merge {
namespace {

using detail::g_at;
using response::ResponseCurve;

/// One lookup-table entry: the weight and the weighted estimate of one code value in one
/// frame and channel. Interleaved so that one sample costs one cache line at most.
struct WeightedEstimate {
    float w;
    float v;  ///< w·f⁻¹(z)/Δt (arithmetic) or w·(g(z) − ln Δt) (log)
};

bool is_power_of_two(int n) {
    return n > 0 && (n & (n - 1)) == 0;
}

/// The frames agree in size, channels and depth, and their exposure values are positive,
/// finite and not all equal (errors are kInvalidData naming the frame).
Result<void> check_frames(std::span<const CodeView> frames, std::span<const double> exposures) {
    if (frames.size() < 2) {
        return make_error(
            ErrorCode::kInvalidData,
            "",
            "merging needs at least two exposures, got " + std::to_string(frames.size()));
    }
    const CodeView& f0 = frames[0];
    if (f0.width <= 0 || f0.height <= 0 || (f0.channels != 1 && f0.channels != 3) ||
        (f0.bits != 8 && f0.bits != 16) || (f0.codes8 == nullptr) == (f0.codes16 == nullptr) ||
        (f0.codes8 != nullptr && f0.bits != 8)) {
        return make_error(
            ErrorCode::kInvalidData, "frame 0", "not a valid 1- or 3-channel 8/16-bit image");
    }
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeView& f = frames[k];
        const std::string name = "frame " + std::to_string(k);
        if (f.width != f0.width || f.height != f0.height) {
            return make_error(ErrorCode::kInvalidData,
                              name,
                              "size " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                                  " differs from frame 0's " + std::to_string(f0.width) + "x" +
                                  std::to_string(f0.height));
        }
        if (f.channels != f0.channels) {
            return make_error(ErrorCode::kInvalidData,
                              name,
                              std::to_string(f.channels) + " channels, frame 0 has " +
                                  std::to_string(f0.channels));
        }
        if (f.bits != f0.bits) {
            return make_error(
                ErrorCode::kInvalidData,
                name,
                std::to_string(f.bits) + "-bit, frame 0 is " + std::to_string(f0.bits) + "-bit");
        }
        if ((f.codes8 == nullptr) == (f.codes16 == nullptr) ||
            (f.codes8 != nullptr && f.bits != 8)) {
            return make_error(ErrorCode::kInvalidData,
                              name,
                              "a view needs exactly one of codes8 (8-bit) and codes16");
        }
        if (f.size != f.pixel_count() * f.channels) {
            return make_error(ErrorCode::kInvalidData,
                              name,
                              "pixel buffer has the wrong size: " + std::to_string(f.size) +
                                  " values, not " + std::to_string(f.width) + "x" +
                                  std::to_string(f.height) + "x" + std::to_string(f.channels));
        }
        if (!(exposures[k] > 0.0) || !std::isfinite(exposures[k])) {
            return make_error(
                ErrorCode::kInvalidData, name, "exposure value must be positive and finite");
        }
    }
    // Frames may share an exposure value (they average noise); all equal leaves no range.
    const auto [lo, hi] = std::minmax_element(exposures.begin(), exposures.end());
    if (*lo == *hi) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          "all " + std::to_string(frames.size()) +
                              " frames have the same exposure value: merging needs at least "
                              "two different exposures");
    }
    return {};
}

/// One shift per frame (or none), each smaller than the frame (kInvalidArgument).
Result<void> check_shifts(std::span<const Shift> shifts, std::span<const CodeView> frames) {
    if (shifts.empty()) {
        return {};
    }
    if (shifts.size() != frames.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(shifts.size()) + " shifts for " +
                              std::to_string(frames.size()) + " frames");
    }
    for (size_t k = 0; k < frames.size(); ++k) {
        if (std::abs(shifts[k].dx) >= frames[0].width ||
            std::abs(shifts[k].dy) >= frames[0].height) {
            return make_error(ErrorCode::kInvalidArgument,
                              "frame " + std::to_string(k),
                              "shift is larger than the frame");
        }
    }
    return {};
}

/// One weight map per frame (or none), each the frames' size with 1 or `channels` channels
/// and finite, non-negative values (kInvalidArgument naming the frame).
Result<void> check_frame_weights(std::span<const Image> weights, std::span<const CodeView> frames) {
    if (weights.empty()) {
        return {};
    }
    if (weights.size() != frames.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          std::to_string(weights.size()) + " frame weight maps for " +
                              std::to_string(frames.size()) + " frames");
    }
    for (size_t k = 0; k < frames.size(); ++k) {
        const Image& w = weights[k];
        const std::string name = "frame " + std::to_string(k) + " weights";
        if (w.width() != frames[0].width || w.height() != frames[0].height ||
            (w.channels() != 1 && w.channels() != frames[0].channels)) {
            return make_error(ErrorCode::kInvalidArgument,
                              name,
                              w.to_string() +
                                  " does not match the frames' size, or has neither "
                                  "1 nor the frames' channel count");
        }
        for (float v : w.data()) {
            if (!(v >= 0.0f) || !std::isfinite(v)) {
                return make_error(
                    ErrorCode::kInvalidArgument, name, "weights must be finite and >= 0");
            }
        }
    }
    return {};
}

/// The per-frame lookup tables of merge.h's "Implementation": for frame k, channel c and code
/// z, at index (k·channels + c)·levels + z, the weight and weighted estimate of D&M eq. (6)
/// and the unweighted estimate f⁻¹(z)/Δt_k for the fallback of pixels no frame exposes well.
struct FrameTables {
    size_t levels = 0;
    std::vector<WeightedEstimate> lut;
    std::vector<float> estimate;
};

FrameTables build_tables(std::span<const double> exposures,
                         const ResponseCurve& response,
                         const MergeParams& params,
                         int channels,
                         int levels) {
    const bool log_mean = params.mean == MergeMean::kLog;
    const std::vector<double> wt = response::weight_table(params.weighting, levels);
    const double w_peak = *std::max_element(wt.begin(), wt.end());
    FrameTables t;
    t.levels = static_cast<size_t>(levels);
    t.lut.resize(exposures.size() * channels * t.levels);
    t.estimate.resize(t.lut.size());
    const double dt_max = *std::max_element(exposures.begin(), exposures.end());
    // With exposure weights a long frame's nearly clipped code would outweigh a well-exposed
    // short frame (ratios of 2^10 are common) although the shoulder of the response and the
    // clipping of noisy values bias it low: such codes get weight 0 (see saturation_cutoff).
    const double top_cutoff = params.weight_by_exposure ? params.saturation_cutoff * (levels - 1)
                                                        : std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < exposures.size(); ++k) {
        const double ln_dt = std::log(exposures[k]);
        // Photon-noise-optimal frame weight (see MergeParams::weight_by_exposure).
        const double frame_w = params.weight_by_exposure ? exposures[k] / dt_max : 1.0;
        for (int c = 0; c < channels; ++c) {
            // Grey frames use the response's first channel.
            const std::vector<double>& g = response.g[static_cast<size_t>(c)];
            const size_t base = (k * channels + c) * t.levels;
            for (int z = 0; z < levels; ++z) {
                // Weights scaled to a peak of 1 so the confidence map reads in "frames"; the
                // scale cancels in the quotient.
                const double w =
                    z >= top_cutoff ? 0.0 : frame_w * wt[static_cast<size_t>(z)] / w_peak;
                const double ln_e = g_at(g, z, levels) - ln_dt;
                const double v = log_mean ? w * ln_e : w * std::exp(ln_e);
                t.lut[base + z] = {static_cast<float>(w), static_cast<float>(v)};
                t.estimate[base + z] = static_cast<float>(std::exp(ln_e));
            }
        }
    }
    return t;
}

/// What the rows of one tile add to the MergeReport.
struct TileStats {
    size_t clipped = 0;
    size_t black = 0;
    float min = std::numeric_limits<float>::infinity();
    float max = -std::numeric_limits<float>::infinity();

    void add(const TileStats& o) {
        clipped += o.clipped;
        black += o.black;
        min = std::min(min, o.min);
        max = std::max(max, o.max);
    }
};

/// The per-pixel pass of the merge, one row at a time: the sums of D&M eq. (6) over the
/// frames, then the quotient or, where no frame exposes a channel well, the fallback.
class RowMerger {
public:
    RowMerger(std::span<const CodeView> frames,
              std::span<const double> exposures,
              std::vector<Shift> shifts,
              std::span<const Image> frame_weights,
              const FrameTables& tables,
              bool log_mean)
        : frames_(frames),
          shifts_(std::move(shifts)),
          frame_weights_(frame_weights),
          tables_(tables),
          by_exposure_(frames.size()),
          width_(frames[0].width),
          height_(frames[0].height),
          nc_(frames[0].channels),
          levels_(frames[0].levels()),
          log_mean_(log_mean) {
        shifts_.resize(frames.size());
        // Frames from shortest to longest exposure, for the fallback.
        std::iota(by_exposure_.begin(), by_exposure_.end(), 0);
        std::sort(by_exposure_.begin(), by_exposure_.end(), [&](int a, int b) {
            return exposures[static_cast<size_t>(a)] < exposures[static_cast<size_t>(b)];
        });
    }

    size_t row_length() const { return static_cast<size_t>(width_) * nc_; }

    /// acc[x·nc + c] = (Σ_k w_k, Σ_k w_k·estimate_k) over the frames that cover (x, y): two
    /// table reads and two adds per sample. acc has row_length() entries.
    void accumulate(int y, std::vector<WeightedEstimate>& acc) const {
        std::fill(acc.begin(), acc.end(), WeightedEstimate{0.0f, 0.0f});
        const size_t table_size = tables_.levels;
        for (size_t k = 0; k < frames_.size(); ++k) {
            const Shift s = shifts_[k];
            const int sy = y - s.dy;
            if (sy < 0 || sy >= height_) {
                continue;
            }
            const int x0 = std::max(0, s.dx);
            const int x1 = std::min(width_, width_ + s.dx);
            const size_t first = (static_cast<size_t>(sy) * width_ + (x0 - s.dx)) * nc_;
            WeightedEstimate* dst = acc.data() + static_cast<size_t>(x0) * nc_;
            const size_t n = static_cast<size_t>(x1 - x0) * nc_;
            const WeightedEstimate* t0 = tables_.lut.data() + k * nc_ * table_size;
            const CodeView& f = frames_[k];
            if (!frame_weights_.empty()) {
                if (f.codes8) {
                    accumulate_weighted(k, y, x0, f.codes8 + first, dst, n, t0);
                } else {
                    accumulate_weighted(k, y, x0, f.codes16 + first, dst, n, t0);
                }
                continue;
            }
            if (f.codes8) {
                add_row(f.codes8 + first, n, t0, table_size, dst);
            } else {
                add_row(f.codes16 + first, n, t0, table_size, dst);
            }
        }
    }

    /// Row y of the radiance map (and of the confidence map, when `conf` is not null) from
    /// its sums; counts clipped and black pixels and the value range into `stats`.
    void resolve(int y,
                 const std::vector<WeightedEstimate>& acc,
                 float* out,
                 float* conf,
                 TileStats& stats) const {
        for (int x = 0; x < width_; ++x) {
            bool px_clipped = false;
            bool px_black = false;
            for (int c = 0; c < nc_; ++c) {
                const size_t i = static_cast<size_t>(x) * nc_ + c;
                float l;
                if (acc[i].w > 0.0f) {
                    const float m = acc[i].v / acc[i].w;
                    l = log_mean_ ? std::exp(m) : m;
                } else {
                    l = fallback(x, y, c, px_clipped, px_black);
                }
                out[i] = l;
                stats.min = std::min(stats.min, l);
                stats.max = std::max(stats.max, l);
                if (conf) {
                    conf[i] = acc[i].w;
                }
            }
            stats.clipped += px_clipped;
            stats.black += px_black;
        }
    }

private:
    /// accumulate() for one frame with a weight map (MergeParams::frame_weights): each table
    /// entry scaled by the map's weight at the output pixel (1 channel) or sample.
    template <typename Code>
    void accumulate_weighted(size_t k,
                             int y,
                             int x0,
                             const Code* src,
                             WeightedEstimate* dst,
                             size_t n,
                             const WeightedEstimate* t0) const {
        const Image& wm = frame_weights_[k];
        const size_t table_size = tables_.levels;
        if (wm.channels() == 1) {
            const float* fw = wm.row(y) + x0;
            for (size_t i = 0; i < n; ++i) {
                const size_t c = i % static_cast<size_t>(nc_);
                const WeightedEstimate a = t0[c * table_size + src[i]];
                const float m = fw[i / static_cast<size_t>(nc_)];
                dst[i].w += m * a.w;
                dst[i].v += m * a.v;
            }
        } else {
            const float* fw = wm.row(y) + static_cast<size_t>(x0) * nc_;
            for (size_t i = 0; i < n; ++i) {
                const size_t c = i % static_cast<size_t>(nc_);
                const WeightedEstimate a = t0[c * table_size + src[i]];
                dst[i].w += fw[i] * a.w;
                dst[i].v += fw[i] * a.v;
            }
        }
    }

    /// dst[i] += table entry of src[i], for n codes of one frame's row (8- or 16-bit storage).
    template <typename Code>
    void add_row(const Code* src,
                 size_t n,
                 const WeightedEstimate* t0,
                 size_t table_size,
                 WeightedEstimate* dst) const {
        if (nc_ == 3) {
            const WeightedEstimate* t1 = t0 + table_size;
            const WeightedEstimate* t2 = t1 + table_size;
            for (size_t i = 0; i < n; i += 3) {
                const WeightedEstimate a = t0[src[i]];
                const WeightedEstimate b = t1[src[i + 1]];
                const WeightedEstimate c = t2[src[i + 2]];
                dst[i].w += a.w;
                dst[i].v += a.v;
                dst[i + 1].w += b.w;
                dst[i + 1].v += b.v;
                dst[i + 2].w += c.w;
                dst[i + 2].v += c.v;
            }
        } else {
            for (size_t i = 0; i < n; ++i) {
                const WeightedEstimate a = t0[src[i]];
                dst[i].w += a.w;
                dst[i].v += a.v;
            }
        }
    }

    /// The weight map of frame k at output (x, y), channel c (1 without maps).
    float frame_weight(size_t k, int x, int y, int c) const {
        if (frame_weights_.empty()) {
            return 1.0f;
        }
        const Image& wm = frame_weights_[k];
        return wm.at(x, y, wm.channels() == 1 ? 0 : c);
    }

    /// Channel c of (x, y) when no frame exposes it well: every covering frame is at code 0 or
    /// at the top code. Clipped in the shortest covering exposure means brighter than it can
    /// record: take its value (a lower bound); otherwise the pixel is black, take the
    /// longest's (an upper bound). Sets `clipped` or `black` accordingly.
    float fallback(int x, int y, int c, bool& clipped, bool& black) const {
        int shortest = -1;
        int longest = -1;
        // Frames whose weight map is 0 here (a ghost, no warped data, a clipped raw channel)
        // are skipped, unless every frame's is.
        for (const bool use_maps : {true, false}) {
            for (int k : by_exposure_) {
                const Shift s = shifts_[static_cast<size_t>(k)];
                const int sx = x - s.dx;
                const int sy = y - s.dy;
                if (sx < 0 || sx >= width_ || sy < 0 || sy >= height_ ||
                    (use_maps && frame_weight(static_cast<size_t>(k), x, y, c) <= 0.0f)) {
                    continue;
                }
                if (shortest < 0) {
                    shortest = k;
                }
                longest = k;
            }
            if (shortest >= 0 || frame_weights_.empty()) {
                break;
            }
        }
        if (shortest < 0) {
            // No frame covers the pixel (possible only when no shift is zero).
            black = true;
            return 0.0f;
        }
        auto code = [&](int k) {
            const Shift s = shifts_[static_cast<size_t>(k)];
            return frames_[static_cast<size_t>(k)].at(x - s.dx, y - s.dy, c);
        };
        // Upper half: clipped (or cut off, see saturation_cutoff).
        const bool top = code(shortest) > (levels_ - 1) / 2;
        const int pick = top ? shortest : longest;
        (top ? clipped : black) = true;
        return tables_
            .estimate[(static_cast<size_t>(pick) * nc_ + c) * tables_.levels + code(pick)];
    }

    std::span<const CodeView> frames_;
    std::vector<Shift> shifts_;
    std::span<const Image> frame_weights_;
    const FrameTables& tables_;
    std::vector<int> by_exposure_;
    int width_;
    int height_;
    int nc_;
    int levels_;
    bool log_mean_;
};

Result<void> check_inputs(std::span<const CodeView> frames,
                          std::span<const double> exposures,
                          const ResponseCurve& response,
                          const MergeParams& params) {
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(check_frames(frames, exposures));
    if (Result<void> fit = check_response(response, frames[0].bits); !fit.ok()) {
        return fit.error().with_context("response");
    }
    HDR_RETURN_IF_ERROR(check_shifts(params.shifts, frames));
    return check_frame_weights(params.frame_weights, frames);
}

}  // namespace

Result<void> detail::check_merge_inputs(std::span<const CodeImage> frames,
                                        std::span<const double> exposures,
                                        const ResponseCurve& response,
                                        const MergeParams& params) {
    std::vector<CodeView> views;
    views.reserve(frames.size());
    for (const CodeImage& f : frames) {
        views.push_back(CodeView::of(f));
    }
    return check_inputs(views, exposures, response, params);
}

Result<void> check_response(const ResponseCurve& response, int bits) {
    HDR_RETURN_IF_ERROR(response.validate());
    if (!is_power_of_two(response.levels) || response.levels > (1 << bits)) {
        return make_error(ErrorCode::kInvalidData,
                          "",
                          std::to_string(response.levels) + " levels do not fit " +
                              std::to_string(bits) + "-bit frames (" + std::to_string(1 << bits) +
                              " codes)");
    }
    return {};
}

std::vector<CodeImage> aligned_crops(std::span<const CodeImage> frames,
                                     std::span<const Shift> shifts) {
    HDR_CHECK(!frames.empty() && frames.size() == shifts.size());
    // aligned_k(x, y) = frame_k(x - dx, y - dy) is defined for x in [dx, W + dx).
    int x0 = 0;
    int y0 = 0;
    int x1 = frames[0].width;
    int y1 = frames[0].height;
    for (const Shift& s : shifts) {
        x0 = std::max(x0, s.dx);
        y0 = std::max(y0, s.dy);
        x1 = std::min(x1, frames[0].width + s.dx);
        y1 = std::min(y1, frames[0].height + s.dy);
    }
    HDR_CHECK(x1 > x0 && y1 > y0) << "shifts leave no common region";
    std::vector<CodeImage> out;
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeImage& f = frames[k];
        HDR_CHECK(f.width == frames[0].width && f.height == frames[0].height &&
                  f.channels == frames[0].channels);
        CodeImage c;
        c.width = x1 - x0;
        c.height = y1 - y0;
        c.channels = f.channels;
        c.bits = f.bits;
        c.data.reserve(c.pixel_count() * c.channels);
        for (int y = y0; y < y1; ++y) {
            const uint16_t* row = f.data.data() + (static_cast<size_t>(y - shifts[k].dy) * f.width +
                                                   (x0 - shifts[k].dx)) *
                                                      f.channels;
            c.data.insert(c.data.end(), row, row + static_cast<size_t>(c.width) * c.channels);
        }
        out.push_back(std::move(c));
    }
    return out;
}

Result<MergeMean> parse_merge_mean(const std::string& name) {
    if (name == "arithmetic") {
        return MergeMean::kArithmetic;
    }
    if (name == "log") {
        return MergeMean::kLog;
    }
    return make_error(
        ErrorCode::kInvalidArgument, "", "unknown mean '" + name + "' (valid: arithmetic, log)");
}

const char* to_string(MergeMean m) {
    return m == MergeMean::kArithmetic ? "arithmetic" : "log";
}

std::ostream& operator<<(std::ostream& os, const Shift& s) {
    return os << "(" << s.dx << ", " << s.dy << ")";
}

Result<void> MergeParams::validate() const {
    if (threads < 0) {
        return make_error(ErrorCode::kInvalidArgument, "", "threads must be >= 0");
    }
    if (!(saturation_cutoff > 0.5 && saturation_cutoff <= 1.0)) {
        return make_error(ErrorCode::kInvalidArgument, "", "saturation_cutoff must be in (0.5, 1]");
    }
    if (tile_rows < 0) {
        return make_error(ErrorCode::kInvalidArgument, "", "tile_rows must be >= 0");
    }
    return {};
}

std::string MergeReport::to_string() const {
    std::ostringstream s;
    s << pixels << " pixels, " << clipped_pixels << " clipped in every frame, " << black_pixels
      << " black in every frame, radiance " << min_radiance << " .. " << max_radiance;
    return s.str();
}

Result<MergeResult> merge_exposures(std::span<const CodeImage> frames,
                                    std::span<const double> exposures,
                                    const ResponseCurve& response,
                                    const MergeParams& params,
                                    const ProgressFn& progress) {
    std::vector<CodeView> views;
    views.reserve(frames.size());
    for (const CodeImage& f : frames) {
        views.push_back(CodeView::of(f));
    }
    return merge_exposures(std::span<const CodeView>(views), exposures, response, params, progress);
}

Result<MergeResult> merge_exposures(std::span<const CodeView> frames,
                                    std::span<const double> exposures,
                                    const ResponseCurve& response,
                                    const MergeParams& params,
                                    const ProgressFn& progress) {
    return detail::merge_exposures_into(frames, exposures, response, params, progress, Image());
}

Result<MergeResult> detail::merge_exposures_into(std::span<const CodeView> frames,
                                                 std::span<const double> exposures,
                                                 const ResponseCurve& response,
                                                 const MergeParams& params,
                                                 const ProgressFn& progress,
                                                 Image radiance) {
    HDR_CHECK(frames.size() == exposures.size())
        << frames.size() << " frames, " << exposures.size() << " exposures";
    HDR_RETURN_IF_ERROR(check_inputs(frames, exposures, response, params));
    const int width = frames[0].width;
    const int height = frames[0].height;
    const int nc = frames[0].channels;
    const FrameTables tables = build_tables(exposures, response, params, nc, frames[0].levels());
    const RowMerger merger(frames,
                           exposures,
                           params.shifts,
                           params.frame_weights,
                           tables,
                           params.mean == MergeMean::kLog);

    MergeResult result;
    // Every value of the map is written below, so a map made ahead (zero-filled as any new
    // Image) gives the same result as a new one.
    if (radiance.width() == width && radiance.height() == height && radiance.channels() == nc) {
        result.radiance = std::move(radiance);
    } else {
        result.radiance = Image(width, height, nc);
    }
    if (params.confidence) {
        result.confidence = Image(width, height, nc);
    }
    const int tile_rows =
        params.tile_rows > 0 ? params.tile_rows : std::max(1, 65536 / std::max(1, width));
    // Accumulators for one row, reused by each thread across tiles (no full-frame temporaries).
    tbb::enumerable_thread_specific<std::vector<WeightedEstimate>> row_acc(
        [&] { return std::vector<WeightedEstimate>(merger.row_length()); });
    std::mutex report_mutex;
    TileStats stats;
    int rows_done = 0;
    auto process_rows = [&](int y_begin, int y_end) {
        std::vector<WeightedEstimate>& acc = row_acc.local();
        TileStats tile;
        for (int y = y_begin; y < y_end; ++y) {
            merger.accumulate(y, acc);
            merger.resolve(y,
                           acc,
                           result.radiance.row(y),
                           params.confidence ? result.confidence.row(y) : nullptr,
                           tile);
        }
        std::lock_guard<std::mutex> lock(report_mutex);
        stats.add(tile);
        rows_done += y_end - y_begin;
        if (progress) {
            progress(static_cast<double>(rows_done) / height);
        }
    };
    hdr::detail::run_in_arena(params.threads, [&] {
        // Fixed tiles (not TBB's adaptive splitting) so that progress steps are predictable.
        const int tiles = (height + tile_rows - 1) / tile_rows;
        tbb::parallel_for(0, tiles, [&](int t) {
            process_rows(t * tile_rows, std::min(height, (t + 1) * tile_rows));
        });
    });

    result.report.pixels = static_cast<size_t>(width) * height;
    result.report.clipped_pixels = stats.clipped;
    result.report.black_pixels = stats.black;
    result.report.min_radiance = stats.min;
    result.report.max_radiance = stats.max;
    return result;
}

CodeImage reexpose(const Image& radiance,
                   double exposure,
                   const ResponseCurve& response,
                   int bits) {
    HDR_CHECK(radiance.channels() == 1 || radiance.channels() == 3) << radiance.channels();
    HDR_CHECK(exposure > 0.0 && std::isfinite(exposure)) << exposure;
    HDR_CHECK(bits == 8 || bits == 16) << bits;
    HDR_CHECK(response.validate().ok() && response.levels <= (1 << bits));
    const int nc = radiance.channels();
    const int rl = response.levels;
    const int out_max = (1 << bits) - 1;
    // f is the inverse of exp(g); a recovered g may wiggle, so take its running maximum to
    // make the inverse well defined (the nearest level in ln exposure).
    std::array<std::vector<double>, 3> mono;
    for (int c = 0; c < 3; ++c) {
        mono[static_cast<size_t>(c)] = detail::running_max(response.g[static_cast<size_t>(c)]);
    }
    CodeImage out;
    out.width = radiance.width();
    out.height = radiance.height();
    out.channels = nc;
    out.bits = bits;
    out.data.resize(radiance.pixel_count() * nc);
    const double ln_dt = std::log(exposure);
    tbb::parallel_for(0, radiance.height(), [&](int y) {
        const float* src = radiance.row(y);
        uint16_t* dst = out.data.data() + static_cast<size_t>(y) * out.width * nc;
        for (int i = 0; i < out.width * nc; ++i) {
            const std::vector<double>& g = mono[static_cast<size_t>(i % nc)];
            int z = 0;
            if (src[i] > 0.0f) {
                const double x = std::log(static_cast<double>(src[i])) + ln_dt;
                auto it = std::lower_bound(g.begin(), g.end(), x);
                z = static_cast<int>(it - g.begin());
                if (z == rl) {
                    z = rl - 1;
                } else if (z > 0 &&
                           x - g[static_cast<size_t>(z) - 1] < g[static_cast<size_t>(z)] - x) {
                    --z;
                }
            }
            dst[i] = static_cast<uint16_t>(
                rl - 1 == out_max ? z : std::lround(static_cast<double>(z) * out_max / (rl - 1)));
        }
    });
    return out;
}

}  // namespace hdr::merge
