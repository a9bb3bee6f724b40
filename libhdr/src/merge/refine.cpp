// SPDX-License-Identifier: MIT
#include "hdr/merge/refine.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Sparse>
#include <tbb/parallel_for.h>

#include "core/parallel_impl.h"
#include "merge/curve_impl.h"

namespace hdr::merge {
namespace {

using detail::g_at;
using detail::running_max;
using response::ResponseCurve;

/// Row chunks of the accumulation pass, fixed so that the sums (and so the result) are the
/// same for any number of threads.
constexpr int kChunks = 32;
/// Fit levels at most: 16-bit curves are refitted on 1024 levels and the correction is
/// interpolated to all 65536, as recovery does (debevec.h, SixteenBitMode::kBinned).
constexpr int kMaxFitLevels = 1024;
/// Codes within this fraction of either end (0–9 and 246–255 of 8-bit) are not fitted, and
/// not counted in the residual that decides whether a refit is kept: there the mean code is
/// biased by the clipping of noisy values at 0 and at the top (a censored mean, not f), and
/// the correction is carried in constant from the fitted levels, keeping the recovered
/// curve's own shape at the ends. Measured against no margin (before refits were kept only
/// when they help, step 6 of refine.h): the true curve moves 0.0046
/// instead of 0.0070 under refinement, the demo's lamp (clipped in every frame, so read at
/// the top level) has log error 1.50 instead of 1.75, and a kink of 2 ln units at codes 0–8 of
/// the demo's curve is gone; the real stacks' re-exposure errors change by < 0.05. The range
/// kept, 10–245 of 8-bit, is the one tests/merge/pipeline_test.cpp measures re-exposure on.
constexpr double kClipMargin = 0.04;

/// The codes [first, last] of `levels` that the fit and the residual use (kClipMargin).
std::pair<int, int> fitted_codes(int levels) {
    const auto margin = static_cast<int>(std::lround(kClipMargin * (levels - 1)));
    return {margin, levels - 1 - margin};
}

/// Largest weight of one level relative to the mean in the Whittaker smoother, so that the
/// few levels holding most of a scene's pixels do not make the smoothing vanish there.
constexpr double kMaxLevelWeight = 10.0;

/// Confidence-weighted sums of one bin of u = ln L + ln Δt: Σw, Σw·u, Σw·Z, Σw·Z² with Z in
/// the curve's level coordinate; and count, ΣZ, ΣZ² of its samples in the fitted code range.
struct Bin {
    double w = 0.0;
    double wu = 0.0;
    double wz = 0.0;
    double wzz = 0.0;
    // Unweighted, samples in the fitted code range only (fitted_codes), for the residual.
    double n = 0.0;
    double z = 0.0;
    double zz = 0.0;

    void add(const Bin& o) {
        w += o.w;
        wu += o.wu;
        wz += o.wz;
        wzz += o.wzz;
        n += o.n;
        z += o.z;
        zz += o.zz;
    }
};

struct ChannelBins {
    double lo = 0.0;     ///< u at the start of bin 0
    double width = 1.0;  ///< bin width in u
    std::vector<Bin> bins;
    size_t samples = 0;  ///< frame samples binned
};

/// The continuous level position where the non-decreasing `mono` reaches u, clamped to
/// [0, levels − 1]: f(u) in level units.
double level_at(const std::vector<double>& mono, double u) {
    auto it = std::lower_bound(mono.begin(), mono.end(), u);
    if (it == mono.begin()) {
        return 0.0;
    }
    if (it == mono.end()) {
        return static_cast<double>(mono.size() - 1);
    }
    const auto j = static_cast<size_t>(it - mono.begin());
    const double a = mono[j - 1];
    const double b = mono[j];
    const double s = b > a ? (u - a) / (b - a) : 0.5;
    return static_cast<double>(j - 1) + s;
}

/// Per channel, `nbins` empty bins of u covering the range of g with half a unit to spare.
std::array<ChannelBins, 3> empty_bins(const ResponseCurve& curve, int channels, int nbins) {
    std::array<ChannelBins, 3> out;
    for (int c = 0; c < channels; ++c) {
        const std::vector<double>& g = curve.g[static_cast<size_t>(c)];
        const auto [mn, mx] = std::minmax_element(g.begin(), g.end());
        ChannelBins& cb = out[static_cast<size_t>(c)];
        cb.lo = *mn - 0.5;
        cb.width = (*mx - *mn + 1.0) / nbins;
        cb.bins.assign(static_cast<size_t>(nbins), {});
    }
    return out;
}

/// Each row chunk's partial bins per channel (kChunks × channels × nbins, 22 MB at the
/// defaults), kept from round to round so that each round refills the same memory instead of
/// zero-filling fresh pages.
using PartialBins = std::vector<std::array<std::vector<Bin>, 3>>;

/// Step 2 of refine.h: every frame's code at u = ln L + ln Δt_k, weighted by the merge's
/// confidence, binned in u per channel. Pixels the merge filled by its fallback (confidence
/// 0) are left out. `partial` is scratch memory.
std::array<ChannelBins, 3> accumulate(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const MergeResult& merged,
                                      const ResponseCurve& curve,
                                      int nbins,
                                      int threads,
                                      PartialBins& partial) {
    const int nc = frames[0].channels;
    const int width = frames[0].width;
    const int height = frames[0].height;
    // Frame codes to the curve's level coordinate (as detail::g_at).
    const int top = frames[0].levels() - 1;
    // Plain variables, not structured bindings: the lambda below captures them, and clang 14
    // refuses a lambda capturing a structured binding (C++20 allows it; GCC accepts it).
    const std::pair<int, int> fitted = fitted_codes(frames[0].levels());
    const int first_code = fitted.first;
    const int last_code = fitted.second;
    const double to_level = static_cast<double>(curve.levels - 1) / static_cast<double>(top);
    std::array<ChannelBins, 3> out = empty_bins(curve, nc, nbins);
    std::vector<double> ln_dt(exposures.size());
    for (size_t k = 0; k < exposures.size(); ++k) {
        ln_dt[k] = std::log(exposures[k]);
    }
    partial.resize(kChunks);
    const auto last_bin = static_cast<double>(nbins - 1);
    std::vector<std::array<size_t, 3>> partial_samples(kChunks, {0, 0, 0});
    hdr::detail::run_in_arena(threads, [&] {
        tbb::parallel_for(0, kChunks, [&](int chunk) {
            std::array<std::vector<Bin>, 3>& acc = partial[static_cast<size_t>(chunk)];
            for (int c = 0; c < nc; ++c) {
                acc[static_cast<size_t>(c)].assign(static_cast<size_t>(nbins), {});
            }
            const int y0 = static_cast<int>(static_cast<int64_t>(height) * chunk / kChunks);
            const int y1 = static_cast<int>(static_cast<int64_t>(height) * (chunk + 1) / kChunks);
            for (int y = y0; y < y1; ++y) {
                const float* rad = merged.radiance.row(y);
                const float* conf = merged.confidence.row(y);
                for (int i = 0; i < width * nc; ++i) {
                    const double w = conf[i];
                    if (!(w > 0.0) || !(rad[i] > 0.0f)) {
                        continue;
                    }
                    const int c = i % nc;
                    const ChannelBins& cb = out[static_cast<size_t>(c)];
                    std::vector<Bin>& bins = acc[static_cast<size_t>(c)];
                    const double ln_l = std::log(static_cast<double>(rad[i]));
                    partial_samples[static_cast<size_t>(chunk)][static_cast<size_t>(c)] +=
                        frames.size();
                    const size_t offset = static_cast<size_t>(y) * width * nc + i;
                    for (size_t k = 0; k < frames.size(); ++k) {
                        const double u = ln_l + ln_dt[k];
                        // floor((u − lo) / width) clamped to the bins: clamping first and
                        // truncating is the same integer (truncation is floor from 0 up).
                        const int b =
                            static_cast<int>(std::clamp((u - cb.lo) / cb.width, 0.0, last_bin));
                        const int code = frames[k].data[offset];
                        const double z = code * to_level;
                        Bin& bin = bins[static_cast<size_t>(b)];
                        bin.w += w;
                        bin.wu += w * u;
                        bin.wz += w * z;
                        bin.wzz += w * z * z;
                        if (code >= first_code && code <= last_code) {
                            bin.n += 1.0;
                            bin.z += z;
                            bin.zz += z * z;
                        }
                    }
                }
            }
        });
    });
    // Summed in chunk order: the same result for any number of threads.
    for (int c = 0; c < nc; ++c) {
        std::vector<Bin>& total = out[static_cast<size_t>(c)].bins;
        for (size_t chunk = 0; chunk < partial.size(); ++chunk) {
            out[static_cast<size_t>(c)].samples += partial_samples[chunk][static_cast<size_t>(c)];
            for (size_t b = 0; b < total.size(); ++b) {
                total[b].add(partial[chunk][static_cast<size_t>(c)][b]);
            }
        }
    }
    return out;
}

/// Σ (Z − f(u))² and the count over the samples in the fitted code range, f the inverse of
/// `curve` at each bin's mean u, in squared level units.
std::pair<double, double> residual(const ChannelBins& cb, const std::vector<double>& g) {
    const std::vector<double> mono = running_max(g);
    double sse = 0.0;
    double count = 0.0;
    for (const Bin& b : cb.bins) {
        if (b.n <= 0.0) {
            continue;
        }
        const double p = level_at(mono, b.wu / b.w);
        sse += std::max(0.0, b.zz - 2.0 * p * b.z + p * p * b.n);
        count += b.n;
    }
    return {sse, count};
}

/// Step 3 of refine.h, first half: the bins with data as (mean u, mean code in level units,
/// weight), the mean codes made non-decreasing in u by pool-adjacent-violators (the weighted
/// least-squares non-decreasing fit).
struct IsotonicFit {
    std::vector<double> u;
    std::vector<double> z;  ///< non-decreasing
    std::vector<double> w;
};

IsotonicFit isotonic_fit(const ChannelBins& cb) {
    IsotonicFit fit;
    std::vector<double> zm;
    for (const Bin& b : cb.bins) {
        if (b.w > 0.0) {
            fit.u.push_back(b.wu / b.w);
            zm.push_back(b.wz / b.w);
            fit.w.push_back(b.w);
        }
    }

    struct Block {
        double value;
        double weight;
        size_t count;
    };

    std::vector<Block> blocks;
    for (size_t i = 0; i < zm.size(); ++i) {
        blocks.push_back({zm[i], fit.w[i], 1});
        while (blocks.size() > 1 && blocks[blocks.size() - 2].value > blocks.back().value) {
            const Block top = blocks.back();
            blocks.pop_back();
            Block& prev = blocks.back();
            const double weight = prev.weight + top.weight;
            prev.value = (prev.value * prev.weight + top.value * top.weight) / weight;
            prev.weight = weight;
            prev.count += top.count;
        }
    }
    fit.z.reserve(zm.size());
    for (const Block& b : blocks) {
        fit.z.insert(fit.z.end(), b.count, b.value);
    }
    return fit;
}

/// Step 3, second half: at each of the n fit nodes (node j at level j·(rl − 1)/(n − 1) of
/// the rl-level curve g) that the fit spans within the fitted codes, the forward estimate's
/// correction δ̂_j = ĝ − g (ĝ by inverting the isotonic fit) and the data weight behind it;
/// weight 0 elsewhere. `mean_weight` is the mean over nodes with data (0: none).
struct NodeTargets {
    std::vector<double> weight;
    std::vector<double> delta_hat;
    double mean_weight = 0.0;
};

NodeTargets node_targets(const IsotonicFit& fit, const std::vector<double>& g, int n) {
    const int rl = static_cast<int>(g.size());
    const std::vector<double>& fz = fit.z;
    const double node_step = static_cast<double>(rl - 1) / (n - 1);
    NodeTargets t;
    t.weight.assign(static_cast<size_t>(n), 0.0);
    for (size_t i = 0; i < fz.size(); ++i) {
        const auto j =
            static_cast<size_t>(std::clamp<long>(std::lround(fz[i] / node_step), 0, n - 1));
        t.weight[j] += fit.w[i];
    }
    const auto [first_fit, last_fit] = fitted_codes(rl);
    const double first_level = first_fit;
    const double last_level = last_fit;
    t.delta_hat.assign(static_cast<size_t>(n), 0.0);
    int with_data = 0;
    for (int j = 0; j < n; ++j) {
        const double x = j * node_step;
        if (!(x > fz.front() && x < fz.back()) || x < first_level || x > last_level) {
            t.weight[static_cast<size_t>(j)] = 0.0;
            continue;
        }
        // fz[k − 1] <= x < fz[k]: interpolate u between the two bins' means.
        const auto k = static_cast<size_t>(std::upper_bound(fz.begin(), fz.end(), x) - fz.begin());
        const double s = (x - fz[k - 1]) / (fz[k] - fz[k - 1]);
        t.delta_hat[static_cast<size_t>(j)] =
            fit.u[k - 1] + s * (fit.u[k] - fit.u[k - 1]) - g_at(g, j, n);
        if (t.weight[static_cast<size_t>(j)] > 0.0) {
            t.mean_weight += t.weight[static_cast<size_t>(j)];
            ++with_data;
        }
    }
    if (with_data > 0) {
        t.mean_weight /= with_data;
    }
    return t;
}

/// Step 4: the Whittaker smoother (Eilers 2003, eq. 3): minimise
/// Σ_j c_j (δ_j − δ̂_j)² + μ Σ (Δ²δ)_j², i.e. solve (C + μ DᵀD) δ = C δ̂, D the
/// second-difference matrix, c_j the node weights relative to their mean (at most
/// kMaxLevelWeight); a tiny ridge keeps the system definite where no level has data. Beyond
/// the nodes with data (the data's reach and kClipMargin) δ is held constant: extrapolating
/// it linearly would bend the ends by guesswork, and the fallback for clipped pixels
/// (merge.h) reads g at the top. Empty if the solve fails.
std::vector<double> smooth_correction(const NodeTargets& t, double mu) {
    const int n = static_cast<int>(t.weight.size());
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < n; ++j) {
        const double c =
            std::min(t.weight[static_cast<size_t>(j)] / t.mean_weight, kMaxLevelWeight);
        entries.emplace_back(j, j, c + 1e-9);
        rhs(j) = c * t.delta_hat[static_cast<size_t>(j)];
    }
    if (mu > 0.0) {
        const double d[3] = {1.0, -2.0, 1.0};
        for (int j = 1; j + 1 < n; ++j) {
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) {
                    entries.emplace_back(j - 1 + a, j - 1 + b, mu * d[a] * d[b]);
                }
            }
        }
    }
    Eigen::SparseMatrix<double> system(n, n);
    system.setFromTriplets(entries.begin(), entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
    if (solver.info() != Eigen::Success) {
        return {};
    }
    Eigen::VectorXd delta = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !delta.allFinite()) {
        return {};
    }
    int first = 0;
    while (t.weight[static_cast<size_t>(first)] <= 0.0) {
        ++first;
    }
    int last = n - 1;
    while (t.weight[static_cast<size_t>(last)] <= 0.0) {
        --last;
    }
    for (int j = 0; j < first; ++j) {
        delta(j) = delta(first);
    }
    for (int j = last + 1; j < n; ++j) {
        delta(j) = delta(last);
    }
    return std::vector<double>(delta.data(), delta.data() + n);
}

/// Step 5: g + δ at every level (δ interpolated from its nodes), made non-decreasing, with
/// the anchor level rl/2 unchanged.
std::vector<double> apply_correction(const std::vector<double>& g,
                                     const std::vector<double>& node_delta) {
    const int rl = static_cast<int>(g.size());
    std::vector<double> out(static_cast<size_t>(rl));
    for (int z = 0; z < rl; ++z) {
        out[static_cast<size_t>(z)] = g[static_cast<size_t>(z)] + g_at(node_delta, z, rl);
    }
    out = running_max(std::move(out));
    const double shift = out[static_cast<size_t>(rl / 2)] - g[static_cast<size_t>(rl / 2)];
    for (double& v : out) {
        v -= shift;
    }
    return out;
}

/// Steps 3–5 of refine.h for one channel; g unchanged where there is too little data or the
/// smoother fails.
std::vector<double> refit_channel(const ChannelBins& cb,
                                  const std::vector<double>& g,
                                  double smoothness) {
    const IsotonicFit fit = isotonic_fit(cb);
    if (fit.u.size() < 2) {
        return g;
    }
    // Fit levels (nodes): 16-bit curves are refitted on kMaxFitLevels.
    const int n = std::min(static_cast<int>(g.size()), kMaxFitLevels);
    const NodeTargets targets = node_targets(fit, g, n);
    if (!(targets.mean_weight > 0.0)) {
        return g;
    }
    const double mu = smoothness * std::pow(static_cast<double>(n) / 256.0, 4.0);
    const std::vector<double> delta = smooth_correction(targets, mu);
    if (delta.empty()) {
        return g;
    }
    return apply_correction(g, delta);
}

/// Step 6's measure of a curve: the RMS of residual() over the channels, in the frames' code
/// values, and the frame samples binned. Empty when a channel has no sample in the fitted
/// code range.
struct Residual {
    double rms = 0.0;
    size_t observations = 0;
};

std::optional<Residual> measure(const std::array<ChannelBins, 3>& bins,
                                const ResponseCurve& curve,
                                int channels,
                                int frame_levels) {
    double sse = 0.0;
    double sw = 0.0;
    Residual r;
    for (int c = 0; c < channels; ++c) {
        const auto [s, w] = residual(bins[static_cast<size_t>(c)], curve.g[static_cast<size_t>(c)]);
        if (!(w > 0.0)) {
            return std::nullopt;
        }
        sse += s;
        sw += w;
        r.observations += bins[static_cast<size_t>(c)].samples;
    }
    // Level units to the frames' code values.
    const double to_code =
        static_cast<double>(frame_levels - 1) / static_cast<double>(curve.levels - 1);
    r.rms = std::sqrt(sse / sw) * to_code;
    return r;
}

/// The point-sampling step for RefineParams::max_pixels: the smallest s with
/// pixels / s² <= max_pixels (1: all pixels). Mismatched frames are not sampled, so that the
/// first merge reports them.
int pixel_step(std::span<const CodeView> frames, size_t max_pixels) {
    const bool alike = std::all_of(frames.begin(), frames.end(), [&](const CodeView& f) {
        return f.width == frames[0].width && f.height == frames[0].height &&
               f.channels == frames[0].channels && f.bits == frames[0].bits &&
               f.size == frames[0].size;
    });
    if (!alike || frames.empty() || max_pixels == 0 || frames[0].pixel_count() <= max_pixels) {
        return 1;
    }
    return static_cast<int>(std::ceil(
        std::sqrt(static_cast<double>(frames[0].pixel_count()) / static_cast<double>(max_pixels))));
}

/// Every `step`-th pixel of each frame in x and y, starting at (step / 2, step / 2); the
/// sampled rows are copied on oneTBB's threads.
std::vector<CodeImage> point_sample(std::span<const CodeView> frames, int step, int threads) {
    std::vector<CodeImage> out(frames.size());
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeView& f = frames[k];
        CodeImage& s = out[k];
        s.channels = f.channels;
        s.bits = f.bits;
        s.width = (f.width - step / 2 + step - 1) / step;
        s.height = (f.height - step / 2 + step - 1) / step;
        s.data.resize(static_cast<size_t>(s.width) * s.height * s.channels);
    }
    const int rows = out.empty() ? 0 : out[0].height;
    hdr::detail::run_in_arena(threads, [&] {
        tbb::parallel_for(0, static_cast<int>(frames.size()) * rows, [&](int task) {
            const CodeView& f = frames[static_cast<size_t>(task / rows)];
            CodeImage& s = out[static_cast<size_t>(task / rows)];
            const int sy = task % rows;
            const int y = step / 2 + sy * step;
            auto* dst = s.data.data() + static_cast<size_t>(sy) * s.width * s.channels;
            for (int x = step / 2; x < f.width; x += step) {
                for (int c = 0; c < f.channels; ++c) {
                    *dst++ = f.at(x, y, c);
                }
            }
        });
    });
    return out;
}

}  // namespace

Result<void> RefineParams::validate() const {
    if (iterations < 1) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "refine iterations must be >= 1, got " + std::to_string(iterations));
    }
    if (!(smoothness >= 0.0) || !std::isfinite(smoothness)) {
        return make_error(
            ErrorCode::kInvalidArgument,
            "",
            "refine smoothness must be finite and >= 0, got " + std::to_string(smoothness));
    }
    if (exposure_bins < 64) {
        return make_error(
            ErrorCode::kInvalidArgument,
            "",
            "refine exposure_bins must be >= 64, got " + std::to_string(exposure_bins));
    }
    if (!merge.shifts.empty()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "refine takes aligned crops: merge shifts must be empty");
    }
    return merge.validate();
}

std::string RefineReport::to_string() const {
    char step[48] = "";
    if (pixel_step > 1) {
        std::snprintf(step, sizeof step, ", pixel grid step %d", pixel_step);
    }
    char buf[240];
    if (observations == 0) {
        return "kept as given: no sample with codes in 4-96% of the range to fit";
    }
    if (iterations == 0) {
        std::snprintf(buf,
                      sizeof buf,
                      "kept as given: refitting did not lower the error of the re-exposed map "
                      "(%.2f code values RMS; %zu samples%s, %.2f s)",
                      rms_before,
                      observations,
                      step,
                      seconds);
    } else {
        std::snprintf(buf,
                      sizeof buf,
                      "refined in %d round%s: frames vs re-exposed map %.2f -> %.2f code values "
                      "RMS (%zu samples%s, %.2f s)",
                      iterations,
                      iterations == 1 ? "" : "s",
                      rms_before,
                      rms_after,
                      observations,
                      step,
                      seconds);
    }
    return buf;
}

namespace {

/// refine_response on `frames`, the point sample of grid step `step` of the frames given (or
/// those frames themselves, step 1); `start` is when the call began.
Result<RefineResult> refine_sampled(std::span<const CodeImage> frames,
                                    int step,
                                    std::span<const double> exposures,
                                    const response::ResponseCurve& initial,
                                    const RefineParams& params,
                                    const ProgressFn& progress,
                                    std::chrono::steady_clock::time_point start) {
    MergeParams mp = params.merge;
    mp.confidence = true;

    RefineResult out;
    out.curve = initial;
    out.report.pixel_step = step;
    // Each round measures the current curve, then refits it. A refit is kept only if it
    // lowers the residual (the fit is a regression on a noisy merged map, not a descent on the
    // residual, and with few frames it can overshoot): otherwise the previous curve stays.
    const int rounds = params.iterations + 1;  // the last one only measures
    ResponseCurve kept = initial;
    double kept_rms = std::numeric_limits<double>::infinity();
    PartialBins partial;
    for (int round = 0; round < rounds; ++round) {
        HDR_ASSIGN_OR_RETURN(const MergeResult m,
                             merge_exposures(frames, exposures, out.curve, mp));
        const int nc = frames[0].channels;
        const std::array<ChannelBins, 3> bins =
            accumulate(frames, exposures, m, out.curve, params.exposure_bins, mp.threads, partial);
        const std::optional<Residual> r = measure(bins, out.curve, nc, frames[0].levels());
        if (!r) {
            // Nothing in the fitted code range (a stack clipped or black everywhere in a
            // channel): nothing to refit against, so the curve stays as given.
            out.curve = initial;
            out.report = {};
            out.report.pixel_step = step;
            return out;
        }
        const double rms = r->rms;
        const size_t observations = r->observations;
        if (round == 0) {
            out.report.rms_before = rms;
        } else if (!(rms < kept_rms)) {
            out.curve = kept;
            break;
        } else {
            out.report.iterations = round;
        }
        kept = out.curve;
        kept_rms = rms;
        out.report.observations = observations;
        if (round + 1 == rounds) {
            break;
        }
        for (int c = 0; c < nc; ++c) {
            out.curve.g[static_cast<size_t>(c)] = refit_channel(bins[static_cast<size_t>(c)],
                                                                out.curve.g[static_cast<size_t>(c)],
                                                                params.smoothness);
        }
        if (nc == 1) {
            // Grey frames use the first channel (merge.h); keep the curve's channels equal.
            out.curve.g[1] = out.curve.g[0];
            out.curve.g[2] = out.curve.g[0];
        }
        if (progress) {
            progress(static_cast<double>(round + 1) / rounds);
        }
    }
    out.report.rms_after = kept_rms;
    out.report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) {
        progress(1.0);
    }
    return out;
}

}  // namespace

namespace {

// Both public forms: `whole` holds the frames as CodeImages when the caller has them (a frame
// small enough to need no point sample is then fitted without a copy), else it is empty.
Result<RefineResult> refine_views(std::span<const CodeView> frames,
                                  std::span<const CodeImage> whole,
                                  std::span<const double> exposures,
                                  const response::ResponseCurve& initial,
                                  const RefineParams& params,
                                  const ProgressFn& progress) {
    HDR_CHECK(frames.size() == exposures.size()) << frames.size() << " vs " << exposures.size();
    HDR_RETURN_IF_ERROR(params.validate());
    const auto start = std::chrono::steady_clock::now();
    // Big frames: fit on a regular point sample (RefineParams::max_pixels).
    const int step = pixel_step(frames, params.max_pixels);
    if (step > 1) {
        const std::vector<CodeImage> sampled = point_sample(frames, step, params.merge.threads);
        return refine_sampled(sampled, step, exposures, initial, params, progress, start);
    }
    if (!whole.empty()) {
        return refine_sampled(whole, step, exposures, initial, params, progress, start);
    }
    // Views of at most max_pixels pixels: copied into 16-bit storage, as small as the point
    // sample of a big frame.
    std::vector<CodeImage> copies;
    copies.reserve(frames.size());
    for (const CodeView& v : frames) {
        copies.push_back(v.copy());
    }
    return refine_sampled(copies, step, exposures, initial, params, progress, start);
}

}  // namespace

Result<RefineResult> refine_response(std::span<const CodeImage> frames,
                                     std::span<const double> exposures,
                                     const response::ResponseCurve& initial,
                                     const RefineParams& params,
                                     const ProgressFn& progress) {
    std::vector<CodeView> views;
    views.reserve(frames.size());
    for (const CodeImage& f : frames) {
        views.push_back(CodeView::of(f));
    }
    return refine_views(views, frames, exposures, initial, params, progress);
}

Result<RefineResult> refine_response(std::span<const CodeView> frames,
                                     std::span<const double> exposures,
                                     const response::ResponseCurve& initial,
                                     const RefineParams& params,
                                     const ProgressFn& progress) {
    return refine_views(frames, {}, exposures, initial, params, progress);
}

}  // namespace hdr::merge
