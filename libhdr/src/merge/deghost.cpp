// SPDX-License-Identifier: MIT
#include "hdr/merge/deghost.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include "hdr/core/rng.h"
#include "hdr/response/weighting.h"

#include "core/parallel_impl.h"
#include "merge/curve_impl.h"
#include "merge/filters_impl.h"
#include "merge/merge_impl.h"

namespace hdr::merge {
namespace {

using detail::g_at;
using detail::Plane;
using response::ResponseCurve;

constexpr float kInf = std::numeric_limits<float>::infinity();
/// The upper quartile of χ² with one degree of freedom.
constexpr float kChi2Quartile3 = 1.3233f;

/// What one code of one frame and channel says about the radiance (eq. D1) and how noisy that
/// is (eq. D2): the interval [lo, hi] of radiances E that produce it, its variance in E², and
/// whether it is a point (well exposed) rather than censored.
struct CodeEntry {
    float lo;
    float hi;
    float var;
    bool point;
};

/// Levels of the response per frame code, the relative exposure X(z) = exp(g(z)), and the
/// censoring codes of eq. D1.
struct CodeScale {
    int levels = 256;
    int z_top = 255;                       ///< codes >= z_top: clipped (censored from below)
    int z_bot = 0;                         ///< codes <= z_bot: black (censored from above)
    std::array<std::vector<double>, 3> x;  ///< X(z) per channel
    std::array<std::vector<double>, 3> q;  ///< quantisation step of X at z per channel
};

CodeScale make_scale(const ResponseCurve& response,
                     const MergeParams& merge,
                     int levels,
                     int channels) {
    CodeScale s;
    s.levels = levels;
    // The merge gives codes at or above the cutoff zero weight (saturation_cutoff); without
    // exposure weights only the top code is treated as clipped.
    s.z_top = merge.weight_by_exposure
                  ? static_cast<int>(std::ceil(merge.saturation_cutoff * (levels - 1)))
                  : levels - 1;
    s.z_top = std::clamp(s.z_top, 1, levels - 1);
    s.z_bot = 0;
    for (int c = 0; c < channels; ++c) {
        const std::vector<double> g = detail::running_max(response.g[static_cast<size_t>(c)]);
        auto& x = s.x[static_cast<size_t>(c)];
        auto& q = s.q[static_cast<size_t>(c)];
        x.resize(static_cast<size_t>(levels));
        q.resize(static_cast<size_t>(levels));
        for (int z = 0; z < levels; ++z) {
            x[static_cast<size_t>(z)] = std::exp(g_at(g, z, levels));
        }
        for (int z = 0; z < levels; ++z) {
            const double a = x[static_cast<size_t>(std::max(z - 1, 0))];
            const double b = x[static_cast<size_t>(std::min(z + 1, levels - 1))];
            // Half the central difference: one code step of X around z.
            q[static_cast<size_t>(z)] = 0.5 * (b - a);
        }
    }
    return s;
}

double model_var(const NoiseModel& n, double x, double q) {
    return n.photon * x + n.read + n.relative * x * x + q * q / 12.0;
}

/// Per frame, channel and code: the CodeEntry of eq. D1-D2, at (k·channels + c)·levels + z.
std::vector<CodeEntry> build_entries(std::span<const double> exposures,
                                     const CodeScale& s,
                                     const NoiseModel& noise,
                                     int channels) {
    const size_t levels = static_cast<size_t>(s.levels);
    std::vector<CodeEntry> t(exposures.size() * channels * levels);
    for (size_t k = 0; k < exposures.size(); ++k) {
        const double dt = exposures[k];
        for (int c = 0; c < channels; ++c) {
            const auto& x = s.x[static_cast<size_t>(c)];
            const auto& q = s.q[static_cast<size_t>(c)];
            CodeEntry* e = t.data() + (k * channels + c) * levels;
            // Censored codes reach half a code past their bound (a clipped code may be anything
            // from X(z_top − ½) up; a black one anything up to X(z_bot + ½)), and take the
            // variance there.
            const double x_top =
                0.5 * (x[static_cast<size_t>(s.z_top - 1)] + x[static_cast<size_t>(s.z_top)]);
            const double x_bot =
                0.5 * (x[static_cast<size_t>(s.z_bot)] + x[static_cast<size_t>(s.z_bot + 1)]);
            const double var_top =
                model_var(noise, x_top, q[static_cast<size_t>(s.z_top)]) / (dt * dt);
            const double var_bot =
                model_var(noise, x_bot, q[static_cast<size_t>(s.z_bot)]) / (dt * dt);
            for (int z = 0; z < s.levels; ++z) {
                const double xv = x[static_cast<size_t>(z)];
                CodeEntry& ce = e[z];
                if (z >= s.z_top) {
                    ce = {static_cast<float>(x_top / dt), kInf, static_cast<float>(var_top), false};
                } else if (z <= s.z_bot) {
                    ce = {0.0f, static_cast<float>(x_bot / dt), static_cast<float>(var_bot), false};
                } else {
                    const double var = model_var(noise, xv, q[static_cast<size_t>(z)]) / (dt * dt);
                    ce = {static_cast<float>(xv / dt),
                          static_cast<float>(xv / dt),
                          static_cast<float>(var),
                          true};
                }
                ce.var = std::max(ce.var, 1e-30f);
            }
        }
    }
    return t;
}

/// How a frame's sample at output pixel (x, y) is read: through its shift, and whether the
/// merge's own weight map lets it count ("seen").
class FrameReader {
public:
    FrameReader(std::span<const CodeImage> frames, const MergeParams& merge)
        : frames_(frames), merge_(merge) {}

    /// The code of frame k at output (x, y), channel c, or -1 when not seen.
    int code(size_t k, int x, int y, int c) const {
        const CodeImage& f = frames_[k];
        int sx = x;
        int sy = y;
        if (!merge_.shifts.empty()) {
            sx -= merge_.shifts[k].dx;
            sy -= merge_.shifts[k].dy;
            if (sx < 0 || sy < 0 || sx >= f.width || sy >= f.height) {
                return -1;
            }
        }
        if (!merge_.frame_weights.empty()) {
            const Image& w = merge_.frame_weights[k];
            if (w.at(x, y, w.channels() == 1 ? 0 : c) <= 0.0f) {
                return -1;
            }
        }
        return f.at(sx, sy, c);
    }

private:
    std::span<const CodeImage> frames_;
    const MergeParams& merge_;
};

/// The best-exposed frame: the largest sum of merge weights w(z) (zero at and above the
/// clipping code) over a grid of samples.
int best_exposed(std::span<const CodeImage> frames, const MergeParams& merge, const CodeScale& s) {
    const std::vector<double> wt = response::weight_table(merge.weighting, s.levels);
    const int step = std::max(1, static_cast<int>(std::sqrt(frames[0].pixel_count() / 40000.0)));
    int best = 0;
    double best_sum = -1;
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeImage& f = frames[k];
        double sum = 0;
        for (int y = 0; y < f.height; y += step) {
            for (int x = 0; x < f.width; x += step) {
                for (int c = 0; c < f.channels; ++c) {
                    const int z = f.at(x, y, c);
                    sum += z >= s.z_top ? 0.0 : wt[static_cast<size_t>(z)];
                }
            }
        }
        if (sum > best_sum) {
            best_sum = sum;
            best = static_cast<int>(k);
        }
    }
    return best;
}

/// One bin of eq. D4: the robust variance of the gaps and the mean model terms of its samples.
struct NoiseBin {
    double var;               ///< (1.4826 · median |gap|)²
    std::array<double, 3> x;  ///< mean u, v, s (the photon, read and relative terms)
    double qq;                ///< mean quantisation variance
    size_t n;                 ///< samples
};

double predicted_var(const NoiseBin& b, const std::array<double, 3>& th) {
    return th[0] * b.x[0] + th[1] * b.x[1] + th[2] * b.x[2] + b.qq;
}

/// Weighted non-negative least squares of the bins' variances on the model, in relative terms
/// ((pred − var) / var, weighted by sqrt(n), the precision of a robust variance of n samples),
/// by enumerating the active sets of the 3 unknowns. False when no subset is feasible.
bool nnls_fit(const std::vector<NoiseBin>& bins,
              const std::vector<uint8_t>& use,
              std::array<double, 3>* theta) {
    double best = std::numeric_limits<double>::infinity();
    bool found = false;
    for (int mask = 1; mask < 8; ++mask) {
        std::vector<int> idx;
        for (int j = 0; j < 3; ++j) {
            if (mask & (1 << j)) {
                idx.push_back(j);
            }
        }
        const int m = static_cast<int>(idx.size());
        Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(m, m);
        Eigen::VectorXd aty = Eigen::VectorXd::Zero(m);
        for (size_t i = 0; i < bins.size(); ++i) {
            if (!use[i]) {
                continue;
            }
            const NoiseBin& b = bins[i];
            const double wgt = std::sqrt(static_cast<double>(b.n));
            const double y = (b.var - b.qq) / b.var;
            for (int r = 0; r < m; ++r) {
                const double ar = b.x[static_cast<size_t>(idx[static_cast<size_t>(r)])] / b.var;
                aty(r) += wgt * ar * y;
                for (int col = 0; col < m; ++col) {
                    ata(r, col) +=
                        wgt * ar * b.x[static_cast<size_t>(idx[static_cast<size_t>(col)])] / b.var;
                }
            }
        }
        // Least squares through the SVD (the normal equations may be singular).
        const Eigen::VectorXd sol =
            ata.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(aty);
        std::array<double, 3> th{0, 0, 0};
        bool feasible = true;
        for (int r = 0; r < m; ++r) {
            th[static_cast<size_t>(idx[static_cast<size_t>(r)])] = sol(r);
            feasible = feasible && sol(r) >= 0.0;
        }
        if (!feasible) {
            continue;
        }
        double cost = 0;
        for (size_t i = 0; i < bins.size(); ++i) {
            if (use[i]) {
                const double d = (predicted_var(bins[i], th) - bins[i].var) / bins[i].var;
                cost += std::sqrt(static_cast<double>(bins[i].n)) * d * d;
            }
        }
        if (cost < best) {
            best = cost;
            *theta = th;
            found = true;
        }
    }
    return found;
}

/// The least median of squares start of robust_noise_fit (Rousseeuw 1984): θ solved exactly
/// through 1, 2 or 3 bins (the other terms 0), keeping the non-negative θ whose median
/// |ln(var / predicted)| over all bins is smallest. Subsets are enumerated, or drawn from a
/// fixed-seed Rng when there are too many, so the fit is deterministic.
bool lmeds_start(const std::vector<NoiseBin>& bins, std::array<double, 3>* theta) {
    const size_t nb = bins.size();
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> r(nb);
    auto score = [&](const std::array<double, 3>& th) {
        for (size_t i = 0; i < nb; ++i) {
            r[i] = std::abs(std::log(bins[i].var / std::max(predicted_var(bins[i], th), 1e-300)));
        }
        auto mid = r.begin() + static_cast<std::ptrdiff_t>(nb / 2);
        std::nth_element(r.begin(), mid, r.end());
        if (*mid < best) {
            best = *mid;
            *theta = th;
        }
    };
    // Solve Σ_j θ_j x_ij = var_i − qq_i for the terms in `terms` through the bins in `pick`.
    auto try_subset = [&](const std::vector<int>& terms, const std::vector<size_t>& pick) {
        const int m = static_cast<int>(terms.size());
        Eigen::MatrixXd a(m, m);
        Eigen::VectorXd y(m);
        for (int i = 0; i < m; ++i) {
            const NoiseBin& bin = bins[pick[static_cast<size_t>(i)]];
            y(i) = bin.var - bin.qq;
            for (int j = 0; j < m; ++j) {
                a(i, j) = bin.x[static_cast<size_t>(terms[static_cast<size_t>(j)])];
            }
        }
        const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
        if (!lu.isInvertible()) {
            return;
        }
        const Eigen::VectorXd sol = lu.solve(y);
        std::array<double, 3> th{0, 0, 0};
        for (int j = 0; j < m; ++j) {
            if (!(sol(j) >= 0.0)) {
                return;
            }
            th[static_cast<size_t>(terms[static_cast<size_t>(j)])] = sol(j);
        }
        score(th);
    };
    const std::vector<std::vector<int>> term_sets = {
        {0}, {1}, {2}, {0, 1}, {0, 2}, {1, 2}, {0, 1, 2}};
    constexpr size_t kMaxSubsets = 20000;
    Rng rng(0x6e6f697365ULL, 0);
    for (const std::vector<int>& terms : term_sets) {
        const size_t m = terms.size();
        double combos = 1;
        for (size_t i = 0; i < m; ++i) {
            combos *= static_cast<double>(nb - i) / static_cast<double>(i + 1);
        }
        std::vector<size_t> pick(m);
        if (combos <= static_cast<double>(kMaxSubsets)) {
            // All m-subsets in lexicographic order.
            for (size_t i = 0; i < m; ++i) {
                pick[i] = i;
            }
            while (true) {
                try_subset(terms, pick);
                int i = static_cast<int>(m) - 1;
                while (i >= 0 && pick[static_cast<size_t>(i)] == nb - m + static_cast<size_t>(i)) {
                    --i;
                }
                if (i < 0) {
                    break;
                }
                ++pick[static_cast<size_t>(i)];
                for (size_t j = static_cast<size_t>(i) + 1; j < m; ++j) {
                    pick[j] = pick[j - 1] + 1;
                }
            }
        } else {
            for (size_t t = 0; t < kMaxSubsets; ++t) {
                for (size_t i = 0; i < m; ++i) {
                    pick[i] = rng.uniform_u32(static_cast<uint32_t>(nb));
                }
                try_subset(terms, pick);
            }
        }
    }
    return std::isfinite(best);
}

/// nnls_fit made robust to bins that moving objects dominate (their variance is far above the
/// noise) and to the few bins where the Gaussian model fails (codes next to black, where read
/// noise is clipped): a least-median start, then weighted refits on the bins within a factor
/// of 2 of the model.
bool robust_noise_fit(const std::vector<NoiseBin>& bins, std::array<double, 3>* theta) {
    if (!lmeds_start(bins, theta)) {
        return false;
    }
    std::vector<uint8_t> use(bins.size());
    for (int iter = 0; iter < 3; ++iter) {
        size_t inliers = 0;
        for (size_t i = 0; i < bins.size(); ++i) {
            use[i] =
                std::abs(std::log(bins[i].var / predicted_var(bins[i], *theta))) < std::log(2.0);
            inliers += use[i];
        }
        std::array<double, 3> refit = *theta;
        if (inliers < 3 || !nnls_fit(bins, use, &refit)) {
            break;
        }
        *theta = refit;
    }
    return true;
}

/// Eq. D4: the noise model fitted to the gaps between each frame and the reference where both
/// are well exposed. `note` says why the default was used when there is too little data.
NoiseModel fit_noise(std::span<const CodeImage> frames,
                     std::span<const double> exposures,
                     const FrameReader& reader,
                     const CodeScale& s,
                     int reference,
                     int samples,
                     std::string* note) {
    const int w = frames[0].width;
    const int h = frames[0].height;
    const int nc = frames[0].channels;
    const int step = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(w) * h / samples)));
    constexpr int kBins = 24;
    constexpr size_t kMinPerBin = 40;
    // The reference's levels span the bins (in ln X).
    double ln_lo = std::numeric_limits<double>::infinity();
    double ln_hi = -ln_lo;
    for (int c = 0; c < nc; ++c) {
        ln_lo = std::min(ln_lo,
                         std::log(s.x[static_cast<size_t>(c)][static_cast<size_t>(s.z_bot + 1)]));
        ln_hi = std::max(ln_hi,
                         std::log(s.x[static_cast<size_t>(c)][static_cast<size_t>(s.z_top - 1)]));
    }
    const double bin_width = std::max(1e-9, (ln_hi - ln_lo) / kBins);
    const size_t ref = static_cast<size_t>(reference);
    const double dt_r = exposures[ref];

    std::vector<NoiseBin> fit_bins;
    for (size_t k = 0; k < frames.size(); ++k) {
        if (k == ref) {
            continue;
        }
        const double dt_k = exposures[k];

        struct Sample {
            double gap, u, v, s2, qq;
        };

        std::vector<std::vector<Sample>> bins(kBins);
        for (int y = 0; y < h; y += step) {
            for (int x = 0; x < w; x += step) {
                for (int c = 0; c < nc; ++c) {
                    const int zk = reader.code(k, x, y, c);
                    const int zr = reader.code(ref, x, y, c);
                    if (zk <= s.z_bot || zk >= s.z_top || zr <= s.z_bot || zr >= s.z_top) {
                        continue;
                    }
                    const auto& xs = s.x[static_cast<size_t>(c)];
                    const auto& qs = s.q[static_cast<size_t>(c)];
                    const double xk = xs[static_cast<size_t>(zk)];
                    const double xr = xs[static_cast<size_t>(zr)];
                    const double qk = qs[static_cast<size_t>(zk)];
                    const double qr = qs[static_cast<size_t>(zr)];
                    const int b = std::clamp(
                        static_cast<int>((std::log(xr) - ln_lo) / bin_width), 0, kBins - 1);
                    const double ik = 1.0 / (dt_k * dt_k);
                    const double ir = 1.0 / (dt_r * dt_r);
                    bins[static_cast<size_t>(b)].push_back({xk / dt_k - xr / dt_r,
                                                            xk * ik + xr * ir,
                                                            ik + ir,
                                                            xk * xk * ik + xr * xr * ir,
                                                            (qk * qk * ik + qr * qr * ir) / 12.0});
                }
            }
        }
        for (std::vector<Sample>& bin : bins) {
            if (bin.size() < kMinPerBin) {
                continue;
            }
            std::vector<double> abs_gap;
            abs_gap.reserve(bin.size());
            std::array<double, 4> mean{0, 0, 0, 0};
            for (const Sample& sm : bin) {
                abs_gap.push_back(std::abs(sm.gap));
                mean[0] += sm.u;
                mean[1] += sm.v;
                mean[2] += sm.s2;
                mean[3] += sm.qq;
            }
            for (double& m : mean) {
                m /= static_cast<double>(bin.size());
            }
            auto mid = abs_gap.begin() + static_cast<std::ptrdiff_t>(abs_gap.size() / 2);
            std::nth_element(abs_gap.begin(), mid, abs_gap.end());
            const double sigma = 1.4826 * *mid;
            const double var = sigma * sigma;
            if (!(var > 0.0)) {
                continue;
            }
            fit_bins.push_back({var, {mean[0], mean[1], mean[2]}, mean[3], bin.size()});
        }
    }
    std::array<double, 3> theta{0, 0, 0};
    if (fit_bins.size() < 3 || !robust_noise_fit(fit_bins, &theta)) {
        *note =
            "too few well-exposed pixels shared with the reference to fit the noise; "
            "assumed 10% relative noise";
        return {0.0, 0.0, 0.01};
    }
    return {theta[0], theta[1], theta[2]};
}

float smoothstep_weight(float m, float accept, float reject) {
    if (m <= accept) {
        return 1.0f;
    }
    if (m >= reject) {
        return 0.0f;
    }
    const float t = (reject - m) / (reject - accept);
    return t * t * (3.0f - 2.0f * t);
}

}  // namespace

std::string NoiseModel::to_string() const {
    std::ostringstream s;
    s << "var X = " << photon << " X + " << read << " + " << relative << " X^2";
    return s.str();
}

Result<void> DeghostParams::validate() const {
    auto bad = [](const std::string& what) {
        return make_error(ErrorCode::kInvalidArgument, "deghost", what);
    };
    if (patch_radius < 0 || patch_radius > 16) {
        return bad("patch_radius must be in 0..16");
    }
    if (!(accept > 0.0 && reject > accept && std::isfinite(reject))) {
        return bad("need 0 < accept < reject");
    }
    if (dilate < 0 || dilate > 64) {
        return bad("dilate must be in 0..64");
    }
    if (!(smooth_sigma >= 0.0 && smooth_sigma <= 32.0)) {
        return bad("smooth_sigma must be in [0, 32]");
    }
    if (!(noise_scale > 0.0 && std::isfinite(noise_scale))) {
        return bad("noise_scale must be positive");
    }
    if (noise_samples < 1000) {
        return bad("noise_samples must be >= 1000");
    }
    if (noise && !(noise->photon >= 0.0 && noise->read >= 0.0 && noise->relative >= 0.0 &&
                   std::isfinite(noise->photon + noise->read + noise->relative))) {
        return bad("noise model terms must be finite and >= 0");
    }
    if (threads < 0) {
        return bad("threads must be >= 0");
    }
    return {};
}

std::string DeghostReport::to_string() const {
    std::ostringstream s;
    s << "reference frame " << reference << ", noise " << noise.to_string() << "; rejected";
    for (size_t k = 0; k < rejected_fraction.size(); ++k) {
        s << (k ? ", " : " ") << "frame " << k << " " << rejected_fraction[k] * 100.0 << "%";
        if (k < noise_factor.size() && noise_factor[k] > 1.0) {
            s << " (noise x" << noise_factor[k] << ")";
        }
    }
    if (!note.empty()) {
        s << " (" << note << ")";
    }
    return s.str();
}

Result<DeghostResult> deghost_weights(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const ResponseCurve& response,
                                      const MergeParams& merge,
                                      const DeghostParams& params) {
    HDR_CHECK(frames.size() == exposures.size())
        << frames.size() << " frames, " << exposures.size() << " exposures";
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(detail::check_merge_inputs(frames, exposures, response, merge));
    const int n = static_cast<int>(frames.size());
    if (params.reference >= n) {
        return make_error(ErrorCode::kInvalidArgument,
                          "deghost",
                          "reference frame " + std::to_string(params.reference) +
                              " out of range (" + std::to_string(n) + " frames)");
    }
    if (n > 255) {
        return make_error(ErrorCode::kInvalidArgument, "deghost", "at most 255 frames");
    }
    const int w = frames[0].width;
    const int h = frames[0].height;
    const int nc = frames[0].channels;
    const int levels = frames[0].levels();
    const CodeScale scale = make_scale(response, merge, levels, nc);
    const FrameReader reader(frames, merge);

    DeghostResult out;
    DeghostReport& report = out.report;
    report.reference =
        params.reference >= 0 ? params.reference : best_exposed(frames, merge, scale);
    const int ref = report.reference;
    NoiseModel noise =
        params.noise
            ? *params.noise
            : fit_noise(frames, exposures, reader, scale, ref, params.noise_samples, &report.note);
    noise.photon *= params.noise_scale;
    noise.read *= params.noise_scale;
    noise.relative *= params.noise_scale;
    report.noise = noise;
    const std::vector<CodeEntry> entries = build_entries(exposures, scale, noise, nc);
    const size_t table = static_cast<size_t>(levels);
    auto entry = [&](size_t k, int c, int z) -> const CodeEntry& {
        return entries[(k * nc + static_cast<size_t>(c)) * table + static_cast<size_t>(z)];
    };

    // Chains outwards from the reference in exposure order (eq. D3's anchors).
    const detail::ExposureOrder chain = detail::exposure_order(exposures, ref);
    const std::vector<int>& order = chain.order;
    const int ref_pos = chain.reference_position;

    std::vector<Plane<float>> weight(static_cast<size_t>(n));
    weight[static_cast<size_t>(ref)] = Plane<float>(w, h, 1.0f);
    report.rejected_fraction.assign(static_cast<size_t>(n), 0.0);
    report.noise_factor.assign(static_cast<size_t>(n), 1.0);
    // A clamp on d² so that one outlying sample cannot reject a whole patch alone.
    const float d2_max = static_cast<float>(4.0 * params.reject);
    std::vector<uint8_t> anchor(frames[0].pixel_count() * nc);
    Plane<float> sum_d2(w, h);
    Plane<float> count(w, h);

    auto run_chain = [&](int step) {
        std::fill(anchor.begin(), anchor.end(), static_cast<uint8_t>(ref));
        for (int pos = ref_pos + step; pos >= 0 && pos < n; pos += step) {
            const size_t k = static_cast<size_t>(order[static_cast<size_t>(pos)]);
            // Per-frame calibration of the test (Granados et al.'s point that the noise must be
            // known per image): over the samples that both frames expose well, the upper
            // quartile of d² should be that of χ²₁ (1.32) if the model holds; where it is larger
            // (a response that fits some exposures worse than the reference, film or JPEG
            // processing that differs between frames, heavy tails) every d² of the frame is
            // divided by the ratio. Moving objects, fewer than a quarter of the samples, barely
            // move the quartile.
            std::vector<float> point_d2;
            const int grid =
                std::max(1, static_cast<int>(std::sqrt(static_cast<double>(w) * h / 100000.0)));
            for (int y = 0; y < h; y += grid) {
                for (int x = 0; x < w; x += grid) {
                    const size_t base = (static_cast<size_t>(y) * w + x) * nc;
                    for (int c = 0; c < nc; ++c) {
                        const int zk = reader.code(k, x, y, c);
                        const size_t a = anchor[base + static_cast<size_t>(c)];
                        const int za = reader.code(a, x, y, c);
                        if (zk < 0 || za < 0 || !entry(k, c, zk).point || !entry(a, c, za).point) {
                            continue;
                        }
                        const CodeEntry& ek = entry(k, c, zk);
                        const CodeEntry& ea = entry(a, c, za);
                        const float gap = ek.lo - ea.lo;
                        point_d2.push_back(gap * gap / (ek.var + ea.var));
                    }
                }
            }
            float calib = 1.0f;
            if (point_d2.size() >= 100) {
                auto q3 = point_d2.begin() + static_cast<std::ptrdiff_t>(point_d2.size() * 3 / 4);
                std::nth_element(point_d2.begin(), q3, point_d2.end());
                calib = std::max(1.0f, *q3 / kChi2Quartile3);
            }
            report.noise_factor[k] = calib;
            const float inv_calib = 1.0f / calib;
            // d² summed over the channels both frames see, and how many they are.
            tbb::parallel_for(0, h, [&](int y) {
                auto* sd = sum_d2.ptr(y);
                auto* cn = count.ptr(y);
                for (int x = 0; x < w; ++x) {
                    float acc = 0.0f;
                    float seen = 0.0f;
                    const size_t base = (static_cast<size_t>(y) * w + x) * nc;
                    for (int c = 0; c < nc; ++c) {
                        const int zk = reader.code(k, x, y, c);
                        const size_t a = anchor[base + static_cast<size_t>(c)];
                        const int za = reader.code(a, x, y, c);
                        if (zk < 0 || za < 0) {
                            continue;
                        }
                        const CodeEntry& ek = entry(k, c, zk);
                        const CodeEntry& ea = entry(a, c, za);
                        const float gap = std::max({0.0f, ek.lo - ea.hi, ea.lo - ek.hi});
                        acc += std::min(d2_max, inv_calib * gap * gap / (ek.var + ea.var));
                        seen += 1.0f;
                    }
                    sd[x] = acc;
                    cn[x] = seen;
                }
            });
            const Plane<float> m_sum = detail::box_sum(sum_d2, params.patch_radius);
            const Plane<float> m_count = detail::box_sum(count, params.patch_radius);
            Plane<float> wk(w, h);
            for (int y = 0; y < h; ++y) {
                const auto* s = m_sum.ptr(y);
                const auto* cnt = m_count.ptr(y);
                auto* o = wk.ptr(y);
                for (int x = 0; x < w; ++x) {
                    // No sample both frames see: nothing to test, keep (the merge's own weights
                    // decide).
                    o[x] = cnt[x] > 0.0f ? smoothstep_weight(s[x] / cnt[x],
                                                             static_cast<float>(params.accept),
                                                             static_cast<float>(params.reject))
                                         : 1.0f;
                }
            }
            if (params.dilate > 0) {
                wk = detail::disc_filter(wk, params.dilate, true);
            }
            if (params.smooth_sigma > 0.0) {
                wk = detail::gaussian_blur(wk, params.smooth_sigma);
            }
            // Move censored anchors on to this frame where it is kept and well exposed. An
            // anchor is thus always a frame kept at that pixel, so agreeing with it is evidence
            // (its weight is not multiplied in: soft weights of 0.8-0.95 multiplied along the
            // chain of a 16-frame stack rejected static pixels of the middle frames).
            size_t covered = 0;
            size_t rejected = 0;
            for (int y = 0; y < h; ++y) {
                auto* o = wk.ptr(y);
                for (int x = 0; x < w; ++x) {
                    const size_t base = (static_cast<size_t>(y) * w + x) * nc;
                    bool seen = false;
                    for (int c = 0; c < nc; ++c) {
                        seen = seen || reader.code(k, x, y, c) >= 0;
                    }
                    o[x] = std::clamp(o[x], 0.0f, 1.0f);
                    if (seen) {
                        ++covered;
                        rejected += o[x] < 0.5f;
                    }
                    if (o[x] < 0.5f) {
                        continue;
                    }
                    for (int c = 0; c < nc; ++c) {
                        uint8_t& a = anchor[base + static_cast<size_t>(c)];
                        const int za = reader.code(a, x, y, c);
                        const int zk = reader.code(k, x, y, c);
                        if (zk >= 0 && entry(k, c, zk).point &&
                            (za < 0 || !entry(a, c, za).point)) {
                            a = static_cast<uint8_t>(k);
                        }
                    }
                }
            }
            report.rejected_fraction[k] =
                covered > 0 ? static_cast<double>(rejected) / static_cast<double>(covered) : 0.0;
            weight[k] = std::move(wk);
        }
    };
    hdr::detail::run_in_arena(params.threads, [&] {
        run_chain(-1);
        run_chain(+1);
    });

    out.weights.reserve(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
        const Plane<float>& wk = weight[static_cast<size_t>(k)];
        const int wc = merge.frame_weights.empty()
                           ? 1
                           : merge.frame_weights[static_cast<size_t>(k)].channels();
        Image im(w, h, wc);
        for (int y = 0; y < h; ++y) {
            const auto* src = wk.ptr(y);
            float* dst = im.row(y);
            const float* own = merge.frame_weights.empty()
                                   ? nullptr
                                   : merge.frame_weights[static_cast<size_t>(k)].row(y);
            for (int x = 0; x < w; ++x) {
                for (int c = 0; c < wc; ++c) {
                    const size_t i = static_cast<size_t>(x) * wc + c;
                    dst[i] = own ? own[i] * src[x] : src[x];
                }
            }
        }
        out.weights.push_back(std::move(im));
    }
    return out;
}

Result<Image> rank_motion_mask(std::span<const CodeImage> frames,
                               std::span<const double> exposures,
                               const MergeParams& merge,
                               int reference,
                               double threshold,
                               int dilate) {
    HDR_CHECK(frames.size() == exposures.size())
        << frames.size() << " frames, " << exposures.size() << " exposures";
    if (!(threshold > 0.0 && threshold < 1.0) || dilate < 0 || dilate > 64) {
        return make_error(ErrorCode::kInvalidArgument,
                          "motion mask",
                          "threshold must be in (0, 1) and dilate in 0..64");
    }
    if (frames.empty()) {
        return make_error(ErrorCode::kInvalidData, "", "no frames");
    }
    const ResponseCurve linear = ResponseCurve::linear(frames[0].levels());
    HDR_RETURN_IF_ERROR(detail::check_merge_inputs(frames, exposures, linear, merge));
    const int n = static_cast<int>(frames.size());
    if (reference >= n) {
        return make_error(ErrorCode::kInvalidArgument,
                          "motion mask",
                          "reference frame " + std::to_string(reference) + " out of range");
    }
    const int w = frames[0].width;
    const int h = frames[0].height;
    const int nc = frames[0].channels;
    const int top = frames[0].levels() - 1;
    const CodeScale scale = make_scale(linear, merge, top + 1, nc);
    const int ref = reference >= 0 ? reference : best_exposed(frames, merge, scale);
    // Per frame: grey (as Ward's bitmaps) and its cumulative histogram, so that a code's pixels
    // hold ranks [below(g), upto(g)] (its tie group). A pixel with a clipped channel may be
    // anywhere above its rank, [below(g), 1]; a dark one (grey under 6% of the range, where one
    // code of noise moves a dark frame's rank by several percent) anywhere below, [0, upto(g)].
    // Two frames disagree at a pixel by the gap between their intervals (0 when they overlap),
    // so a pixel clipped in one frame still counts against a frame that shows it darker.
    auto grey_at = [&](const CodeImage& f, int x, int y) {
        const uint16_t* p = f.data.data() + (static_cast<size_t>(y) * w + x) * nc;
        return nc == 3 ? (54u * p[0] + 183u * p[1] + 19u * p[2]) >> 8 : static_cast<unsigned>(p[0]);
    };
    auto clipped_at = [&](const CodeImage& f, int x, int y) {
        const uint16_t* p = f.data.data() + (static_cast<size_t>(y) * w + x) * nc;
        for (int c = 0; c < nc; ++c) {
            if (p[c] >= scale.z_top) {
                return true;
            }
        }
        return false;
    };
    const unsigned dark = static_cast<unsigned>(0.06 * top);
    std::vector<std::vector<float>> upto(static_cast<size_t>(n));
    tbb::parallel_for(0, n, [&](int k) {
        const CodeImage& f = frames[static_cast<size_t>(k)];
        std::vector<double> hist(static_cast<size_t>(top) + 1, 0.0);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                hist[grey_at(f, x, y)] += 1.0;
            }
        }
        std::vector<float>& u = upto[static_cast<size_t>(k)];
        u.resize(hist.size());
        double acc = 0;
        for (size_t i = 0; i < hist.size(); ++i) {
            acc += hist[i];
            u[i] = static_cast<float>(acc / f.pixel_count());
        }
    });

    struct Interval {
        float lo, hi;
    };

    auto interval = [&](int k, int x, int y) {
        const CodeImage& f = frames[static_cast<size_t>(k)];
        const std::vector<float>& u = upto[static_cast<size_t>(k)];
        const unsigned g = grey_at(f, x, y);
        const float below = g > 0 ? u[g - 1] : 0.0f;
        if (clipped_at(f, x, y)) {
            return Interval{below, 1.0f};
        }
        if (g <= dark) {
            return Interval{0.0f, u[g]};
        }
        return Interval{below, u[g]};
    };
    Plane<uint8_t> motion(w, h, 0);
    constexpr int kBoxRadius = 3;  // 7×7 patches
    for (int k = 0; k < n; ++k) {
        if (k == ref) {
            continue;
        }
        const Shift sk = merge.shifts.empty() ? Shift{} : merge.shifts[static_cast<size_t>(k)];
        const Shift sr = merge.shifts.empty() ? Shift{} : merge.shifts[static_cast<size_t>(ref)];
        Plane<float> diff(w, h);
        Plane<float> seen(w, h);
        tbb::parallel_for(0, h, [&](int y) {
            auto* d = diff.ptr(y);
            auto* s = seen.ptr(y);
            for (int x = 0; x < w; ++x) {
                d[x] = 0.0f;
                s[x] = 0.0f;
                const int kx = x - sk.dx;
                const int ky = y - sk.dy;
                const int rx = x - sr.dx;
                const int ry = y - sr.dy;
                if (kx < 0 || ky < 0 || kx >= w || ky >= h || rx < 0 || ry < 0 || rx >= w ||
                    ry >= h) {
                    continue;
                }
                const Interval ik = interval(k, kx, ky);
                const Interval ir = interval(ref, rx, ry);
                d[x] = std::max({0.0f, ik.lo - ir.hi, ir.lo - ik.hi});
                s[x] = 1.0f;
            }
        });
        diff = detail::box_sum(diff, kBoxRadius);
        seen = detail::box_sum(seen, kBoxRadius);
        // The pair's own level of disagreement: real stacks differ everywhere a little
        // (noise, film, JPEG, sub-pixel registration; on the Memorial stack a fixed
        // threshold flagged 95% of the pixels). A pixel is flagged when its patch differs by
        // more than `threshold` and by more than 4 times the pair's median patch difference.
        std::vector<float> means;
        means.reserve(static_cast<size_t>(w) * h / 16 + 1);
        for (int y = 0; y < h; y += 4) {
            const auto* d = diff.ptr(y);
            const auto* s = seen.ptr(y);
            for (int x = 0; x < w; x += 4) {
                if (s[x] > 0.0f) {
                    means.push_back(d[x] / s[x]);
                }
            }
        }
        float limit = static_cast<float>(threshold);
        if (!means.empty()) {
            auto mid = means.begin() + static_cast<std::ptrdiff_t>(means.size() / 2);
            std::nth_element(means.begin(), mid, means.end());
            limit = std::max(limit, 4.0f * *mid);
        }
        for (int y = 0; y < h; ++y) {
            const auto* d = diff.ptr(y);
            const auto* s = seen.ptr(y);
            auto* m = motion.ptr(y);
            for (int x = 0; x < w; ++x) {
                if (s[x] > 0.0f && d[x] > limit * s[x]) {
                    m[x] = 255;
                }
            }
        }
    }
    if (dilate > 0) {
        motion = detail::disc_filter(motion, dilate, false);
    }
    Image out(w, h, 1);
    for (int y = 0; y < h; ++y) {
        const auto* m = motion.ptr(y);
        float* o = out.row(y);
        for (int x = 0; x < w; ++x) {
            o[x] = m[x] ? 1.0f : 0.0f;
        }
    }
    return out;
}

Image ghost_mask(const DeghostResult& result) {
    const std::vector<Image>& ws = result.weights;
    HDR_CHECK(ws.size() >= 2) << ws.size() << " weight maps";
    const int w = ws[0].width();
    const int h = ws[0].height();
    Image mask(w, h, 1);
    const float inv = 1.0f / static_cast<float>(ws.size() - 1);
    for (size_t k = 0; k < ws.size(); ++k) {
        HDR_CHECK(ws[k].width() == w && ws[k].height() == h);
        if (static_cast<int>(k) == result.report.reference) {
            continue;
        }
        const int wc = ws[k].channels();
        for (int y = 0; y < h; ++y) {
            const float* src = ws[k].row(y);
            float* dst = mask.row(y);
            for (int x = 0; x < w; ++x) {
                dst[x] += (1.0f - std::clamp(src[static_cast<size_t>(x) * wc], 0.0f, 1.0f)) * inv;
            }
        }
    }
    return mask;
}

}  // namespace hdr::merge
