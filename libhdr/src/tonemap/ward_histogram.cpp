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
#include <numbers>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "hdr/core/metadata.h"
#include "hdr/core/rng.h"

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
    } else {
        return display.validate();
    }
    return make_error(ErrorCode::kInvalidArgument, "", os.str());
}

double WardCurve::display_luminance(double lw) const {
    if (black) {
        return ld_min;
    }
    if (linear) {
        return std::clamp(linear_scale * lw, ld_min, ld_max);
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
    const double ld = display_luminance(lw);
    return std::clamp((ld - ld_min) / (ld_max - ld_min), 0.0, 1.0);
}

namespace detail {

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
    auto add = [&](double l, double w) {
        if (l < bottom * (1.0 + 1e-9) || l >= top) {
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
    // Deviation (see the header): the loop ends when a pass trims at most 2.5% of the current
    // total; pcond uses the original total, which can stop earlier.
    // 1000 passes is far beyond the few dozen real histograms need; it only guards the loop.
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
    } while (trimmings > mtotal * kCeilingTolerance && *iterations < 1000);
    // Deviation: pcond keeps the distribution from before the last trim; we rebuild it from
    // the final bins, so the slope bound holds for the histogram we report.
    make_cdf(mod, &curve->cdf, &mtotal);
    *adjusted = std::move(mod);
    return true;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Linear interpolation weights from a grid of `n` cell-centred samples to `out` pixels with
// the half-pixel convention (as OpenCV's INTER_LINEAR, clamped at the edges).
struct Axis {
    std::vector<int> i0;
    std::vector<int> i1;
    std::vector<float> t;  // weight of i1
};

// Source coordinate of output pixel x is (x + 0.5) * scale - 0.5 on a grid of n samples.
Axis make_axis_scaled(int out, int n, double scale) {
    Axis a;
    a.i0.resize(static_cast<size_t>(out));
    a.i1.resize(static_cast<size_t>(out));
    a.t.resize(static_cast<size_t>(out));
    for (int x = 0; x < out; ++x) {
        double u = (x + 0.5) * scale - 0.5;
        u = std::clamp(u, 0.0, static_cast<double>(n - 1));
        int i = std::min(static_cast<int>(u), std::max(0, n - 2));
        a.i0[static_cast<size_t>(x)] = i;
        a.i1[static_cast<size_t>(x)] = std::min(i + 1, n - 1);
        a.t[static_cast<size_t>(x)] = n > 1 ? static_cast<float>(u - i) : 0.0f;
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
void colour_loss_row(
    float* __restrict r, float* __restrict g, float* __restrict b, float scale, int n) {
    constexpr float kBot = static_cast<float>(kBotMesopic);
    constexpr float kInvSpan = static_cast<float>(1.0 / (kTopMesopic - kBotMesopic));
    for (int x = 0; x < n; ++x) {
        const float lw = scale * (0.2126f * r[x] + 0.7152f * g[x] + 0.0722f * b[x]);
        const float kc = clamp01((lw - kBot) * kInvSpan);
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
              int n) {
    for (int x = 0; x < n; ++x) {
        y[x] = 0.2126f * r[x] + 0.7152f * g[x] + 0.0722f * b[x];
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
// average of the pixels in its box [x_i, x_i+1) x [y_j, y_j+1), x_i = floor(i w / fvx), as
// pcond's box filter (pfilt -1 -b). Bad channels (NaN, ±inf, negative) count as 0, as after
// sanitising; faults are counted as scan_faults does. Foveal rows are summed in parallel, each
// in a fixed order, so the result does not depend on the thread count.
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

FovealScan foveal_scan(const Image& im, int fvx, int fvy) {
    const int w = im.width();
    const int h = im.height();
    const int nc = im.channels();
    const int cstep = nc >= 3 ? 1 : 0;
    const int cc = std::min(nc, 3);
    std::vector<int> xb(static_cast<size_t>(fvx) + 1);
    for (int i = 0; i <= fvx; ++i) {
        xb[static_cast<size_t>(i)] = static_cast<int>(static_cast<int64_t>(i) * w / fvx);
    }
    FovealScan out;
    out.foveal.create(fvy, fvx, CV_32FC3);
    std::vector<InputFaults> faults(static_cast<size_t>(fvy));
    tbb::parallel_for(tbb::blocked_range<int>(0, fvy), [&](const tbb::blocked_range<int>& r) {
        std::vector<double> acc(static_cast<size_t>(fvx) * 3);
        for (int j = r.begin(); j < r.end(); ++j) {
            std::fill(acc.begin(), acc.end(), 0.0);
            const int y0 = static_cast<int>(static_cast<int64_t>(j) * h / fvy);
            const int y1 = static_cast<int>(static_cast<int64_t>(j + 1) * h / fvy);
            InputFaults& f = faults[static_cast<size_t>(j)];
            for (int y = y0; y < y1; ++y) {
                const float* p = im.row(y);
                const bool clean = row_is_clean(p, w, nc);
                auto ok = [clean](float v) {
                    return clean || (v >= 0.0f && v <= std::numeric_limits<float>::max()) ? v
                                                                                          : 0.0f;
                };
                if (!clean) {
                    for (int x = 0; x < w; ++x) {
                        count_pixel_faults(p + static_cast<size_t>(x) * nc, cc, &f);
                    }
                }
                for (int i = 0; i < fvx; ++i) {
                    float s0 = 0.0f;
                    float s1 = 0.0f;
                    float s2 = 0.0f;
                    const float* q = p + static_cast<size_t>(xb[static_cast<size_t>(i)]) * nc;
                    for (int x = xb[static_cast<size_t>(i)]; x < xb[static_cast<size_t>(i) + 1];
                         ++x, q += nc) {
                        s0 += ok(q[0]);
                        s1 += ok(q[cstep]);
                        s2 += ok(q[2 * cstep]);
                    }
                    acc[3 * static_cast<size_t>(i)] += s0;
                    acc[3 * static_cast<size_t>(i) + 1] += s1;
                    acc[3 * static_cast<size_t>(i) + 2] += s2;
                }
            }
            cv::Vec3f* d = out.foveal.ptr<cv::Vec3f>(j);
            for (int i = 0; i < fvx; ++i) {
                const double n = static_cast<double>(y1 - y0) *
                                 (xb[static_cast<size_t>(i) + 1] - xb[static_cast<size_t>(i)]);
                for (int c = 0; c < 3; ++c) {
                    d[i][c] = n > 0.0 ? static_cast<float>(acc[3 * static_cast<size_t>(i) + c] / n)
                                      : 0.0f;
                }
            }
        }
    });
    for (const InputFaults& f : faults) {
        out.faults.negative_pixels += f.negative_pixels;
        out.faults.nonfinite_pixels += f.nonfinite_pixels;
        out.faults.clamped_pixels += f.clamped_pixels;
    }
    return out;
}

// Rows of the pyramid's level 1 (2x2 box averages of the picture) made on demand, so that the
// level needs no frame-sized buffer. The per-pixel pass overwrites the picture in place,
// row by row, one band of kBandRows rows per task: level-1 row j (picture rows 2j, 2j+1) can
// only be made from the picture while both rows are unwritten, i.e. for 2j >= the band's
// first row and 2j + 1 < its end. Output row y reads level rows about y/2 - 1 .. y/2 + 1, so
// only the rows near each band boundary fall outside; Level1Source makes those (4 per
// boundary) before the pass, Level1Rows the others inside the band.
constexpr int kBandRows = 128;

void level1_row(const Image& im, int j, int cols, float* out) {
    const int nc = im.channels();
    const float* a = im.row(2 * j);
    const float* b = im.row(2 * j + 1);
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

    Level1Source(const Image& im, int cols, int rows, int band_rows)
        : im_(&im), cols_(cols), rows_(rows), band_rows_(band_rows) {
        const int h = im.height();
        nb_ = (h + band_rows - 1) / band_rows;
        stride_ = static_cast<size_t>(cols) * im.channels();
        table_.resize(static_cast<size_t>(nb_) * kPerBoundary * stride_);
        for (int b = 1; b < nb_; ++b) {
            for (int k = 0; k < kPerBoundary; ++k) {
                const int j = first(b) + k;
                if (j >= 0 && j < rows_) {
                    level1_row(im, j, cols_, slot(b, k));
                }
            }
        }
    }

    int cols() const { return cols_; }

    /// Level-1 row j made before the pass, or nullptr if j is not near boundary `b`.
    const float* boundary_row(int b, int j) const {
        if (b <= 0 || b >= nb_) {
            return nullptr;
        }
        const int k = j - first(b);
        return k >= 0 && k < kPerBoundary ? slot(b, k) : nullptr;
    }

    const Image& image() const { return *im_; }

    int band_rows() const { return band_rows_; }

private:
    static constexpr int kPerBoundary = 4;  // j = y/2 - 2 .. y/2 + 1 at boundary row y

    int first(int b) const { return b * band_rows_ / 2 - 2; }

    float* slot(int b, int k) const {
        return const_cast<float*>(table_.data()) +
               (static_cast<size_t>(b) * kPerBoundary + k) * stride_;
    }

    const Image* im_ = nullptr;
    int cols_ = 0;
    int rows_ = 0;
    int band_rows_ = 1;
    int nb_ = 0;
    size_t stride_ = 0;
    std::vector<float> table_;
};

// One band's view of level 1: boundary rows from the source, the others made into a
// three-row ring as the band advances (the rows it needs only ever move forward).
class Level1Rows {
public:
    Level1Rows(const Level1Source& src, int y0, int y1) : src_(src), y0_(y0), y1_(y1) {
        if (src.cols() > 0) {
            const size_t stride = static_cast<size_t>(src.cols()) * src.image().channels();
            for (auto& s : ring_) {
                s.data.resize(stride);
            }
        }
        band_ = y0 / std::max(1, src.band_rows());
    }

    /// Level-1 row j for output row y of this band.
    const float* row(int j, int y) {
        if (const float* p = src_.boundary_row(band_, j)) {
            return p;
        }
        if (const float* p = src_.boundary_row(band_ + 1, j)) {
            return p;
        }
        for (const Slot& s : ring_) {
            if (s.j == j) {
                return s.data.data();
            }
        }
        // Made from the picture: both rows must still be unwritten (see Level1Source).
        HDR_CHECK(2 * j >= y0_ && 2 * j >= y && (2 * j + 1 < y1_ || y1_ == src_.image().height()))
            << "level-1 row " << j << " for row " << y << " of band [" << y0_ << ", " << y1_ << ")";
        Slot& s = ring_[next_];
        next_ = (next_ + 1) % ring_.size();
        s.j = j;
        level1_row(src_.image(), j, src_.cols(), s.data.data());
        return s.data.data();
    }

private:
    struct Slot {
        int j = -1;
        std::vector<float> data;
    };

    const Level1Source& src_;
    int y0_;
    int y1_;
    int band_ = 0;
    std::array<Slot, 3> ring_;
    size_t next_ = 0;
};

// The stratified point samples of step 3: one uniformly placed pixel in each cell of a grid
// of about n cells, from a seeded generator (a serial loop: n is at most a few 10^5).
std::vector<float> point_samples(const Image& im, size_t n, double scale, uint64_t seed) {
    const int w = im.width();
    const int h = im.height();
    const int nc = im.channels();
    const double cell = std::sqrt(static_cast<double>(w) * h / static_cast<double>(n));
    const int gx = std::clamp(static_cast<int>(std::round(w / cell)), 1, w);
    const int gy = std::clamp(static_cast<int>(std::round(h / cell)), 1, h);
    Rng rng(seed, 0x7e57ab1e);
    std::vector<float> out;
    out.reserve(static_cast<size_t>(gx) * gy);
    for (int j = 0; j < gy; ++j) {
        const int y0 = static_cast<int>(static_cast<int64_t>(j) * h / gy);
        const int y1 = static_cast<int>(static_cast<int64_t>(j + 1) * h / gy);
        for (int i = 0; i < gx; ++i) {
            const int x0 = static_cast<int>(static_cast<int64_t>(i) * w / gx);
            const int x1 = static_cast<int>(static_cast<int64_t>(i + 1) * w / gx);
            const int x = x0 + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(x1 - x0)));
            const int y = y0 + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(y1 - y0)));
            const float* p = im.pixel(x, y);
            out.push_back(static_cast<float>(scale * (nc >= 3 ? luma(p) : p[0])));
        }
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
BrightnessHistogram sample_histogram(
    const Image& im, const cv::Mat& foveal, double scale, uint64_t seed, WardReport* rep) {
    std::vector<float> fov_lum;
    fov_lum.reserve(foveal.total());
    for (int y = 0; y < foveal.rows; ++y) {
        const cv::Vec3f* d = foveal.ptr<cv::Vec3f>(y);
        for (int x = 0; x < foveal.cols; ++x) {
            fov_lum.push_back(static_cast<float>(scale * luma(&d[x][0])));
        }
    }
    const size_t npoints = std::min(fov_lum.size() * 16, im.pixel_count());
    rep->point_samples = npoints;
    BrightnessHistogram hist = build_histogram(fov_lum, point_samples(im, npoints, scale, seed));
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
    if (use.acuity && visual_acuity(l5) >= pixels_per_degree(g, w, h, 0.5, 0.5)) {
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
// ΔLt(sqrt(Ld_min Ld_max)) / ΔLt(Lwa) (Ward 1994, pcond.c mapimage), clamped as the header
// describes (a deviation from pcond: the sampled range stays on the display).
double linear_fallback_scale(const BrightnessHistogram& hist,
                             const WardParams& params,
                             double lwa) {
    const double lda = std::exp(0.5 * (std::log(params.ld_min) + std::log(params.ld_max)));
    const bool contrast = params.human.contrast;
    double s = contrast ? threshold_vs_intensity(lda) / threshold_vs_intensity(lwa) : lda / lwa;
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
    if (!rep->linear_fallback &&
        !apply_ceiling(
            hist, params.human.contrast, &curve, &rep->adjusted, &rep->ceiling_iterations)) {
        rep->linear_fallback = true;
        rep->fallback_reason = "ceiling trimming removed almost the whole histogram";
    }
    if (rep->linear_fallback) {
        curve.linear = true;
        curve.linear_scale = linear_fallback_scale(hist, params, rep->log_average);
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
    std::vector<cv::Mat> levels;       // level k has spacing 2^k source pixels; [0], [1] unused
    std::vector<cv::Size> level_size;  // columns x rows of each level (empty: no acuity)
    cv::Mat rate;                      // source pixels per resolvable cycle, per foveal sample
};

// The rate map of AcuityPyramid (pixels per degree over the acuity at the foveal luminance);
// `*max_rate` becomes its largest value, at least 1.
cv::Mat sample_rate_map(
    const cv::Mat& foveal, const ViewGeometry& g, int w, int h, double scale, double* max_rate) {
    cv::Mat rate(g.fvy, g.fvx, CV_32F);
    *max_rate = 1.0;
    for (int y = 0; y < g.fvy; ++y) {
        for (int x = 0; x < g.fvx; ++x) {
            const double ppd = pixels_per_degree(g, w, h, (x + 0.5) / g.fvx, (y + 0.5) / g.fvy);
            const double la = scale * luma(&foveal.at<cv::Vec3f>(y, x)[0]);
            const double r = ppd / visual_acuity(la);
            rate.at<float>(y, x) = static_cast<float>(r);
            *max_rate = std::max(*max_rate, r);
        }
    }
    return rate;
}

AcuityPyramid build_acuity_pyramid(const Image& im,
                                   const cv::Mat& foveal,
                                   const ViewGeometry& g,
                                   double scale) {
    const int w = im.width();
    const int h = im.height();
    AcuityPyramid p;
    double max_rate = 1.0;
    p.rate = sample_rate_map(foveal, g, w, h, scale, &max_rate);
    // OpenCV sees our pixels in place (no copy); CV_32FC(nc) is RGB(A) order, which resize
    // does not care about.
    const cv::Mat src(h, w, CV_32FC(im.channels()), const_cast<float*>(im.data().data()));
    // Level k has spacing 2^k. Level 1 is never stored: its rows are made on the fly in the
    // per-pixel pass (a 30 MB buffer less at 10 MP, whose first-touch page faults cost more
    // than the averaging). Level 2 comes straight from the picture, higher levels from the one
    // below. Exact 2x2 (4x4) box averages, an odd last row/column dropped as pcond does: the
    // integer-ratio INTER_AREA path of OpenCV.
    p.levels.push_back(src);
    p.level_size.push_back(cv::Size(w, h));
    while ((1 << (p.level_size.size() - 1)) < max_rate && p.level_size.back().width > 1 &&
           p.level_size.back().height > 1) {
        const cv::Size next(p.level_size.back().width / 2, p.level_size.back().height / 2);
        p.level_size.push_back(next);
        if (p.level_size.size() == 2) {
            p.levels.emplace_back();  // level 1: made per row
            continue;
        }
        const bool from_picture = p.level_size.size() == 3;
        const cv::Mat& from = from_picture ? src : p.levels.back();
        const int f = from_picture ? 4 : 2;
        const cv::Mat crop = from(cv::Rect(0, 0, next.width * f, next.height * f));
        cv::Mat m = huge_page_mat(next.height, next.width, from.type(), &p.scratch);
        cv::resize(crop, m, m.size(), 0, 0, cv::INTER_AREA);
        p.levels.push_back(m);
    }
    return p;
}

// Planar scratch rows of one band of the per-pixel pass: R, G, B, the sample rate and the veil
// (3 planes), the foveal maps interpolated to the current row, and the pyramid rows
// interpolated vertically to it (level k: cols_k * nc floats).
struct BandRows {
    BandRows(int w, int fvx, const AcuityPyramid& acuity, int nc)
        : buf(static_cast<size_t>(w) * 7) {
        const auto wz = static_cast<size_t>(w);
        pr = buf.data();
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

    std::vector<float> buf;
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
    PixelPass(const Image& im,
              const ViewGeometry& g,
              const HumanVisibility& use,
              const AcuityPyramid& acuity,
              const cv::Mat& veil,
              const WardCurve& curve,
              const WardParams& params,
              double scale,
              float* out);

    /// Maps rows [y0, y1), in order (the level-1 rows rely on it, see Level1Source); returns
    /// how many pixels were fitted into the gamut.
    size_t band(int y0, int y1) const;

private:
    FovealRow foveal_row(int y) const;
    void resample_acuity(int y, const FovealRow& fr, Level1Rows* l1, BandRows* s) const;
    void add_veil(const FovealRow& fr, BandRows* s) const;
    size_t display_row(BandRows* s, float* o) const;

    const Image& im_;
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
    float* const out_;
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
    const Encoder encode_;
};

PixelPass::PixelPass(const Image& im,
                     const ViewGeometry& g,
                     const HumanVisibility& use,
                     const AcuityPyramid& acuity,
                     const cv::Mat& veil,
                     const WardCurve& curve,
                     const WardParams& params,
                     double scale,
                     float* out)
    : im_(im),
      g_(g),
      use_(use),
      acuity_(acuity),
      veil_(veil),
      curve_(curve),
      w_(im.width()),
      h_(im.height()),
      nc_(im.channels()),
      grey_(nc_ == 1),
      cstep_(grey_ ? 0 : 1),
      oc_(grey_ ? 1 : 3),
      out_(out),
      fx_(make_axis(w_, g.fvx)),
      fx_segments_(make_segments(fx_)),
      top_(static_cast<int>(acuity.level_size.size()) - 1),
      keep_(use.glare ? static_cast<float>(1.0 - kVeilFraction) : 1.0f),
      fscale_(static_cast<float>(scale)),
      encode_(params.display) {
    for (size_t k = 0; k < acuity.level_size.size(); ++k) {
        level_x_.push_back(make_axis_scaled(
            w_, acuity.level_size[k].width, std::ldexp(1.0, -static_cast<int>(k))));
    }
    // Made before the pass overwrites the picture (see Level1Source).
    if (acuity.level_size.size() > 1) {
        level1_ =
            Level1Source(im, acuity.level_size[1].width, acuity.level_size[1].height, kBandRows);
    }
    use_table_ = !curve.black && !curve.linear;
    if (use_table_) {
        const int lo_exp = static_cast<int>(std::floor(std::log2(std::exp(curve.bw_min) / scale)));
        const int hi_exp = static_cast<int>(std::ceil(std::log2(std::exp(curve.bw_max) / scale)));
        table_.build(std::max(lo_exp, -120),
                     std::min(std::max(hi_exp, lo_exp + 1), 120),
                     [&](double y) { return curve.display_value(scale * y); });
    }
    lin_a_ = static_cast<float>(curve.linear_scale * scale / (params.ld_max - params.ld_min));
    lin_b_ = static_cast<float>(-params.ld_min / (params.ld_max - params.ld_min));
}

size_t PixelPass::band(int y0, int y1) const {
    BandRows s(w_, g_.fvx, acuity_, nc_);
    Level1Rows l1(level1_, y0, y1);
    size_t clipped = 0;
    for (int y = y0; y < y1; ++y) {
        const FovealRow fr = foveal_row(y);
        // The input pixel, planar.
        deinterleave_row(im_.row(y), nc_, s.pr, s.pg, s.pb, w_);
        if (use_.acuity) {
            resample_acuity(y, fr, &l1, &s);
        }
        if (use_.glare) {
            add_veil(fr, &s);
        }
        if (use_.color_loss) {
            colour_loss_row(s.pr, s.pg, s.pb, fscale_, w_);
        }
        clipped += display_row(&s, out_ + static_cast<size_t>(y) * w_ * oc_);
    }
    return clipped;
}

// Vertical interpolation of the foveal maps for row y, once per row.
FovealRow PixelPass::foveal_row(int y) const {
    double v = (y + 0.5) * g_.fvy / h_ - 0.5;
    v = std::clamp(v, 0.0, static_cast<double>(g_.fvy - 1));
    FovealRow fr;
    fr.y0 = std::min(static_cast<int>(v), std::max(0, g_.fvy - 2));
    fr.y1 = std::min(fr.y0 + 1, g_.fvy - 1);
    fr.t = static_cast<float>(v - fr.y0);
    return fr;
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
        double u = (y + 0.5) * std::ldexp(1.0, -static_cast<int>(k)) - 0.5;
        u = std::clamp(u, 0.0, static_cast<double>(rows_k - 1));
        const int ly = std::min(static_cast<int>(u), std::max(0, rows_k - 2));
        const int ly1 = std::min(ly + 1, rows_k - 1);
        const float* a = k == 1 ? l1->row(ly, y) : acuity_.levels[k].ptr<float>(ly);
        const float* b = k == 1 ? l1->row(ly1, y) : acuity_.levels[k].ptr<float>(ly1);
        lerp_rows(a, b, static_cast<float>(u - ly), s->level_row[k].data(), s->level_row[k].size());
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
                out[c] = a0 + t * (b[c * cstep] - a0);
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
    luma_row(s->pr, s->pg, s->pb, lum, w);
    if (use_table_) {
        for (int x = 0; x < w; ++x) {
            dv[x] = table_(lum[x]);
        }
    } else if (curve_.black) {
        std::fill(dv, dv + w, 0.0f);
    } else {
        const float lin_a = lin_a_;
        const float lin_b = lin_b_;
        for (int x = 0; x < w; ++x) {
            dv[x] = std::min(1.0f, std::max(0.0f, lin_a * lum[x] + lin_b));
        }
    }
    if (grey_) {
        for (int x = 0; x < w; ++x) {
            o[x] = encode_(dv[x]);
        }
        return 0;
    }
    scale_row(s->pr, s->pg, s->pb, lum, dv, w);
    const size_t clipped = fit_gamut_row(s->pr, s->pg, s->pb, dv, lum, w);
    encode_.encode_rgb(s->pr, s->pg, s->pb, o, w);
    return clipped;
}

// Runs the pass over static bands of kBandRows rows (one task each, rows in order inside a
// band: the level-1 rows rely on it, see Level1Source), in 8 groups so that progress is
// reported from the calling thread between them (from 0.3 to 1). Returns the clipped pixels.
size_t run_pass(const PixelPass& pass, int h, const ProgressFn& progress) {
    std::atomic<size_t> clipped{0};
    const int nbands = (h + kBandRows - 1) / kBandRows;
    constexpr int kGroups = 8;
    for (int gi = 0; gi < kGroups; ++gi) {
        const int b0 = nbands * gi / kGroups;
        const int b1 = nbands * (gi + 1) / kGroups;
        tbb::parallel_for(
            tbb::blocked_range<int>(b0, b1, 1), [&](const tbb::blocked_range<int>& br) {
                for (int b = br.begin(); b < br.end(); ++b) {
                    clipped += pass.band(b * kBandRows, std::min(h, (b + 1) * kBandRows));
                }
            });
        progress(0.3 + 0.7 * (gi + 1) / kGroups);
    }
    return clipped.load();
}

}  // namespace

}  // namespace detail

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
    rep.scale = params.scale.value_or(kWhiteEfficacy);
    rep.fov_h = g.fov_h;
    rep.fov_v = g.fov_v;
    rep.fov_source = g.source;
    rep.foveal_width = g.fvx;
    rep.foveal_height = g.fvy;
    rep.curve.ld_min = params.ld_min;
    rep.curve.ld_max = params.ld_max;
    const double scale = rep.scale;
    const bool grey = input.channels() == 1;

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
        // Step 3: the histogram; what of step 6 is worth doing; glare's veil on the foveal grid.
        const BrightnessHistogram hist =
            sample_histogram(im, scan.foveal, scale, params.seed, &rep);
        rep.applied = worth_doing(params, hist, g, w, h, grey, &rep);
        const HumanVisibility use = rep.applied;
        const cv::Mat veil = use.glare ? compute_veil(scan.foveal) : cv::Mat();
        progress(0.2);
        // Steps 4-5: the mapping.
        find_mapping(hist, params, &rep);
        // Step 6's acuity: the sample rates and the pyramid.
        const AcuityPyramid acuity =
            use.acuity ? build_acuity_pyramid(im, scan.foveal, g, scale) : AcuityPyramid();
        progress(0.3);
        // Steps 6-7 per pixel.
        OutputImage out(input, owned, grey ? 1 : 3);
        const PixelPass pass(im, g, use, acuity, veil, rep.curve, params, scale, out.data());
        rep.clipped_pixels = run_pass(pass, h, progress);
        result.image = out.take();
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
