// SPDX-License-Identifier: MIT
// Ward Larson, Rushmeier & Piatko 1997, histogram adjustment (steps 2-5 of ward_histogram.h)
// and the per-pixel pass that applies the human visibility model (step 6). See the header for
// the steps, their constants and the pcond routines they follow. tonemap_ward_impl (at the end)
// runs them in order: foveal_scan (steps 1-2), sample_histogram (3), worth_doing (pcond's
// check2do), compute_veil (glare, in ward_human.cpp), find_mapping with apply_ceiling (4-5),
// build_acuity_pyramid (acuity), then PixelPass over bands of rows (6-7 per pixel).

#include "hdr/tonemap/ward_histogram.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"
#include "hdr/tonemap/ward_rows.h"

#include "core/huge_pages_impl.h"
#include "tonemap/tonemap_impl.h"
#include "tonemap/ward_impl.h"

namespace hdr::tonemap {

Result<void> WardParams::validate() const {
    std::ostringstream os;
    if (!(ld_min > 0.0 && std::isfinite(ld_min))) {
        os << "ld-min " << ld_min << " cd/m2 must be positive";
    } else if (!(ld_max > ld_min && std::isfinite(ld_max))) {
        os << "ld-max " << ld_max << " cd/m2 must exceed ld-min " << ld_min;
    } else if (fov_degrees && !(*fov_degrees > 0.0 && *fov_degrees <= 360.0)) {
        os << "field of view " << *fov_degrees << " degrees is outside (0, 360]";
    } else if (scale && !(*scale > 0.0 && std::isfinite(*scale))) {
        os << "scale " << *scale << " must be positive";
    } else if (threads < 0) {
        os << "threads " << threads << " is negative";
    } else if ((display.transfer == TransferFunction::kPq ||
                display.transfer == TransferFunction::kHlg) &&
               ld_max > 10000.0) {
        os << "ld-max " << ld_max << " cd/m2 is above the 10000 cd/m2 that BT.2100 encodes";
    } else {
        // The display as the operator drives it (PQ and HLG take ld_min and ld_max).
        return detail::ward_display(*this, WardCurve{}).validate();
    }
    return make_error(ErrorCode::kInvalidArgument, "", os.str());
}

double WardCurve::display_luminance(double lw) const {
    if (black) {
        return ld_min;
    }
    if (linear) {
        // pcond's linear mode (linear_from_zero) shows Ld = s Lw down to black.
        return std::clamp(linear_scale * lw, linear_from_zero ? 0.0 : ld_min, ld_max);
    }
    if (!(lw > detail::kLumMin) || cdf.size() < 2) {
        return ld_min;
    }
    const double b = std::log(lw);
    if (b <= bw_min) {
        return ld_min;
    }
    if (b >= bw_max) {
        return ld_max;
    }
    // Eq. 4 with P interpolated linearly between the bin edges.
    const double bins = static_cast<double>(cdf.size() - 1);
    const double x = bins * (b - bw_min) / (bw_max - bw_min);
    const size_t i = std::min(static_cast<size_t>(x), cdf.size() - 2);
    const double f = x - static_cast<double>(i);
    const double p = cdf[i] * (1.0 - f) + cdf[i + 1] * f;
    return std::exp(std::log(ld_min) + p * (std::log(ld_max) - std::log(ld_min)));
}

double WardCurve::display_value(double lw) const {
    if (black) {
        return 0.0;
    }
    if (linear && linear_from_zero) {
        return std::clamp(linear_scale * lw / ld_max, 0.0, 1.0);
    }
    const double ld = display_luminance(lw);
    return std::clamp((ld - ld_min) / (ld_max - ld_min), 0.0, 1.0);
}

namespace detail {

DisplayParams ward_display(const WardParams& params, const WardCurve& curve) {
    DisplayParams d = params.display;
    // The display model of step 7: v = 0 shows Ld_min and v = 1 Ld_max (pcond's linear mode:
    // v = Ld / Ld_max, black at 0); PQ and HLG encode that light.
    d.peak_luminance = params.ld_max;
    d.black_luminance = curve.linear && curve.linear_from_zero ? 0.0 : params.ld_min;
    return d;
}

BrightnessHistogram build_histogram(const std::vector<float>& foveal,
                                    const std::vector<float>& points) {
    BrightnessHistogram h;
    h.bins.assign(kHistogramBins, 0.0);
    double lwmin = 1e300;
    double lwmax = 0.0;
    for (const auto* set : {&foveal, &points}) {
        for (float l : *set) {
            lwmin = std::min(lwmin, static_cast<double>(l));
            lwmax = std::max(lwmax, static_cast<double>(l));
        }
    }
    h.lw_min = lwmin;
    h.lw_max = lwmax;
    if (!(lwmax > kLumMin)) {
        return h;  // nothing visible
    }
    // Bounds as pcond: 1% headroom at the top; at the bottom either the visibility floor or
    // the sampled minimum widened by one (nearly empty) bin so that the darkest samples do not
    // sit on the edge where the mapping is pinned to Ld_min.
    double top = std::min(lwmax * 1.01, kLumMax);
    h.bw_max = std::log(top);
    double bottom;
    if (lwmin < kLumMin) {
        bottom = kLumMin;
        h.bw_min = std::log(kLumMin);
    } else {
        h.bw_min = h.bw_max - (h.bw_max - std::log(lwmin)) * kHistogramBins / (kHistogramBins - 1);
        bottom = std::exp(h.bw_min);
    }
    const double inv = kHistogramBins / (h.bw_max - h.bw_min);
    // pcond3.c comphist leaves out samples below lwmin + FTINY and from lwmax - FTINY up
    // (FTINY = 1e-7 cd/m², absolute: on night scenes whose histogram starts at LMIN that drops
    // everything below 2e-7 cd/m²).
    constexpr double kFtiny = 1e-7;
    auto add = [&](double l, double w) {
        if (l < bottom + kFtiny || l >= top - kFtiny) {
            return;
        }
        const double b = std::log(l);
        const int i = std::clamp(static_cast<int>((b - h.bw_min) * inv), 0, kHistogramBins - 1);
        h.bins[static_cast<size_t>(i)] += w;
        h.total += w;
        h.bw_avg += w * b;
    };
    for (float l : foveal) {
        add(l, 1.0);
    }
    // The point samples together weigh as much as the foveal samples (pcond).
    const double wp = points.empty() ? 0.0 : std::max(h.total, 1.0) / points.size();
    for (float l : points) {
        add(l, wp);
    }
    if (h.total <= 0.0) {
        // Only possible when every sample sits at the top edge: one bin holds the scene.
        h.bins.back() = 1.0;
        h.total = 1.0;
        h.bw_avg = h.bw_max;
    }
    h.bw_avg /= h.total;
    if (lwmin >= kLumMin) {
        // "Add false samples at bottom" (pcond): half the lowest populated bin moves into the
        // padding bin below it.
        h.bins[1] *= 0.5;
        h.bins[0] += h.bins[1];
    }
    h.empty = false;
    return h;
}

namespace {

void make_cdf(const std::vector<double>& bins, std::vector<double>* cdf, double* total) {
    *total = 0.0;
    for (double b : bins) {
        *total += b;
    }
    cdf->assign(bins.size() + 1, 0.0);
    double sum = 0.0;
    for (size_t i = 0; i < bins.size(); ++i) {
        (*cdf)[i] = *total > 0.0 ? sum / *total : 0.0;
        sum += bins[i];
    }
    cdf->back() = 1.0;
}

}  // namespace

bool apply_ceiling(const BrightnessHistogram& hist,
                   bool contrast,
                   const WardCompat& compat,
                   WardCurve* curve,
                   std::vector<double>* adjusted,
                   int* iterations) {
    std::vector<double> mod = hist.bins;
    const double db = (hist.bw_max - hist.bw_min) / kHistogramBins;
    const double bld_range = std::log(curve->ld_max) - std::log(curve->ld_min);
    curve->linear = false;
    curve->bw_min = hist.bw_min;
    curve->bw_max = hist.bw_max;
    *iterations = 0;
    double trimmings = 0.0;
    double mtotal = 0.0;
    // The paper's iterative ceiling (pcond3.c mkbrmap): trim every bin to the ceiling of the
    // current mapping until what one pass cuts off is within the tolerance. The ceiling
    // (pcond3.c clampf, T from the current total) is
    //   T Δb · ratio · Lw / (Ld (ln Ld_max - ln Ld_min)),
    // ratio = Ld / Lw (linear: the bound reduces to T Δb / (ln Ld_max - ln Ld_min)) or
    // ΔLt(Ld) / ΔLt(Lw) (contrast), Ld from the current cumulative distribution.
    // The loop ends when a pass trims at most 2.5% of the original total (the paper's
    // pseudo-code: the tolerance is fixed before the loop) or, with
    // compat.ceiling_current_total, of the total before this pass (pcond3.c mkbrmap,
    // `trimmings > mhistot*CVRATIO`), which never stops earlier.
    // 1000 passes is far beyond the few dozen real histograms need; it only guards the loop.
    const double tolerance = hist.total * kCeilingTolerance;
    do {
        make_cdf(mod, &curve->cdf, &mtotal);
        if (mtotal <= hist.total * kCeilingTolerance) {
            return false;
        }
        const double tdb = mtotal * db;
        trimmings = 0.0;
        for (size_t i = 0; i < mod.size(); ++i) {
            const double lw = std::exp(hist.bw_min + (static_cast<double>(i) + 0.5) * db);
            const double ld = curve->display_luminance(lw);
            const double ratio =
                contrast ? threshold_vs_intensity(ld) / threshold_vs_intensity(lw) : ld / lw;
            const double ceiling = tdb * ratio * lw / (ld * bld_range);
            if (mod[i] > ceiling) {
                trimmings += mod[i] - ceiling;
                mod[i] = ceiling;
            }
        }
        ++*iterations;
    } while (trimmings > (compat.ceiling_current_total ? mtotal * kCeilingTolerance : tolerance) &&
             *iterations < 1000);
    // The paper maps with the final, trimmed histogram; pcond (compat.cdf_before_last_trim)
    // keeps the distribution made at the top of the last pass, before its trimming.
    if (!compat.cdf_before_last_trim) {
        make_cdf(mod, &curve->cdf, &mtotal);
    }
    *adjusted = std::move(mod);
    return true;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Linear interpolation weights from a grid of `n` cell-centred samples to `out` pixels with
// the half-pixel convention, extrapolated linearly over the outer half sample as pcond's
// interpolations do (pcond4.c addveil, acuscan, ascanval: the index is truncated and kept
// below n - 1, the weight is not clamped).
struct Axis {
    std::vector<int> i0;
    std::vector<int> i1;
    std::vector<float> t;  // weight of i1
};

struct GridPosition {
    int i0 = 0;
    int i1 = 0;
    double t = 0.0;  // weight of i1, in (-0.5, 1.5) at the edges
};

// Position u (in samples, cell-centred) on a grid of n samples, pcond's way.
GridPosition grid_position(double u, int n) {
    GridPosition p;
    if (n <= 1) {
        return p;
    }
    p.i0 = std::clamp(static_cast<int>(u), 0, n - 2);  // truncation: -0.5 < u < 0 gives 0
    p.i1 = p.i0 + 1;
    p.t = u - p.i0;
    return p;
}

// Source coordinate of output pixel x is (x + 0.5) * scale - 0.5 on a grid of n samples.
Axis make_axis_scaled(int out, int n, double scale) {
    Axis a;
    a.i0.resize(static_cast<size_t>(out));
    a.i1.resize(static_cast<size_t>(out));
    a.t.resize(static_cast<size_t>(out));
    for (int x = 0; x < out; ++x) {
        const GridPosition p = grid_position((x + 0.5) * scale - 0.5, n);
        a.i0[static_cast<size_t>(x)] = p.i0;
        a.i1[static_cast<size_t>(x)] = p.i1;
        a.t[static_cast<size_t>(x)] = static_cast<float>(p.t);
    }
    return a;
}

Axis make_axis(int out, int n) {
    return make_axis_scaled(out, n, static_cast<double>(n) / out);
}

// Runs of output pixels that interpolate between the same two grid samples, so that the
// upsampling loop inside a run is a plain vectorisable a0 + t (a1 - a0).
struct Segment {
    int x0 = 0;
    int x1 = 0;
    int i0 = 0;
    int i1 = 0;
};

std::vector<Segment> make_segments(const Axis& a) {
    std::vector<Segment> s;
    for (size_t x = 0; x < a.i0.size(); ++x) {
        if (s.empty() || s.back().i0 != a.i0[x] || s.back().i1 != a.i1[x]) {
            s.push_back({static_cast<int>(x), static_cast<int>(x), a.i0[x], a.i1[x]});
        }
        s.back().x1 = static_cast<int>(x) + 1;
    }
    return s;
}

// out[x] = row[i0 stride] + t[x] (row[i1 stride] - row[i0 stride]) over the whole axis.
void upsample(
    const std::vector<Segment>& segs, const Axis& a, const float* row, int stride, float* out) {
    const float* t = a.t.data();
    for (const Segment& s : segs) {
        const float a0 = row[static_cast<size_t>(s.i0) * stride];
        const float d = row[static_cast<size_t>(s.i1) * stride] - a0;
        for (int x = s.x0; x < s.x1; ++x) {
            out[x] = a0 + t[x] * d;
        }
    }
}

// out = a + t (b - a), elementwise.
void lerp_rows(const float* a, const float* b, float t, float* out, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        out[i] = a[i] + t * (b[i] - a[i]);
    }
}

// The row loops below take __restrict planes and use only arithmetic, min/max and selects of
// plain values, so that GCC vectorises them without alias checks. (A select between a
// quotient and a constant is not vectorised under GCC's default -ftrapping-math: the division
// gets sunk into a branch. So quotients are computed unconditionally, in loops of their own.)

// min(1, max(0, v)) on the float's bits (integer operations, which GCC vectorises where it
// keeps float compare-and-select as branches); NaN becomes 0 or 1.
inline float clamp01(float v) {
    int32_t i = std::bit_cast<int32_t>(v);
    i &= ~(i >> 31);                       // negative -> +0
    i = std::min(i, int32_t{0x3F800000});  // above 1 -> 1 (positive floats order as ints)
    return std::bit_cast<float>(i);
}

// c ? a : b on the bits (both computed unconditionally).
inline float select(bool c, float a, float b) {
    const uint32_t m = 0u - static_cast<uint32_t>(c);
    return std::bit_cast<float>((std::bit_cast<uint32_t>(a) & m) |
                                (std::bit_cast<uint32_t>(b) & ~m));
}

// c = keep c + veil, one plane.
void add_veil_row(float* __restrict c, const float* __restrict veil, float keep, int n) {
    for (int x = 0; x < n; ++x) {
        c[x] = keep * c[x] + veil[x];
    }
}

// Colour loss (pcond3.c scotscan): below kTopMesopic (`scale` turns pixel units into cd/m²)
// the colour fades linearly in luminance to the scotopic grey 0.062 R + 0.608 G + 0.330 B,
// reached at kBotMesopic. Above kTopMesopic the colour weight is 1 to within a float ulp (no
// comparison, so that the loop vectorises; pcond too leaves weights above 1 - 1e-6 alone).
void colour_loss_row(float* __restrict r,
                     float* __restrict g,
                     float* __restrict b,
                     float scale,
                     const LumaWeights& lw,
                     int n) {
    const float wr = lw.r;
    const float wg = lw.g;
    const float wb = lw.b;
    constexpr float kBot = static_cast<float>(kBotMesopic);
    constexpr float kInvSpan = static_cast<float>(1.0 / (kTopMesopic - kBotMesopic));
    for (int x = 0; x < n; ++x) {
        const float l = scale * (wr * r[x] + wg * g[x] + wb * b[x]);
        const float kc = clamp01((l - kBot) * kInvSpan);
        const float scot = (1.0f - kc) * (0.062f * r[x] + 0.608f * g[x] + 0.330f * b[x]);
        r[x] = kc * r[x] + scot;
        g[x] = kc * g[x] + scot;
        b[x] = kc * b[x] + scot;
    }
}

void luma_row(const float* __restrict r,
              const float* __restrict g,
              const float* __restrict b,
              float* __restrict y,
              const LumaWeights& lw,
              int n) {
    const float wr = lw.r;
    const float wg = lw.g;
    const float wb = lw.b;
    for (int x = 0; x < n; ++x) {
        y[x] = wr * r[x] + wg * g[x] + wb * b[x];
    }
}

// Scales each colour by dv / Y (hue kept). Y = 0 only for black (the channels are >= 0), which
// stays black: 0 times the finite dv / 1e-30.
void scale_row(float* __restrict r,
               float* __restrict g,
               float* __restrict b,
               const float* __restrict y,
               const float* __restrict dv,
               int n) {
    for (int x = 0; x < n; ++x) {
        const float m = dv[x] / std::max(y[x], 1e-30f);
        r[x] *= m;
        g[x] *= m;
        b[x] *= m;
    }
}

// fit_gamut (tonemap_impl.h) over planar rows with display luminance y; `t` is scratch.
// Returns how many pixels it changed. Over the gamut (max > 1) with y < 1 the colour moves
// towards (y, y, y) until max = 1; with y >= 1 it becomes white.
size_t fit_gamut_row(float* __restrict r,
                     float* __restrict g,
                     float* __restrict b,
                     const float* __restrict y,
                     float* __restrict t,
                     int n) {
    for (int x = 0; x < n; ++x) {
        const float mx = std::max(r[x], std::max(g[x], b[x]));
        t[x] = (1.0f - y[x]) / std::max(mx - y[x], 1e-30f);
    }
    size_t changed = 0;
    for (int x = 0; x < n; ++x) {
        const float mx = std::max(r[x], std::max(g[x], b[x]));
        const bool over = mx > 1.0f;
        const float yl = y[x];
        const bool white = yl >= 1.0f;
        const float tt = select(white, 0.0f, t[x]);
        const float rr = select(white, 1.0f, clamp01(yl + tt * (r[x] - yl)));
        const float gg = select(white, 1.0f, clamp01(yl + tt * (g[x] - yl)));
        const float bb = select(white, 1.0f, clamp01(yl + tt * (b[x] - yl)));
        r[x] = select(over, rr, r[x]);
        g[x] = select(over, gg, g[x]);
        b[x] = select(over, bb, b[x]);
        changed += over ? 1u : 0u;
    }
    return changed;
}

// GamutMapping::kClip over planar rows: each channel clipped to [0, 1]; returns how many
// pixels had a channel above 1.
size_t clip_gamut_row(float* __restrict r, float* __restrict g, float* __restrict b, int n) {
    size_t over = 0;
    for (int x = 0; x < n; ++x) {
        over += std::max(r[x], std::max(g[x], b[x])) > 1.0f ? 1u : 0u;
        r[x] = clamp01(r[x]);
        g[x] = clamp01(g[x]);
        b[x] = clamp01(b[x]);
    }
    return over;
}

// Planar copy of one input row of nc channels (grey: R = G = B).
void deinterleave_row(const float* __restrict p,
                      int nc,
                      float* __restrict r,
                      float* __restrict g,
                      float* __restrict b,
                      int n) {
    if (nc == 3) {
        for (int x = 0; x < n; ++x) {
            r[x] = p[3 * x];
            g[x] = p[3 * x + 1];
            b[x] = p[3 * x + 2];
        }
    } else if (nc == 4) {
        for (int x = 0; x < n; ++x) {
            r[x] = p[4 * x];
            g[x] = p[4 * x + 1];
            b[x] = p[4 * x + 2];
        }
    } else {
        for (int x = 0; x < n; ++x) {
            r[x] = g[x] = b[x] = p[x];
        }
    }
}

// Step 2 and the scan for bad pixels in one pass over the picture (it is read once instead of
// twice; the pass is memory-bound on 10-megapixel images). Foveal sample (i, j) is the plain
// average of the pixels in its box [x_i, x_i+1) x [y_j, y_j+1), x_i = ceil(i w / fvx), as
// pcond's box filter (pcond.c getfovimg runs pfilt -1 -b). Bad channels (NaN, ±inf, negative) count
// as 0, as after sanitising; faults are counted as scan_faults does. Foveal rows are summed in
// parallel, each in a fixed order, so the result does not depend on the thread count.
struct FovealScan {
    cv::Mat foveal;  // CV_32FC3 (grey input: R = G = B)
    InputFaults faults;
};

// True when every colour channel of the row is finite and >= 0 (branch-free, vectorised).
bool row_is_clean(const float* __restrict p, int w, int nc) {
    if (nc == 4) {
        bool ok = true;
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < 3; ++c) {
                const float v = p[4 * x + c];
                ok &= v >= 0.0f && v <= std::numeric_limits<float>::max();
            }
        }
        return ok;
    }
    int bad = 0;
    const size_t n = static_cast<size_t>(w) * nc;
    for (size_t i = 0; i < n; ++i) {
        const float v = p[i];
        bad |= static_cast<int>(!(v >= 0.0f)) |
               static_cast<int>(v > std::numeric_limits<float>::max());
    }
    return bad == 0;
}

// Sample i covers the pixels x with i <= x fvx / w < i + 1, as pfilt's box filter
// (pf3.c dobox: x_c x - (c + .5) in [-.5, .5)), i.e. from ceil(i w / fvx).
int foveal_edge(int i, int n, int count) {
    return static_cast<int>((static_cast<int64_t>(i) * n + count - 1) / count);
}

std::vector<int> foveal_column_edges(int w, int fvx) {
    std::vector<int> xb(static_cast<size_t>(fvx) + 1);
    for (int i = 0; i <= fvx; ++i) {
        xb[static_cast<size_t>(i)] = foveal_edge(i, w, fvx);
    }
    return xb;
}

// Adds picture row `p` (w pixels of nc channels) to the foveal row sums `acc` (3 per sample):
// per sample a float sum along the row, then added to the double sum. Bad channels count as 0
// unless the row is known clean (`f` null: the caller sanitised it). Both paths (whole picture,
// rows streamed) sum each foveal row in this order, so they agree bit for bit.
void add_foveal_row(
    const float* p, int w, int nc, const std::vector<int>& xb, double* acc, InputFaults* f) {
    const int cstep = nc >= 3 ? 1 : 0;
    const int cc = std::min(nc, 3);
    const int fvx = static_cast<int>(xb.size()) - 1;
    const bool clean = f == nullptr || row_is_clean(p, w, nc);
    auto ok = [clean](float v) {
        return clean || (v >= 0.0f && v <= std::numeric_limits<float>::max()) ? v : 0.0f;
    };
    if (!clean) {
        for (int x = 0; x < w; ++x) {
            count_pixel_faults(p + static_cast<size_t>(x) * nc, cc, f);
        }
    }
    for (int i = 0; i < fvx; ++i) {
        float s0 = 0.0f;
        float s1 = 0.0f;
        float s2 = 0.0f;
        const float* q = p + static_cast<size_t>(xb[static_cast<size_t>(i)]) * nc;
        for (int x = xb[static_cast<size_t>(i)]; x < xb[static_cast<size_t>(i) + 1]; ++x, q += nc) {
            s0 += ok(q[0]);
            s1 += ok(q[cstep]);
            s2 += ok(q[2 * cstep]);
        }
        acc[3 * static_cast<size_t>(i)] += s0;
        acc[3 * static_cast<size_t>(i) + 1] += s1;
        acc[3 * static_cast<size_t>(i) + 2] += s2;
    }
}

// The float sums of add_foveal_row for a clean row (`sums`: 3 per foveal sample), for the band
// path, which makes them in parallel and adds them to the double sums in row order: the same
// arithmetic as add_foveal_row, so both paths agree bit for bit.
void foveal_row_sums(const float* p, int nc, const std::vector<int>& xb, float* sums) {
    const int cstep = nc >= 3 ? 1 : 0;
    const int fvx = static_cast<int>(xb.size()) - 1;
    for (int i = 0; i < fvx; ++i) {
        float s0 = 0.0f;
        float s1 = 0.0f;
        float s2 = 0.0f;
        const float* q = p + static_cast<size_t>(xb[static_cast<size_t>(i)]) * nc;
        for (int x = xb[static_cast<size_t>(i)]; x < xb[static_cast<size_t>(i) + 1]; ++x, q += nc) {
            s0 += q[0];
            s1 += q[cstep];
            s2 += q[2 * cstep];
        }
        sums[3 * static_cast<size_t>(i)] = s0;
        sums[3 * static_cast<size_t>(i) + 1] = s1;
        sums[3 * static_cast<size_t>(i) + 2] = s2;
    }
}

// Foveal row j from its sums over picture rows [y0, y1).
void finish_foveal_row(
    const double* acc, const std::vector<int>& xb, int y0, int y1, cv::Vec3f* d) {
    const int fvx = static_cast<int>(xb.size()) - 1;
    for (int i = 0; i < fvx; ++i) {
        const double n = static_cast<double>(y1 - y0) *
                         (xb[static_cast<size_t>(i) + 1] - xb[static_cast<size_t>(i)]);
        for (int c = 0; c < 3; ++c) {
            d[i][c] = n > 0.0 ? static_cast<float>(acc[3 * static_cast<size_t>(i) + c] / n) : 0.0f;
        }
    }
}

FovealScan foveal_scan(const Image& im, int fvx, int fvy) {
    const int w = im.width();
    const int h = im.height();
    const int nc = im.channels();
    const std::vector<int> xb = foveal_column_edges(w, fvx);
    FovealScan out;
    out.foveal.create(fvy, fvx, CV_32FC3);
    std::vector<InputFaults> faults(static_cast<size_t>(fvy));
    tbb::parallel_for(tbb::blocked_range<int>(0, fvy), [&](const tbb::blocked_range<int>& r) {
        std::vector<double> acc(static_cast<size_t>(fvx) * 3);
        for (int j = r.begin(); j < r.end(); ++j) {
            std::fill(acc.begin(), acc.end(), 0.0);
            const int y0 = foveal_edge(j, h, fvy);
            const int y1 = foveal_edge(j + 1, h, fvy);
            for (int y = y0; y < y1; ++y) {
                add_foveal_row(im.row(y), w, nc, xb, acc.data(), &faults[static_cast<size_t>(j)]);
            }
            finish_foveal_row(acc.data(), xb, y0, y1, out.foveal.ptr<cv::Vec3f>(j));
        }
    });
    for (const InputFaults& f : faults) {
        out.faults.negative_pixels += f.negative_pixels;
        out.faults.nonfinite_pixels += f.nonfinite_pixels;
        out.faults.clamped_pixels += f.clamped_pixels;
    }
    return out;
}

// Consecutive rows [first, end) of a picture, `stride` floats apart: the whole picture, or a
// band of it read from a file (tonemap_ward_rows).
struct RowWindow {
    const float* base = nullptr;
    int first = 0;
    int end = 0;
    size_t stride = 0;

    const float* row(int y) const {
        HDR_DCHECK(y >= first && y < end)
            << "row " << y << " outside [" << first << ", " << end << ")";
        return base + static_cast<size_t>(y - first) * stride;
    }
};

RowWindow whole_picture(const Image& im) {
    return {im.data().data(),
            0,
            im.height(),
            static_cast<size_t>(im.width()) * static_cast<size_t>(im.channels())};
}

// Rows of the pyramid's level 1 (2x2 box averages of the picture) made on demand, so that the
// level needs no frame-sized buffer. The per-pixel pass overwrites the picture in place,
// row by row, one band of kBandRows rows per task: level-1 row j (picture rows 2j, 2j+1) can
// only be made from the picture while both rows are unwritten, i.e. for 2j >= the band's
// first row and 2j + 1 < its end. Output row y reads level rows about y/2 - 1 .. y/2 + 1, so
// only the rows near each band boundary fall outside; Level1Source makes those (4 per
// boundary) before the pass, Level1Rows the others inside the band. Streamed bands
// (tonemap_ward_rows) write elsewhere and carry kStreamMargin rows either side, so there every
// level-1 row is made from the band.
constexpr int kBandRows = 128;

void level1_row(const RowWindow& win, int nc, int j, int cols, float* out) {
    const float* a = win.row(2 * j);
    const float* b = win.row(2 * j + 1);
    for (int i = 0; i < cols; ++i) {
        const size_t p = static_cast<size_t>(2 * i) * nc;
        for (int c = 0; c < nc; ++c) {
            out[static_cast<size_t>(i) * nc + c] =
                0.25f * ((a[p + c] + a[p + nc + c]) + (b[p + c] + b[p + nc + c]));
        }
    }
}

class Level1Source {
public:
    Level1Source() = default;

    Level1Source(const RowWindow& picture, int nc, int cols, int rows, int band_rows)
        : cols_(cols), rows_(rows), band_rows_(band_rows) {
        const int h = picture.end;
        nb_ = (h + band_rows - 1) / band_rows;
        stride_ = static_cast<size_t>(cols) * nc;
        table_.resize(static_cast<size_t>(nb_) * kPerBoundary * stride_);
        for (int b = 1; b < nb_; ++b) {
            for (int k = 0; k < kPerBoundary; ++k) {
                const int j = first(b) + k;
                if (j >= 0 && j < rows_) {
                    level1_row(picture, nc, j, cols_, slot(b, k));
                }
            }
        }
    }

    /// Level-1 row j made before the pass, or nullptr if j is not near boundary `b`.
    const float* boundary_row(int b, int j) const {
        if (b <= 0 || b >= nb_) {
            return nullptr;
        }
        const int k = j - first(b);
        return k >= 0 && k < kPerBoundary ? slot(b, k) : nullptr;
    }

    int band_rows() const { return band_rows_; }

private:
    static constexpr int kPerBoundary = 4;  // j = y/2 - 2 .. y/2 + 1 at boundary row y

    int first(int b) const { return b * band_rows_ / 2 - 2; }

    float* slot(int b, int k) const {
        return const_cast<float*>(table_.data()) +
               (static_cast<size_t>(b) * kPerBoundary + k) * stride_;
    }

    int cols_ = 0;
    int rows_ = 0;
    int band_rows_ = 1;
    int nb_ = 0;
    size_t stride_ = 0;
    std::vector<float> table_;
};

// Rows a streamed band carries beyond the rows it maps, on either side: output row y reads
// level-1 rows made from picture rows y - 4 .. y + 3 (near the bottom edge, where the level's
// last two rows are extrapolated from, the furthest back).
constexpr int kStreamMargin = 4;

// One band's view of level 1: boundary rows from the source (in place), the others made into a
// three-row ring as the band advances (the rows it needs only ever move forward).
class Level1Rows {
public:
    /// `in_place`: the picture of `win` is being overwritten band by band (see Level1Source).
    Level1Rows(const Level1Source* in_place,
               const RowWindow& win,
               int nc,
               int cols,
               int height,
               int y0,
               int y1)
        : src_(in_place), win_(win), nc_(nc), cols_(cols), height_(height), y0_(y0), y1_(y1) {
        if (cols > 0) {
            const size_t stride = static_cast<size_t>(cols) * nc;
            for (auto& s : ring_) {
                s.data.resize(stride);
            }
        }
        band_ = in_place != nullptr ? y0 / std::max(1, in_place->band_rows()) : 0;
    }

    /// Level-1 row j for output row y of this band.
    const float* row(int j, int y) {
        if (src_ != nullptr) {
            if (const float* p = src_->boundary_row(band_, j)) {
                return p;
            }
            if (const float* p = src_->boundary_row(band_ + 1, j)) {
                return p;
            }
        }
        for (const Slot& s : ring_) {
            if (s.j == j) {
                return s.data.data();
            }
        }
        // Made from the picture: in place, both rows must still be unwritten (Level1Source).
        HDR_CHECK(src_ == nullptr ||
                  (2 * j >= y0_ && 2 * j >= y && (2 * j + 1 < y1_ || y1_ == height_)))
            << "level-1 row " << j << " for row " << y << " of band [" << y0_ << ", " << y1_ << ")";
        Slot& s = ring_[next_];
        next_ = (next_ + 1) % ring_.size();
        s.j = j;
        level1_row(win_, nc_, j, cols_, s.data.data());
        return s.data.data();
    }

private:
    struct Slot {
        int j = -1;
        std::vector<float> data;
    };

    const Level1Source* src_;
    const RowWindow& win_;
    int nc_;
    int cols_;
    int height_;
    int y0_;
    int y1_;
    int band_ = 0;
    std::array<Slot, 3> ring_;
    size_t next_ = 0;
};

// The stratified point samples of step 3: one uniformly placed pixel in each cell of a grid
// of about n cells, from a seeded generator (a serial loop: n is at most a few 10^5). Their
// positions (x, y) in drawing order, which depends only on the picture's size.
std::vector<std::pair<int, int>> point_positions(int w, int h, size_t n, uint64_t seed) {
    const double cell = std::sqrt(static_cast<double>(w) * h / static_cast<double>(n));
    const int gx = std::clamp(static_cast<int>(std::round(w / cell)), 1, w);
    const int gy = std::clamp(static_cast<int>(std::round(h / cell)), 1, h);
    Rng rng(seed, 0x7e57ab1e);
    std::vector<std::pair<int, int>> out;
    out.reserve(static_cast<size_t>(gx) * gy);
    for (int j = 0; j < gy; ++j) {
        const int y0 = static_cast<int>(static_cast<int64_t>(j) * h / gy);
        const int y1 = static_cast<int>(static_cast<int64_t>(j + 1) * h / gy);
        for (int i = 0; i < gx; ++i) {
            const int x0 = static_cast<int>(static_cast<int64_t>(i) * w / gx);
            const int x1 = static_cast<int>(static_cast<int64_t>(i + 1) * w / gx);
            const int x = x0 + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(x1 - x0)));
            const int y = y0 + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(y1 - y0)));
            out.emplace_back(x, y);
        }
    }
    return out;
}

// The luminance of a point sample, cd/m².
inline float point_luminance(const float* p, int nc, double scale, const LumaWeights& luma) {
    return static_cast<float>(scale * (nc >= 3 ? luma(p) : p[0]));
}

// How many point samples the histogram takes: 16 per foveal sample (pcond), at most one per
// pixel.
size_t point_count(const ViewGeometry& g, int w, int h) {
    return std::min(static_cast<size_t>(g.fvx) * g.fvy * 16, static_cast<size_t>(w) * h);
}

std::vector<float> point_samples(
    const Image& im, size_t n, double scale, const LumaWeights& luma, uint64_t seed) {
    std::vector<float> out;
    for (const auto& [x, y] : point_positions(im.width(), im.height(), n, seed)) {
        out.push_back(point_luminance(im.pixel(x, y), im.channels(), scale, luma));
    }
    return out;
}

// Pixels per degree at each foveal sample (for acuity): from the solid angle of a pixel,
// which for a perspective view shrinks by (1 + tx² + ty²)^(3/2) away from the centre.
double pixels_per_degree(const ViewGeometry& g, int w, int h, double fx, double fy) {
    if (!g.perspective) {
        return std::sqrt((w / g.fov_h) * (h / g.fov_v));
    }
    const double ex = 2.0 * std::tan(g.fov_h * kDeg / 2.0);
    const double ey = 2.0 * std::tan(g.fov_v * kDeg / 2.0);
    const double tx = (fx - 0.5) * ex;
    const double ty = (fy - 0.5) * ey;
    const double omega = (ex / w) * (ey / h) / std::pow(1.0 + tx * tx + ty * ty, 1.5);
    return kDeg / std::sqrt(omega);
}

// Pixels per degree at the view centre as pcond.c check2do measures it: the mean of
// xres / sqrt(hn2) and yres / sqrt(vn2) (pixels per radian of the view plane), per degree.
double centre_pixels_per_degree(const ViewGeometry& g, int w, int h) {
    const char type = g.perspective ? 'v' : g.type;
    return 0.5 * (w / axis_extent(type, true, g.fov_h) + h / axis_extent(type, false, g.fov_v)) *
           kDeg;
}

// A cv::Mat over fresh memory advised for transparent huge pages (core/huge_pages_impl.h: at
// 4 KB a page, first-touch faults cost about 0.1 s for a 10-megapixel pyramid level).
cv::Mat huge_page_mat(int rows,
                      int cols,
                      int type,
                      std::vector<hdr::detail::HugePageBuffer>* owner) {
    const size_t bytes = static_cast<size_t>(rows) * cols * CV_ELEM_SIZE(type);
    owner->push_back(hdr::detail::allocate_huge_pages(bytes));
    return cv::Mat(rows, cols, type, owner->back().get());
}

// Step 3: the histogram of the foveal luminances and of the point samples, recorded in `rep`.
BrightnessHistogram sample_histogram(const cv::Mat& foveal,
                                     const std::vector<float>& points,
                                     double scale,
                                     const LumaWeights& luma,
                                     WardReport* rep) {
    std::vector<float> fov_lum;
    fov_lum.reserve(foveal.total());
    for (int y = 0; y < foveal.rows; ++y) {
        const cv::Vec3f* d = foveal.ptr<cv::Vec3f>(y);
        for (int x = 0; x < foveal.cols; ++x) {
            fov_lum.push_back(static_cast<float>(scale * luma(&d[x][0])));
        }
    }
    rep->point_samples = points.size();
    BrightnessHistogram hist = build_histogram(fov_lum, points);
    rep->world_min = hist.lw_min;
    rep->world_max = hist.lw_max;
    rep->histogram.log_min = hist.bw_min;
    rep->histogram.log_max = hist.bw_max;
    rep->histogram.counts = hist.bins;
    rep->log_average = std::exp(hist.bw_avg);
    return hist;
}

// Luminance (cd/m²) at the centre of the bin that holds the 5th percentile of the histogram.
double darkest_5_percent(const BrightnessHistogram& hist) {
    double sum = hist.total * 0.05;
    size_t i5 = 0;
    for (; i5 + 1 < hist.bins.size(); ++i5) {
        if ((sum -= hist.bins[i5]) <= 0.0) {
            break;
        }
    }
    return std::exp(hist.bw_min +
                    (static_cast<double>(i5) + 0.5) * (hist.bw_max - hist.bw_min) / kHistogramBins);
}

// pcond.c check2do: what is worth doing on this scene. Marks a black scene (nothing visible)
// and a scene whose range fits the display (the linear fallback of step 5) in `rep`, and
// returns the requested human parts (step 6) less those that would change nothing, each with
// a note.
HumanVisibility worth_doing(const WardParams& params,
                            const BrightnessHistogram& hist,
                            const ViewGeometry& g,
                            int w,
                            int h,
                            bool grey,
                            WardReport* rep) {
    HumanVisibility use = params.human;
    if (hist.empty) {
        rep->curve.black = true;
        rep->linear_fallback = true;
        rep->fallback_reason = "no pixel reaches the visibility floor of 1e-7 cd/m2";
        return {};
    }
    if (hist.bw_max - hist.bw_min <= std::log(params.ld_max) - std::log(params.ld_min)) {
        rep->linear_fallback = true;
        rep->fallback_reason = "the scene's dynamic range fits the display";
    }
    if (use.glare && hist.bw_max - hist.bw_min < kVeilMinRange) {
        use.glare = false;
        rep->notes.push_back("glare skipped: scene range below e^4.5 (insignificant veil)");
    }
    const double l5 = darkest_5_percent(hist);
    if (use.acuity && visual_acuity(l5) >= centre_pixels_per_degree(g, w, h)) {
        use.acuity = false;
        rep->notes.push_back("acuity skipped: even the darkest 5% resolve finer than a pixel");
    }
    if (use.color_loss && (l5 >= kTopMesopic || grey)) {
        use.color_loss = false;
        rep->notes.push_back(grey ? "colour loss skipped: grey input"
                                  : "colour loss skipped: the darkest 5% are photopic");
    }
    return use;
}

// Step 5's linear fallback Ld = s Lw: s = sqrt(Ld_min Ld_max) / Lwa, or with `contrast`
// ΔLt(sqrt(Ld_min Ld_max)) / ΔLt(Lwa) (Ward 1994, pcond.c mapimage); with fit_linear_range
// clamped so that the sampled range stays on the display (pcond does not clamp).
double linear_fallback_scale(const BrightnessHistogram& hist,
                             const WardParams& params,
                             double lwa) {
    const double lda = std::exp(0.5 * (std::log(params.ld_min) + std::log(params.ld_max)));
    const bool contrast = params.human.contrast;
    double s = contrast ? threshold_vs_intensity(lda) / threshold_vs_intensity(lwa) : lda / lwa;
    if (!params.fit_linear_range) {
        return s;
    }
    const double hi = params.ld_max / hist.lw_max;
    const double lo = hist.lw_min > kLumMin ? params.ld_min / hist.lw_min : hi;
    if (contrast) {
        s = std::min(s, hi);
    } else if (lo <= hi) {
        s = std::clamp(s, lo, hi);
    } else {
        s = std::min(s, hi);
    }
    return s;
}

// Steps 4-5: the mapping into `rep->curve`, by the ceiling-trimmed histogram or else linear,
// and the curve at the bin centres. A black scene keeps its black curve.
void find_mapping(const BrightnessHistogram& hist, const WardParams& params, WardReport* rep) {
    if (hist.empty) {
        return;
    }
    WardCurve& curve = rep->curve;
    if (!rep->linear_fallback && !apply_ceiling(hist,
                                                params.human.contrast,
                                                params.compat,
                                                &curve,
                                                &rep->adjusted,
                                                &rep->ceiling_iterations)) {
        rep->linear_fallback = true;
        rep->fallback_reason = "ceiling trimming removed almost the whole histogram";
    }
    if (rep->linear_fallback) {
        curve.linear = true;
        curve.linear_scale = linear_fallback_scale(hist, params, rep->log_average);
        curve.linear_from_zero = !params.fit_linear_range;
        curve.cdf.clear();
        curve.bw_min = hist.bw_min;
        curve.bw_max = hist.bw_max;
    }
    const double db = (hist.bw_max - hist.bw_min) / kHistogramBins;
    for (int i = 0; i < kHistogramBins; ++i) {
        const double lw = std::exp(hist.bw_min + (i + 0.5) * db);
        rep->curve_points.push_back({lw, curve.display_value(lw), curve.display_luminance(lw)});
    }
}

// Acuity (pcond4.c initacuity): the sample rate on the foveal grid and the MIP pyramid that the
// per-pixel pass resamples from.
struct AcuityPyramid {
    std::vector<hdr::detail::HugePageBuffer> scratch;  // owns the level buffers
    std::vector<cv::Mat> levels;       // level k has spacing 2^k source pixels; [0], [1] empty
    std::vector<cv::Size> level_size;  // columns x rows of each level (empty: no acuity)
    cv::Mat rate;                      // source pixels per resolvable cycle, per foveal sample
};

// The rate map of AcuityPyramid, as pcond4.c initacuity: at each inner foveal sample the
// solid angle of a pixel from the view directions of the neighbouring samples,
// omega = |dx × dy| with dx = (d[x+1] - d[x-1]) fvx / (2 w) and dy likewise (pixel steps),
// halved with compat.acuity_half_solid_angle as pcond does; the rate is
// (1° / sqrt(omega)) / acuity(La) pixels per resolvable cycle. Border samples copy their inner
// neighbour's (pcond: "copy perimeter"). Grids with fewer than 3 samples across use the
// perspective formula at each sample. `*max_rate` becomes the largest rate, at least 1.
cv::Mat sample_rate_map(const cv::Mat& foveal,
                        const ViewGeometry& g,
                        int w,
                        int h,
                        double scale,
                        const LumaWeights& luma,
                        bool half_solid_angle,
                        double* max_rate) {
    cv::Mat rate(g.fvy, g.fvx, CV_32F);
    *max_rate = 1.0;
    const double k = half_solid_angle ? 0.5 : 1.0;
    if (g.fvx < 3 || g.fvy < 3) {
        for (int y = 0; y < g.fvy; ++y) {
            for (int x = 0; x < g.fvx; ++x) {
                const double ppd =
                    pixels_per_degree(g, w, h, (x + 0.5) / g.fvx, (y + 0.5) / g.fvy) / std::sqrt(k);
                const double la = scale * luma(&foveal.at<cv::Vec3f>(y, x)[0]);
                const double r = ppd / visual_acuity(la);
                rate.at<float>(y, x) = static_cast<float>(r);
                *max_rate = std::max(*max_rate, r);
            }
        }
        return rate;
    }
    const std::vector<std::array<double, 3>> dirs = foveal_directions(g);
    auto dir = [&](int x, int y) -> const std::array<double, 3>& {
        return dirs[static_cast<size_t>(y) * g.fvx + x];
    };
    const double sx = 0.5 * g.fvx / w;
    const double sy = 0.5 * g.fvy / h;
    for (int y = 1; y < g.fvy - 1; ++y) {
        for (int x = 1; x < g.fvx - 1; ++x) {
            std::array<double, 3> dx;
            std::array<double, 3> dy;
            for (int i = 0; i < 3; ++i) {
                dx[static_cast<size_t>(i)] = sx * (dir(x + 1, y)[i] - dir(x - 1, y)[i]);
                dy[static_cast<size_t>(i)] = sy * (dir(x, y + 1)[i] - dir(x, y - 1)[i]);
            }
            const double cx = dx[1] * dy[2] - dx[2] * dy[1];
            const double cy = dx[2] * dy[0] - dx[0] * dy[2];
            const double cz = dx[0] * dy[1] - dx[1] * dy[0];
            const double omega = k * std::sqrt(cx * cx + cy * cy + cz * cz);
            double r = 1.0;
            if (omega > 1e-14) {
                const double la = scale * luma(&foveal.at<cv::Vec3f>(y, x)[0]);
                r = kDeg / std::sqrt(omega) / visual_acuity(la);
                *max_rate = std::max(*max_rate, r);
            }
            rate.at<float>(y, x) = static_cast<float>(r);
        }
    }
    for (int x = 1; x < g.fvx - 1; ++x) {
        rate.at<float>(0, x) = rate.at<float>(1, x);
        rate.at<float>(g.fvy - 1, x) = rate.at<float>(g.fvy - 2, x);
    }
    for (int y = 0; y < g.fvy; ++y) {
        rate.at<float>(y, 0) = rate.at<float>(y, 1);
        rate.at<float>(y, g.fvx - 1) = rate.at<float>(y, g.fvx - 2);
    }
    return rate;
}

// The pyramid's levels and sizes, before any level is made. Level k has spacing 2^k. Level 1
// is never stored: its rows are made on the fly in the per-pixel pass (a 30 MB buffer less at
// 10 MP, whose first-touch page faults cost more than the averaging). Level 2 comes straight
// from the picture (make_level2_rows), higher levels from the one below (make_upper_levels).
// Exact 2x2 (4x4) box averages, an odd last row/column dropped as pcond does: the
// integer-ratio INTER_AREA path of OpenCV, in which each output pixel is the same sum of its
// own block whether the picture is resized whole or in bands of 4 rows.
AcuityPyramid plan_acuity_pyramid(int w,
                                  int h,
                                  const cv::Mat& foveal,
                                  const ViewGeometry& g,
                                  double scale,
                                  const LumaWeights& luma,
                                  bool half_solid_angle) {
    AcuityPyramid p;
    double max_rate = 1.0;
    p.rate = sample_rate_map(foveal, g, w, h, scale, luma, half_solid_angle, &max_rate);
    p.level_size.push_back(cv::Size(w, h));
    while ((1 << (p.level_size.size() - 1)) < max_rate && p.level_size.back().width > 1 &&
           p.level_size.back().height > 1) {
        p.level_size.push_back(
            cv::Size(p.level_size.back().width / 2, p.level_size.back().height / 2));
    }
    p.levels.resize(p.level_size.size());
    return p;
}

// Level-2 rows [r0, r1) from picture rows [4 r0, 4 r1) of `win` (nc channels).
void make_level2_rows(AcuityPyramid* p, const RowWindow& win, int nc, int r0, int r1) {
    if (p->level_size.size() < 3 || r1 <= r0) {
        return;
    }
    const cv::Size size2 = p->level_size[2];
    if (p->levels[2].empty()) {
        p->levels[2] = huge_page_mat(size2.height, size2.width, CV_32FC(nc), &p->scratch);
    }
    // OpenCV sees our pixels in place (no copy); CV_32FC(nc) is RGB(A) order, which resize
    // does not care about.
    const cv::Mat rows(4 * (r1 - r0),
                       size2.width * 4,
                       CV_32FC(nc),
                       const_cast<float*>(win.row(4 * r0)),
                       win.stride * sizeof(float));
    cv::Mat dst = p->levels[2].rowRange(r0, r1);
    cv::resize(rows, dst, dst.size(), 0, 0, cv::INTER_AREA);
}

void make_upper_levels(AcuityPyramid* p) {
    for (size_t k = 3; k < p->level_size.size(); ++k) {
        const cv::Size next = p->level_size[k];
        const cv::Mat& from = p->levels[k - 1];
        const cv::Mat crop = from(cv::Rect(0, 0, next.width * 2, next.height * 2));
        cv::Mat m = huge_page_mat(next.height, next.width, from.type(), &p->scratch);
        cv::resize(crop, m, m.size(), 0, 0, cv::INTER_AREA);
        p->levels[k] = m;
    }
}

AcuityPyramid build_acuity_pyramid(const Image& im,
                                   const cv::Mat& foveal,
                                   const ViewGeometry& g,
                                   double scale,
                                   const LumaWeights& luma,
                                   bool half_solid_angle) {
    AcuityPyramid p =
        plan_acuity_pyramid(im.width(), im.height(), foveal, g, scale, luma, half_solid_angle);
    if (p.level_size.size() >= 3) {
        make_level2_rows(&p, whole_picture(im), im.channels(), 0, p.level_size[2].height);
        make_upper_levels(&p);
    }
    return p;
}

// Planar scratch rows of one band of the per-pixel pass: R, G, B, the sample rate and the veil
// (3 planes), the foveal maps interpolated to the current row, and the pyramid rows
// interpolated vertically to it (level k: cols_k * nc floats).
struct BandRows {
    // `buf` is left unzeroed (each plane is written before it is read: pr/pg/pb by
    // deinterleave_row, srate with acuity, vr/vg/vb with glare); zeroing it cost 2% of a run.
    BandRows(int w, int fvx, const AcuityPyramid& acuity, int nc)
        : buf(std::make_unique_for_overwrite<float[]>(static_cast<size_t>(w) * 7)) {
        const auto wz = static_cast<size_t>(w);
        pr = buf.get();
        pg = pr + wz;
        pb = pg + wz;
        srate = pb + wz;
        vr = srate + wz;
        vg = vr + wz;
        vb = vg + wz;
        veil_row.resize(static_cast<size_t>(fvx) * 3);
        rate_row.resize(static_cast<size_t>(fvx));
        level_row.resize(acuity.levels.size());
        for (size_t k = 1; k < acuity.level_size.size(); ++k) {
            level_row[k].resize(static_cast<size_t>(acuity.level_size[k].width) * nc);
        }
    }

    std::unique_ptr<float[]> buf;
    float* pr;
    float* pg;
    float* pb;
    float* srate;
    float* vr;
    float* vg;
    float* vb;
    std::vector<float> veil_row;
    std::vector<float> rate_row;
    std::vector<std::vector<float>> level_row;
};

// Vertical linear interpolation between two rows of a foveal map.
struct FovealRow {
    int y0 = 0;
    int y1 = 0;
    float t = 0.0f;
};

// The per-pixel pass: acuity resampling, veil, colour loss, mapping, gamut, encoding, into
// `out` (which may be the picture itself: each output pixel depends only on the same input
// pixel and on what was prepared before). Each row goes through a few short loops over planar
// row buffers (structure of arrays) instead of one loop over interleaved pixels: the arithmetic
// loops then vectorise, and only the table look-ups and the acuity gathers stay scalar. This
// halved the pass on 10-megapixel images (bench_tonemap).
class PixelPass {
public:
    /// `in_place`: the picture, when the pass overwrites it band by band (the boundary rows of
    /// level 1 are then made first, see Level1Source); null for streamed bands.
    PixelPass(int w,
              int h,
              int nc,
              const Image* in_place,
              const ViewGeometry& g,
              const HumanVisibility& use,
              const AcuityPyramid& acuity,
              const cv::Mat& veil,
              const WardCurve& curve,
              const WardParams& params,
              double scale,
              const LumaWeights& luma);

    /// Maps rows [y0, y1) of `in` (which holds them and kStreamMargin rows either side, or the
    /// whole picture), in order (the level-1 rows rely on it, see Level1Source), into `out`
    /// (row y0 first); returns how many pixels were fitted into the gamut.
    size_t band(const RowWindow& in, int y0, int y1, float* out) const;

    int output_channels() const { return oc_; }

private:
    FovealRow foveal_row(int y) const;
    void resample_acuity(int y, const FovealRow& fr, Level1Rows* l1, BandRows* s) const;
    void add_veil(const FovealRow& fr, BandRows* s) const;
    size_t display_row(BandRows* s, float* o) const;

    const bool in_place_;
    const ViewGeometry& g_;
    const HumanVisibility use_;
    const AcuityPyramid& acuity_;
    const cv::Mat& veil_;
    const WardCurve& curve_;
    const int w_;
    const int h_;
    const int nc_;
    const bool grey_;
    const int cstep_;  // channel stride inside a pixel (grey: R = G = B)
    const int oc_;
    const Axis fx_;
    const std::vector<Segment> fx_segments_;
    std::vector<Axis> level_x_;
    const int top_;
    Level1Source level1_;
    const float keep_;
    const float fscale_;
    bool use_table_ = false;
    OctaveTable table_;
    float lin_a_ = 0.0f;  // linear fallback: v = a Y + b, clamped
    float lin_b_ = 0.0f;
    const bool desaturate_;
    const LumaWeights luma_;
    const Encoder encode_;
};

PixelPass::PixelPass(int w,
                     int h,
                     int nc,
                     const Image* in_place,
                     const ViewGeometry& g,
                     const HumanVisibility& use,
                     const AcuityPyramid& acuity,
                     const cv::Mat& veil,
                     const WardCurve& curve,
                     const WardParams& params,
                     double scale,
                     const LumaWeights& luma)
    : in_place_(in_place != nullptr),
      g_(g),
      use_(use),
      acuity_(acuity),
      veil_(veil),
      curve_(curve),
      w_(w),
      h_(h),
      nc_(nc),
      grey_(nc_ == 1),
      cstep_(grey_ ? 0 : 1),
      oc_(grey_ ? 1 : 3),
      fx_(make_axis(w_, g.fvx)),
      fx_segments_(make_segments(fx_)),
      top_(static_cast<int>(acuity.level_size.size()) - 1),
      keep_(use.glare ? static_cast<float>(1.0 - kVeilFraction) : 1.0f),
      fscale_(static_cast<float>(scale)),
      desaturate_(params.gamut == GamutMapping::kDesaturate),
      luma_(luma),
      encode_(ward_display(params, curve)) {
    for (size_t k = 0; k < acuity.level_size.size(); ++k) {
        level_x_.push_back(make_axis_scaled(
            w_, acuity.level_size[k].width, std::ldexp(1.0, -static_cast<int>(k))));
    }
    // Made before the pass overwrites the picture (see Level1Source).
    if (acuity.level_size.size() > 1 && in_place != nullptr) {
        level1_ = Level1Source(whole_picture(*in_place),
                               nc_,
                               acuity.level_size[1].width,
                               acuity.level_size[1].height,
                               kBandRows);
    }
    use_table_ = !curve.black && !curve.linear;
    if (use_table_) {
        const int lo_exp = static_cast<int>(std::floor(std::log2(std::exp(curve.bw_min) / scale)));
        const int hi_exp = static_cast<int>(std::ceil(std::log2(std::exp(curve.bw_max) / scale)));
        table_.build(std::max(lo_exp, -120),
                     std::min(std::max(hi_exp, lo_exp + 1), 120),
                     [&](double y) { return curve.display_value(scale * y); });
    }
    if (curve.linear_from_zero) {  // pcond.c mapimage: v = s Lw / Ld_max
        lin_a_ = static_cast<float>(curve.linear_scale * scale / params.ld_max);
        lin_b_ = 0.0f;
    } else {
        lin_a_ = static_cast<float>(curve.linear_scale * scale / (params.ld_max - params.ld_min));
        lin_b_ = static_cast<float>(-params.ld_min / (params.ld_max - params.ld_min));
    }
}

size_t PixelPass::band(const RowWindow& in, int y0, int y1, float* out) const {
    BandRows s(w_, g_.fvx, acuity_, nc_);
    const int cols1 = acuity_.level_size.size() > 1 ? acuity_.level_size[1].width : 0;
    Level1Rows l1(in_place_ ? &level1_ : nullptr, in, nc_, cols1, h_, y0, y1);
    size_t clipped = 0;
    for (int y = y0; y < y1; ++y) {
        const FovealRow fr = foveal_row(y);
        // The input pixel, planar.
        deinterleave_row(in.row(y), nc_, s.pr, s.pg, s.pb, w_);
        if (use_.acuity) {
            resample_acuity(y, fr, &l1, &s);
        }
        if (use_.glare) {
            add_veil(fr, &s);
        }
        if (use_.color_loss) {
            colour_loss_row(s.pr, s.pg, s.pb, fscale_, luma_, w_);
        }
        clipped += display_row(&s, out + static_cast<size_t>(y - y0) * w_ * oc_);
    }
    return clipped;
}

// Vertical interpolation of the foveal maps for row y, once per row.
FovealRow PixelPass::foveal_row(int y) const {
    const GridPosition p = grid_position((y + 0.5) * g_.fvy / h_ - 0.5, g_.fvy);
    return {p.i0, p.i1, static_cast<float>(p.t)};
}

// Acuity (pcond4.c acusample): each pixel of the planar row resampled from the pyramid at the
// level whose spacing matches its sample rate.
void PixelPass::resample_acuity(int y, const FovealRow& fr, Level1Rows* l1, BandRows* s) const {
    lerp_rows(acuity_.rate.ptr<float>(fr.y0),
              acuity_.rate.ptr<float>(fr.y1),
              fr.t,
              s->rate_row.data(),
              s->rate_row.size());
    upsample(fx_segments_, fx_, s->rate_row.data(), 1, s->srate);
    for (size_t k = 1; k < acuity_.level_size.size(); ++k) {
        const int rows_k = acuity_.level_size[k].height;
        const GridPosition p =
            grid_position((y + 0.5) * std::ldexp(1.0, -static_cast<int>(k)) - 0.5, rows_k);
        const float* a = k == 1 ? l1->row(p.i0, y) : acuity_.levels[k].ptr<float>(p.i0);
        const float* b = k == 1 ? l1->row(p.i1, y) : acuity_.levels[k].ptr<float>(p.i1);
        lerp_rows(a, b, static_cast<float>(p.t), s->level_row[k].data(), s->level_row[k].size());
    }
    // Blend the two pyramid levels whose spacing brackets the sample rate (k = floor(log2 sr),
    // read from the float's exponent); sr <= 1 keeps the pixel.
    float* const pr = s->pr;
    float* const pg = s->pg;
    float* const pb = s->pb;
    const float* const srate = s->srate;
    const int nc = nc_;
    const int cstep = cstep_;
    const int top = top_;
    for (int x = 0; x < w_; ++x) {
        const float sr = srate[x];
        if (!(sr > 1.0f)) {
            continue;
        }
        const int k =
            std::min(static_cast<int>((std::bit_cast<uint32_t>(sr) >> 23) & 0xff) - 127, top);
        const auto xi = static_cast<size_t>(x);
        auto sample = [&](int level, float* out) {
            const Axis& ax = level_x_[static_cast<size_t>(level)];
            const float* row = s->level_row[static_cast<size_t>(level)].data();
            const float* a = row + static_cast<size_t>(ax.i0[xi]) * nc;
            const float* b = row + static_cast<size_t>(ax.i1[xi]) * nc;
            const float t = ax.t[xi];
            for (int c = 0; c < 3; ++c) {
                const float a0 = a[c * cstep];
                out[c] = std::max(0.0f, a0 + t * (b[c * cstep] - a0));  // pcond4.c ascanval
            }
        };
        float coarse[3];
        if (k >= top) {
            sample(top, coarse);
            pr[x] = coarse[0], pg[x] = coarse[1], pb[x] = coarse[2];
            continue;
        }
        float fine[3] = {pr[x], pg[x], pb[x]};
        if (k > 0) {
            sample(k, fine);
        }
        sample(k + 1, coarse);
        const float s0 = std::bit_cast<float>(static_cast<uint32_t>(k + 127) << 23);  // 2^k
        const float d = (2.0f * s0 - sr) / s0;  // weight of the finer level
        pr[x] = d * fine[0] + (1.0f - d) * coarse[0];
        pg[x] = d * fine[1] + (1.0f - d) * coarse[1];
        pb[x] = d * fine[2] + (1.0f - d) * coarse[2];
    }
}

// Glare (pcond4.c addveil): the picture becomes keep L + veil, the veil bilinearly
// interpolated from the foveal grid.
void PixelPass::add_veil(const FovealRow& fr, BandRows* s) const {
    lerp_rows(veil_.ptr<float>(fr.y0),
              veil_.ptr<float>(fr.y1),
              fr.t,
              s->veil_row.data(),
              s->veil_row.size());
    upsample(fx_segments_, fx_, s->veil_row.data() + 0, 3, s->vr);
    upsample(fx_segments_, fx_, s->veil_row.data() + 1, 3, s->vg);
    upsample(fx_segments_, fx_, s->veil_row.data() + 2, 3, s->vb);
    add_veil_row(s->pr, s->vr, keep_, w_);
    add_veil_row(s->pg, s->vg, keep_, w_);
    add_veil_row(s->pb, s->vb, keep_, w_);
}

// Step 7 for one planar row into output row `o`: luminance (into the veil's first plane, no
// longer needed) and its display value (into the sample-rate plane); then the colour scaled
// by v / Y, fitted into the gamut and encoded. Returns how many pixels were fitted.
size_t PixelPass::display_row(BandRows* s, float* o) const {
    const int w = w_;
    float* const lum = s->vr;
    float* const dv = s->srate;
    luma_row(s->pr, s->pg, s->pb, lum, luma_, w);
    if (use_table_) {
        for (int x = 0; x < w; ++x) {
            dv[x] = table_(lum[x]);
        }
    } else if (curve_.black) {
        std::fill(dv, dv + w, 0.0f);
    } else {
        // pcond's linear mode (pcond2.c sfscan) scales the colour and leaves values above 1 to
        // the per-channel clip: with GamutMapping::kClip the luminance is not clamped at 1
        // first (a bright pixel keeps its other channels up to 1, instead of being scaled down
        // to luminance 1 and then clipped). The display value is clamped for grey and for
        // kDesaturate.
        const float lin_a = lin_a_;
        const float lin_b = lin_b_;
        const float top = desaturate_ || grey_ ? 1.0f : std::numeric_limits<float>::max();
        for (int x = 0; x < w; ++x) {
            dv[x] = std::min(top, std::max(0.0f, lin_a * lum[x] + lin_b));
        }
    }
    if (grey_) {
        for (int x = 0; x < w; ++x) {
            o[x] = encode_(dv[x]);
        }
        return 0;
    }
    scale_row(s->pr, s->pg, s->pb, lum, dv, w);
    const size_t clipped = desaturate_ ? fit_gamut_row(s->pr, s->pg, s->pb, dv, lum, w)
                                       : clip_gamut_row(s->pr, s->pg, s->pb, w);
    encode_.encode_rgb(s->pr, s->pg, s->pb, o, w);
    return clipped;
}

// Runs the pass over static bands of kBandRows rows (one task each, rows in order inside a
// band: the level-1 rows rely on it, see Level1Source), in 8 groups so that progress is
// reported from the calling thread between them (from 0.3 to 1). Returns the clipped pixels.
size_t run_pass(const PixelPass& pass, const Image& im, float* out, const ProgressFn& progress) {
    const int h = im.height();
    const RowWindow whole = whole_picture(im);
    const size_t out_row = static_cast<size_t>(im.width()) * pass.output_channels();
    std::atomic<size_t> clipped{0};
    const int nbands = (h + kBandRows - 1) / kBandRows;
    constexpr int kGroups = 8;
    for (int gi = 0; gi < kGroups; ++gi) {
        const int b0 = nbands * gi / kGroups;
        const int b1 = nbands * (gi + 1) / kGroups;
        tbb::parallel_for(tbb::blocked_range<int>(b0, b1, 1),
                          [&](const tbb::blocked_range<int>& br) {
                              for (int b = br.begin(); b < br.end(); ++b) {
                                  const int y0 = b * kBandRows;
                                  clipped += pass.band(whole,
                                                       y0,
                                                       std::min(h, y0 + kBandRows),
                                                       out + static_cast<size_t>(y0) * out_row);
                              }
                          });
        progress(0.3 + 0.7 * (gi + 1) / kGroups);
    }
    return clipped.load();
}

// Steps 3-5 from the foveal image and the point samples (no pixel needed): the histogram,
// what of step 6 is worth doing, glare's veil on the foveal grid and the mapping, recorded in
// `rep`.
struct Analysis {
    HumanVisibility use;
    cv::Mat veil;        // glare: the veil on the foveal grid
    cv::Mat adaptation;  // the foveal image the visibility model adapts to (veiled with glare)
};

Analysis analyse(const cv::Mat& foveal,
                 const std::vector<float>& points,
                 const WardParams& params,
                 const ViewGeometry& g,
                 int w,
                 int h,
                 bool grey,
                 const LumaWeights& luma,
                 WardReport* rep) {
    const double scale = rep->scale;
    Analysis a;
    const BrightnessHistogram hist = sample_histogram(foveal, points, scale, luma, rep);
    a.use = worth_doing(params, hist, g, w, h, grey, rep);
    rep->applied = a.use;
    a.adaptation = foveal;
    if (!a.use.glare) {
        find_mapping(hist, params, rep);
        return a;
    }
    // Glare: the veil on the foveal grid; the foveal image becomes 0.92 L + veil (the veil's
    // share of adaptation) and the histogram is made again from it, as the paper's adaptation
    // includes the veil (pcond4.c compveil ends with comphist).
    a.veil = compute_veil(foveal, g, params.compat.veil_small_angle, &rep->veil_exact);
    cv::Mat fv = foveal * (1.0 - kVeilFraction) + a.veil;
    a.adaptation = fv;
    const BrightnessHistogram veiled = sample_histogram(a.adaptation, points, scale, luma, rep);
    find_mapping(veiled, params, rep);
    return a;
}

// ---------------------------------------------------------------------------------------------
// tonemap_ward_rows (ward_rows.h): the same steps over a picture read in bands.

// One band of a streamed pass: rows [y0, y1) to process, held in `in` with up to `margin` rows
// either side; `out` for the mapped rows.
struct Band {
    int y0 = 0;
    int y1 = 0;
    RowWindow in;
    float* out = nullptr;
};

// Reads every row of `src` once, in bands of `band_rows`, through a TBB pipeline of `tokens`
// bands in flight: read (serial, in order), `map` (parallel; skipped if empty), `consume`
// (serial, in order). The first error stops the pipeline and is returned.
// The bands' buffers, kept from pass to pass: fresh ones would be zeroed and first touched
// (a page fault per 4 KiB) in every pass, 1.5 MB a band at 10 MP.
struct BandSlots {
    struct Slot {
        std::vector<float> in;
        std::vector<float> out;
    };

    std::vector<Slot> slots;
};

Result<void> run_bands(const RowSource& src,
                       int band_rows,
                       int margin,
                       int tokens,
                       size_t out_values_per_row,
                       BandSlots* buffers,
                       const std::function<void(Band&)>& map,
                       const std::function<Result<void>(Band&)>& consume) {
    const int h = src.height;
    const size_t row_values = static_cast<size_t>(src.width) * src.channels;
    const int window_rows = std::min(h, band_rows + 2 * margin);

    using Slot = BandSlots::Slot;
    std::vector<Slot>& slots = buffers->slots;
    if (slots.size() < static_cast<size_t>(tokens)) {
        slots.resize(static_cast<size_t>(tokens));
    }
    std::vector<int> free_slots;
    for (int i = 0; i < tokens; ++i) {
        free_slots.push_back(i);
    }
    std::mutex mu;  // free_slots, failure
    std::optional<Error> failure;
    auto fail = [&](const Error& e) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) {
            failure = e;
        }
    };
    auto failed = [&] {
        std::lock_guard<std::mutex> lock(mu);
        return failure.has_value();
    };
    // The rows already read beyond the previous band, kept for the next one's margin.
    std::vector<float> carry;
    int carry_lo = 0;
    int carry_hi = 0;
    int next_band = 0;
    const int nbands = (h + band_rows - 1) / band_rows;

    struct Token {
        int slot = -1;
        Band band;
    };

    tbb::parallel_pipeline(
        static_cast<size_t>(tokens),
        tbb::make_filter<void, Token>(
            tbb::filter_mode::serial_in_order,
            [&](tbb::flow_control& fc) -> Token {
                if (next_band >= nbands || failed()) {
                    fc.stop();
                    return {};
                }
                Token t;
                {
                    std::lock_guard<std::mutex> lock(mu);
                    t.slot = free_slots.back();
                    free_slots.pop_back();
                }
                Slot& s = slots[static_cast<size_t>(t.slot)];
                const int y0 = next_band * band_rows;
                const int y1 = std::min(h, y0 + band_rows);
                ++next_band;
                const int lo = std::max(0, y0 - margin);
                const int hi = std::min(h, y1 + margin);
                s.in.resize(std::max(s.in.size(), static_cast<size_t>(window_rows) * row_values));
                s.out.resize(
                    std::max(s.out.size(), static_cast<size_t>(band_rows) * out_values_per_row));
                const int from_carry = std::max(0, carry_hi - lo);
                if (from_carry > 0) {
                    std::copy_n(
                        carry.begin() + static_cast<std::ptrdiff_t>((lo - carry_lo) * row_values),
                        static_cast<size_t>(from_carry) * row_values,
                        s.in.begin());
                }
                const int first_new = lo + from_carry;
                if (hi > first_new) {
                    Result<void> r = src.read(
                        first_new,
                        std::span<float>(s.in.data() + static_cast<size_t>(from_carry) * row_values,
                                         static_cast<size_t>(hi - first_new) * row_values));
                    if (!r.ok()) {
                        fail(r.error());
                    }
                }
                const int keep_lo = std::max(lo, y1 - margin);
                carry.assign(
                    s.in.begin() + static_cast<std::ptrdiff_t>((keep_lo - lo) * row_values),
                    s.in.begin() + static_cast<std::ptrdiff_t>((hi - lo) * row_values));
                carry_lo = keep_lo;
                carry_hi = hi;
                t.band = Band{y0, y1, RowWindow{s.in.data(), lo, hi, row_values}, s.out.data()};
                return t;
            }) &
            tbb::make_filter<Token, Token>(tbb::filter_mode::parallel,
                                           [&](Token t) {
                                               if (map && t.slot >= 0 && !failed()) {
                                                   map(t.band);
                                               }
                                               return t;
                                           }) &
            tbb::make_filter<Token, void>(tbb::filter_mode::serial_in_order, [&](Token t) {
                if (t.slot < 0) {
                    return;
                }
                if (!failed()) {
                    Result<void> r = consume(t.band);
                    if (!r.ok()) {
                        fail(r.error());
                    }
                }
                std::lock_guard<std::mutex> lock(mu);
                free_slots.push_back(t.slot);
            }));
    if (failure) {
        return *failure;
    }
    return {};
}

// Pass 1: the foveal image, the bad-pixel count and the point samples, from every row once.
// Rows with bad pixels are sanitised (a copy) as sanitised_input does, +inf to `inf_value`
// (0 before the picture's largest finite value is known; the caller then makes the pass again).
struct StreamScan {
    cv::Mat foveal;
    InputFaults faults;
    std::vector<float> points;
};

Result<StreamScan> stream_scan(const RowSource& src,
                               const ViewGeometry& g,
                               double scale,
                               const LumaWeights& luma,
                               uint64_t seed,
                               float inf_value,
                               const WardRowsOptions& opt,
                               BandSlots* buffers) {
    const int w = src.width;
    const int h = src.height;
    const int nc = src.channels;
    const int cc = std::min(nc, 3);
    const std::vector<int> xb = foveal_column_edges(w, g.fvx);
    StreamScan out;
    out.foveal.create(g.fvy, g.fvx, CV_32FC3);
    // The point samples in row order (their drawing order is kept for the histogram's sums).
    const std::vector<std::pair<int, int>> pos = point_positions(w, h, point_count(g, w, h), seed);
    std::vector<uint32_t> order(pos.size());
    for (size_t i = 0; i < order.size(); ++i) {
        order[i] = static_cast<uint32_t>(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return pos[a].second < pos[b].second;
    });
    out.points.assign(pos.size(), 0.0f);
    size_t next_point = 0;
    std::vector<double> acc(static_cast<size_t>(g.fvx) * 3, 0.0);
    const size_t sums_per_row = static_cast<size_t>(g.fvx) * 3;
    const int nbands = (h + opt.band_rows - 1) / opt.band_rows;
    std::vector<InputFaults> band_faults(static_cast<size_t>(nbands));
    int j = 0;
    auto edge_y = [&](int k) { return foveal_edge(k, h, g.fvy); };
    auto finish_rows_before = [&](int y) {
        while (j < g.fvy && edge_y(j + 1) <= y) {
            finish_foveal_row(
                acc.data(), xb, edge_y(j), edge_y(j + 1), out.foveal.ptr<cv::Vec3f>(j));
            std::fill(acc.begin(), acc.end(), 0.0);
            ++j;
        }
    };
    // In parallel, band by band: the faults counted, bad rows sanitised in place (this pass
    // reads each band's rows once) and each row's float sums per foveal sample.
    auto map = [&](Band& b) {
        InputFaults& f = band_faults[static_cast<size_t>(b.y0 / opt.band_rows)];
        f = InputFaults{};
        for (int y = b.y0; y < b.y1; ++y) {
            auto* p = const_cast<float*>(b.in.row(y));
            if (!row_is_clean(p, w, nc)) {
                for (int x = 0; x < w; ++x) {
                    count_pixel_faults(p + static_cast<size_t>(x) * nc, cc, &f);
                }
                sanitize_row(p, w, nc, inf_value);
            }
            foveal_row_sums(p, nc, xb, b.out + static_cast<size_t>(y - b.y0) * sums_per_row);
        }
    };
    // In row order: the double sums and the point samples.
    auto consume = [&](Band& b) -> Result<void> {
        const InputFaults& f = band_faults[static_cast<size_t>(b.y0 / opt.band_rows)];
        out.faults.negative_pixels += f.negative_pixels;
        out.faults.nonfinite_pixels += f.nonfinite_pixels;
        out.faults.clamped_pixels += f.clamped_pixels;
        for (int y = b.y0; y < b.y1; ++y) {
            finish_rows_before(y);
            const float* sums = b.out + static_cast<size_t>(y - b.y0) * sums_per_row;
            for (size_t i = 0; i < sums_per_row; ++i) {
                acc[i] += sums[i];
            }
            const float* p = b.in.row(y);
            for (; next_point < order.size() && pos[order[next_point]].second == y; ++next_point) {
                const uint32_t i = order[next_point];
                out.points[i] =
                    point_luminance(p + static_cast<size_t>(pos[i].first) * nc, nc, scale, luma);
            }
        }
        return {};
    };
    HDR_RETURN_IF_ERROR(
        run_bands(src, opt.band_rows, 0, opt.bands_in_flight, sums_per_row, buffers, map, consume));
    finish_rows_before(h);
    return out;
}

// The largest finite colour value of the rows (max_finite_colour over a stream).
Result<float> stream_max_finite(const RowSource& src,
                                const WardRowsOptions& opt,
                                BandSlots* buffers) {
    const int nc = src.channels;
    const int cc = std::min(nc, 3);
    float m = 0.0f;
    auto consume = [&](Band& b) -> Result<void> {
        for (int y = b.y0; y < b.y1; ++y) {
            const float* p = b.in.row(y);
            for (int x = 0; x < src.width; ++x, p += nc) {
                for (int c = 0; c < cc; ++c) {
                    if (p[c] > m && p[c] <= std::numeric_limits<float>::max()) {
                        m = p[c];
                    }
                }
            }
        }
        return {};
    };
    HDR_RETURN_IF_ERROR(
        run_bands(src, opt.band_rows, 0, opt.bands_in_flight, 0, buffers, {}, consume));
    return m;
}

// Sanitises the rows of a streamed band in place (a band with no bad pixel is left alone).
void sanitise_band(Band& b, int w, int nc, float inf_value) {
    for (int y = b.in.first; y < b.in.end; ++y) {
        float* p = const_cast<float*>(b.in.row(y));
        if (!row_is_clean(p, w, nc)) {
            sanitize_row(p, w, nc, inf_value);
        }
    }
}

}  // namespace

}  // namespace detail

namespace {

/// The report's fields that the parameters and the view fix before any pixel is read (the
/// in-memory and the band path alike).
WardReport start_report(const WardParams& params, const detail::ViewGeometry& g) {
    WardReport rep;
    rep.scale = params.scale.value_or(kWhiteEfficacy);
    rep.fov_h = g.fov_h;
    rep.fov_v = g.fov_v;
    rep.fov_source = g.source;
    rep.foveal_width = g.fvx;
    rep.foveal_height = g.fvy;
    rep.curve.ld_min = params.ld_min;
    rep.curve.ld_max = params.ld_max;
    return rep;
}

Result<WardReport> tonemap_ward_rows_impl(const RowSource& src,
                                          const RowSink& sink,
                                          const WardParams& params,
                                          const WardRowsOptions& opt,
                                          const ProgressFn& report_progress) {
    using namespace detail;
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(opt.validate());
    const int w = src.width;
    const int h = src.height;
    const int nc = src.channels;
    if (w <= 0 || h <= 0 || !(nc == 1 || nc == 3 || nc == 4) || !src.read || !sink.write ||
        !sink.begin) {
        return make_error(ErrorCode::kUnsupported,
                          "",
                          "tone mapping needs a non-empty picture with 1, 3 or 4 channels, got " +
                              std::to_string(w) + "x" + std::to_string(h) + "x" +
                              std::to_string(nc));
    }
    HDR_ASSIGN_OR_RETURN(const ViewGeometry g,
                         view_geometry(w, h, src.metadata.find(kMetaView), params.fov_degrees));
    const ProgressFn progress = [&](double f) {
        if (report_progress) {
            report_progress(f);
        }
    };
    WardReport rep = start_report(params, g);
    const double scale = rep.scale;
    const bool grey = nc == 1;
    const LumaWeights luma = params.compat.radiance_luminance ? kRadianceLuma : LumaWeights{};
    Result<void> status;
    BandSlots buffers;
    run_in_arena(params.threads, [&] {
        status = [&]() -> Result<void> {
            // Pass 1 (steps 1-3's inputs); again with +inf clamped if there was any.
            HDR_ASSIGN_OR_RETURN(
                StreamScan scan,
                stream_scan(src, g, scale, luma, params.seed, 0.0f, opt, &buffers));
            rep.faults = scan.faults;
            float inf_value = 0.0f;
            if (rep.faults.clamped_pixels > 0) {
                HDR_ASSIGN_OR_RETURN(inf_value, stream_max_finite(src, opt, &buffers));
                rep.faults.clamped_to = inf_value;
                HDR_ASSIGN_OR_RETURN(
                    scan, stream_scan(src, g, scale, luma, params.seed, inf_value, opt, &buffers));
            }
            const bool dirty = rep.faults.total() > 0;
            progress(0.1);
            const Analysis a = analyse(scan.foveal, scan.points, params, g, w, h, grey, luma, &rep);
            progress(0.2);
            AcuityPyramid acuity;
            if (a.use.acuity) {
                // Pass 2: level 2 of the pyramid, in bands of whole level-2 rows.
                acuity = plan_acuity_pyramid(
                    w, h, a.adaptation, g, scale, luma, params.compat.acuity_half_solid_angle);
                if (acuity.level_size.size() >= 3) {
                    // Each band makes its own rows of level 2, so the bands run in parallel
                    // (the level is allocated first: make_level2_rows would do it lazily).
                    const int rows2 = acuity.level_size[2].height;
                    acuity.levels[2] = huge_page_mat(
                        rows2, acuity.level_size[2].width, CV_32FC(nc), &acuity.scratch);
                    auto level2 = [&](Band& b) {
                        if (dirty) {
                            sanitise_band(b, w, nc, inf_value);
                        }
                        make_level2_rows(&acuity, b.in, nc, b.y0 / 4, std::min(rows2, b.y1 / 4));
                    };
                    auto done = [](Band&) { return Result<void>{}; };
                    HDR_RETURN_IF_ERROR(run_bands(src,
                                                  4 * std::max(1, opt.band_rows / 4),
                                                  0,
                                                  opt.bands_in_flight,
                                                  0,
                                                  &buffers,
                                                  level2,
                                                  done));
                    make_upper_levels(&acuity);
                }
            }
            progress(0.3);
            // Pass 3: steps 6-7 per pixel, band by band, to the sink.
            const PixelPass pass(
                w, h, nc, nullptr, g, a.use, acuity, a.veil, rep.curve, params, scale, luma);
            const size_t out_row = static_cast<size_t>(w) * pass.output_channels();
            Metadata encoding;
            describe_encoding(ward_display(params, rep.curve), &encoding);
            HDR_RETURN_IF_ERROR(sink.begin(encoding));
            std::atomic<size_t> clipped{0};
            auto map = [&](Band& b) {
                if (dirty) {
                    sanitise_band(b, w, nc, inf_value);
                }
                clipped += pass.band(b.in, b.y0, b.y1, b.out);
            };
            auto write = [&](Band& b) -> Result<void> {
                HDR_RETURN_IF_ERROR(sink.write(
                    b.y0,
                    std::span<const float>(b.out, static_cast<size_t>(b.y1 - b.y0) * out_row)));
                progress(0.3 + 0.7 * b.y1 / h);
                return {};
            };
            HDR_RETURN_IF_ERROR(run_bands(src,
                                          opt.band_rows,
                                          kStreamMargin,
                                          opt.bands_in_flight,
                                          out_row,
                                          &buffers,
                                          map,
                                          write));
            rep.clipped_pixels = clipped.load();
            return {};
        }();
    });
    HDR_RETURN_IF_ERROR(status);
    return rep;
}

}  // namespace

Result<void> WardRowsOptions::validate() const {
    if (band_rows < 1 || bands_in_flight < 1) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "band_rows " + std::to_string(band_rows) + " and bands_in_flight " +
                              std::to_string(bands_in_flight) + " must be at least 1");
    }
    return {};
}

Result<WardReport> tonemap_ward_rows(const RowSource& source,
                                     const RowSink& sink,
                                     const WardParams& params,
                                     const WardRowsOptions& options,
                                     const ProgressFn& progress) {
    return detail::guard_exceptions(
        [&] { return tonemap_ward_rows_impl(source, sink, params, options, progress); });
}

namespace {

// `owned` non-null: the caller gave up `input` (== *owned), so its buffer may be sanitised in
// place and reused for the output (each output pixel depends only on the same input pixel
// once the foveal image, histogram and pyramid have been computed).
// The steps of ward_histogram.h, in order.
Result<WardResult> tonemap_ward_impl(const Image& input,
                                     Image* owned,
                                     const WardParams& params,
                                     const ProgressFn& report_progress) {
    using namespace detail;
    HDR_RETURN_IF_ERROR(params.validate());
    HDR_RETURN_IF_ERROR(check_operator_input(input));
    const int w = input.width();
    const int h = input.height();
    HDR_ASSIGN_OR_RETURN(const ViewGeometry g,
                         view_geometry(w, h, input.metadata().find(kMetaView), params.fov_degrees));
    const ProgressFn progress = [&](double f) {
        if (report_progress) {
            report_progress(f);
        }
    };

    WardResult result;
    WardReport& rep = result.report;
    rep = start_report(params, g);
    const double scale = rep.scale;
    const bool grey = input.channels() == 1;
    const LumaWeights luma = params.compat.radiance_luminance ? kRadianceLuma : LumaWeights{};

    run_in_arena(params.threads, [&] {
        // Steps 1-2: the foveal image and the scan for bad pixels, one pass.
        FovealScan scan = foveal_scan(input, g.fvx, g.fvy);
        rep.faults = scan.faults;
        Image clean;
        const Image& im = sanitised_input(input, owned, &rep.faults, &clean);
        if (rep.faults.clamped_pixels > 0) {
            // The scan counted +inf as 0; the foveal image must see it clamped, as the pass does.
            scan.foveal = foveal_scan(im, g.fvx, g.fvy).foveal;
        }
        progress(0.1);
        const std::vector<float> points =
            point_samples(im, point_count(g, w, h), scale, luma, params.seed);
        const Analysis a = analyse(scan.foveal, points, params, g, w, h, grey, luma, &rep);
        progress(0.2);
        // Step 6's acuity: the sample rates (from the veiled foveal image with glare, as
        // pcond4.c initacuity runs after compveil) and the pyramid.
        const AcuityPyramid acuity =
            a.use.acuity
                ? build_acuity_pyramid(
                      im, a.adaptation, g, scale, luma, params.compat.acuity_half_solid_angle)
                : AcuityPyramid();
        progress(0.3);
        // Steps 6-7 per pixel.
        OutputImage out(input, owned, grey ? 1 : 3);
        const PixelPass pass(
            w, h, input.channels(), &im, g, a.use, acuity, a.veil, rep.curve, params, scale, luma);
        rep.clipped_pixels = run_pass(pass, im, out.data(), progress);
        result.image = out.take();
        describe_encoding(ward_display(params, rep.curve), &result.image.metadata());
    });
    return result;
}

}  // namespace

Result<WardResult> tonemap_ward(const Image& input,
                                const WardParams& params,
                                const ProgressFn& progress) {
    return detail::guard_exceptions(
        [&] { return tonemap_ward_impl(input, nullptr, params, progress); });
}

Result<WardResult> tonemap_ward(Image&& input,
                                const WardParams& params,
                                const ProgressFn& progress) {
    Image own = std::move(input);
    return detail::guard_exceptions([&] { return tonemap_ward_impl(own, &own, params, progress); });
}

}  // namespace hdr::tonemap
