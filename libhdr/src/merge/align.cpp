// SPDX-License-Identifier: MIT
#include "hdr/merge/align.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

namespace hdr::merge {
namespace {

using Histogram = std::array<double, 256>;

/// Grey as in Ward 2003, section 2: (54 R + 183 G + 19 B) / 256, on 8-bit codes.
cv::Mat to_grey(const CodeImage& f) {
    cv::Mat grey(f.height, f.width, CV_8U);
    const int shift = f.bits - 8;
    for (int y = 0; y < f.height; ++y) {
        const uint16_t* src = f.data.data() + static_cast<size_t>(y) * f.width * f.channels;
        auto* dst = grey.ptr<uint8_t>(y);
        if (f.channels == 3) {
            for (int x = 0; x < f.width; ++x) {
                const unsigned r = src[3 * x] >> shift;
                const unsigned g = src[3 * x + 1] >> shift;
                const unsigned b = src[3 * x + 2] >> shift;
                dst[x] = static_cast<uint8_t>((54 * r + 183 * g + 19 * b) >> 8);
            }
        } else {
            for (int x = 0; x < f.width; ++x) {
                dst[x] = static_cast<uint8_t>(src[x] >> shift);
            }
        }
    }
    return grey;
}

/// Cumulative fractions: cdf[v] = fraction of pixels <= v.
Histogram cdf_of(const cv::Mat& grey) {
    Histogram h{};
    for (int y = 0; y < grey.rows; ++y) {
        const auto* p = grey.ptr<uint8_t>(y);
        for (int x = 0; x < grey.cols; ++x) {
            h[p[x]] += 1.0;
        }
    }
    double acc = 0;
    const double n = static_cast<double>(grey.total());
    for (double& v : h) {
        acc += v;
        v = acc / n;
    }
    return h;
}

int percentile_of(const Histogram& cdf, double p) {
    return static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), p) - cdf.begin());
}

struct Pyramid {
    std::vector<cv::Mat> levels;  // [0] is full resolution
};

Pyramid build_pyramid(const CodeImage& f, int max_bits) {
    Pyramid p;
    p.levels.push_back(to_grey(f));
    // Stop halving at 8 px: a coarser level has too few bits to score a shift.
    while (static_cast<int>(p.levels.size()) < max_bits && p.levels.back().cols >= 16 &&
           p.levels.back().rows >= 16) {
        cv::Mat half;
        cv::resize(p.levels.back(),
                   half,
                   cv::Size(p.levels.back().cols / 2, p.levels.back().rows / 2),
                   0,
                   0,
                   cv::INTER_AREA);
        p.levels.push_back(half);
    }
    return p;
}

/// Threshold and exclusion bitmaps of one level (Ward 2003, section 2).
void bitmaps(const cv::Mat& grey, int threshold, int exclude, cv::Mat* tb, cv::Mat* eb) {
    cv::compare(grey, threshold, *tb, cv::CMP_GT);
    cv::Mat lo;
    cv::Mat hi;
    cv::compare(grey, threshold - exclude, lo, cv::CMP_LT);
    cv::compare(grey, threshold + exclude, hi, cv::CMP_GT);
    cv::bitwise_or(lo, hi, *eb);
}

/// `src` moved by (dx, dy), zero-filled (as excluded) where nothing moves in.
cv::Mat shifted(const cv::Mat& src, int dx, int dy) {
    cv::Mat dst = cv::Mat::zeros(src.size(), src.type());
    const int w = src.cols - std::abs(dx);
    const int h = src.rows - std::abs(dy);
    if (w <= 0 || h <= 0) {
        return dst;
    }
    src(cv::Rect(std::max(0, -dx), std::max(0, -dy), w, h))
        .copyTo(dst(cv::Rect(std::max(0, dx), std::max(0, dy), w, h)));
    return dst;
}

struct PairResult {
    Shift shift;
    bool trusted = true;
    double percentile = 0.5;
    double bit_error = 0;
    std::string note;
};

/// The shift that lines `b` up with `a`.
PairResult align_pair(const Pyramid& a, const Pyramid& b, const AlignParams& params) {
    PairResult r;
    // A common percentile whose thresholds are furthest from the clipped ends in both frames.
    const Histogram ca = cdf_of(a.levels[0]);
    const Histogram cb = cdf_of(b.levels[0]);
    int best_margin = -1;
    for (int i = 2; i <= 98; ++i) {
        const double p = i / 100.0;
        const int ta = percentile_of(ca, p);
        const int tb = percentile_of(cb, p);
        const int margin = std::min({ta, 255 - ta, tb, 255 - tb});
        if (margin > best_margin ||
            (margin == best_margin && std::abs(p - 0.5) < std::abs(r.percentile - 0.5))) {
            best_margin = margin;
            r.percentile = p;
        }
    }
    if (best_margin < params.min_margin) {
        r.trusted = false;
        r.note = "frame nearly black or clipped: best threshold only " +
                 std::to_string(best_margin) + " codes from an end";
        return r;
    }
    const int nlev = static_cast<int>(std::min(a.levels.size(), b.levels.size()));
    int sx = 0;
    int sy = 0;
    double informative = 0;
    for (int lev = nlev - 1; lev >= 0; --lev) {
        sx *= 2;
        sy *= 2;
        const cv::Mat& ga = a.levels[static_cast<size_t>(lev)];
        const cv::Mat& gb = b.levels[static_cast<size_t>(lev)];
        cv::Mat tba, eba, tbb, ebb;
        bitmaps(ga, percentile_of(cdf_of(ga), r.percentile), params.exclude_range, &tba, &eba);
        bitmaps(gb, percentile_of(cdf_of(gb), r.percentile), params.exclude_range, &tbb, &ebb);
        int best_err = -1;
        int bx = sx;
        int by = sy;
        cv::Mat diff;
        cv::Mat mask;
        for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
                const cv::Mat t = shifted(tbb, sx + dx, sy + dy);
                const cv::Mat e = shifted(ebb, sx + dx, sy + dy);
                cv::bitwise_xor(tba, t, diff);
                cv::bitwise_and(eba, e, mask);
                cv::bitwise_and(diff, mask, diff);
                const int err = cv::countNonZero(diff);
                // Ties keep the smaller shift, so flat frames stay put.
                if (best_err < 0 || err < best_err ||
                    (err == best_err &&
                     std::abs(sx + dx) + std::abs(sy + dy) < std::abs(bx) + std::abs(by))) {
                    best_err = err;
                    bx = sx + dx;
                    by = sy + dy;
                    if (lev == 0) {
                        informative = cv::countNonZero(mask);
                    }
                }
            }
        }
        sx = bx;
        sy = by;
        if (lev == 0) {
            r.bit_error = informative > 0 ? best_err / informative : 1.0;
        }
    }
    r.shift = {sx, sy};
    const int limit = (1 << nlev) - 1;
    const double frac = informative / static_cast<double>(a.levels[0].total());
    if (frac < params.min_informative_fraction) {
        r.trusted = false;
        r.note = "too few informative pixels (" + std::to_string(frac * 100.0) + "%)";
    } else if (std::abs(sx) >= limit || std::abs(sy) >= limit) {
        r.trusted = false;
        r.note = "shift reached the search limit of " + std::to_string(limit) + " px";
    }
    return r;
}

/// The checks of align_translation's documented errors.
Result<void> check_inputs(std::span<const CodeImage> frames,
                          std::span<const double> exposures,
                          const AlignParams& params) {
    HDR_RETURN_IF_ERROR(params.validate());
    if (frames.size() != exposures.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "alignment needs an exposure value for each frame, got " +
                              std::to_string(exposures.size()) + " for " +
                              std::to_string(frames.size()) + " frames");
    }
    if (frames.size() < 2) {
        return make_error(ErrorCode::kInvalidData, "", "alignment needs at least two frames");
    }
    for (size_t k = 0; k < frames.size(); ++k) {
        const CodeImage& f = frames[k];
        if (f.width != frames[0].width || f.height != frames[0].height ||
            f.channels != frames[0].channels || (f.channels != 1 && f.channels != 3) ||
            f.bits < 8 || f.bits > 16 || f.data.size() != f.pixel_count() * f.channels) {
            return make_error(ErrorCode::kInvalidData,
                              "frame " + std::to_string(k),
                              "size, channels or depth differ from frame 0 or are unsupported");
        }
        if (!(exposures[k] > 0.0) || !std::isfinite(exposures[k])) {
            return make_error(ErrorCode::kInvalidData,
                              "frame " + std::to_string(k),
                              "exposure value must be positive and finite");
        }
    }
    if (params.reference >= static_cast<int>(frames.size())) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "reference frame " + std::to_string(params.reference) + " out of range");
    }
    return {};
}

/// The frame whose median grey is closest to 128 (the first of equals).
int middle_grey_frame(const std::vector<Pyramid>& pyr) {
    int reference = 0;
    int best = 256;
    for (size_t k = 0; k < pyr.size(); ++k) {
        const int med = percentile_of(cdf_of(pyr[k].levels[0]), 0.5);
        if (std::abs(med - 128) < best) {
            best = std::abs(med - 128);
            reference = static_cast<int>(k);
        }
    }
    return reference;
}

}  // namespace

Result<void> AlignParams::validate() const {
    if (max_bits < 1 || max_bits > 10) {
        return make_error(ErrorCode::kInvalidArgument, "", "align max_bits must be in 1..10");
    }
    if (exclude_range < 0 || exclude_range > 32) {
        return make_error(ErrorCode::kInvalidArgument, "", "align exclude_range must be in 0..32");
    }
    if (min_margin < 1 || min_margin > 127) {
        return make_error(ErrorCode::kInvalidArgument, "", "align min_margin must be in 1..127");
    }
    if (!(min_informative_fraction >= 0.0 && min_informative_fraction < 1.0)) {
        return make_error(
            ErrorCode::kInvalidArgument, "", "align min_informative_fraction must be in [0, 1)");
    }
    return {};
}

std::string AlignReport::to_string() const {
    std::ostringstream s;
    s << "reference frame " << reference;
    for (size_t k = 0; k < frames.size(); ++k) {
        const FrameAlignment& f = frames[k];
        s << "\n  frame " << k << ": shift " << f.shift;
        if (static_cast<int>(k) != reference) {
            s << " vs frame " << f.aligned_to << " (p" << std::lround(f.percentile * 100)
              << ", bit error " << f.bit_error << ")";
        }
        if (!f.trusted) {
            s << " NOT TRUSTED: " << f.note;
        }
    }
    return s.str();
}

Result<AlignResult> align_translation(std::span<const CodeImage> frames,
                                      std::span<const double> exposures,
                                      const AlignParams& params) {
    HDR_RETURN_IF_ERROR(check_inputs(frames, exposures, params));
    const int n = static_cast<int>(frames.size());
    std::vector<Pyramid> pyr(static_cast<size_t>(n));
    try {
        tbb::parallel_for(0, n, [&](int k) {
            pyr[static_cast<size_t>(k)] =
                build_pyramid(frames[static_cast<size_t>(k)], params.max_bits);
        });
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "alignment", e.what());
    }

    AlignReport report;
    report.frames.resize(static_cast<size_t>(n));
    report.reference = params.reference >= 0 ? params.reference : middle_grey_frame(pyr);
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return exposures[static_cast<size_t>(a)] < exposures[static_cast<size_t>(b)];
    });
    const int ref_pos =
        static_cast<int>(std::find(order.begin(), order.end(), report.reference) - order.begin());
    // Each frame's neighbour towards the reference in exposure order.
    std::vector<int> neighbour(static_cast<size_t>(n), -1);
    for (int i = 0; i < n; ++i) {
        if (i != ref_pos) {
            neighbour[static_cast<size_t>(order[static_cast<size_t>(i)])] =
                order[static_cast<size_t>(i < ref_pos ? i + 1 : i - 1)];
        }
    }
    std::vector<PairResult> pairs(static_cast<size_t>(n));
    try {
        tbb::parallel_for(0, n, [&](int k) {
            const int nb = neighbour[static_cast<size_t>(k)];
            if (nb >= 0) {
                pairs[static_cast<size_t>(k)] =
                    align_pair(pyr[static_cast<size_t>(nb)], pyr[static_cast<size_t>(k)], params);
            }
        });
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "alignment", e.what());
    }
    // Accumulate outwards from the reference: shift_k = shift_neighbour + pair shift.
    auto place = [&](int k) {
        FrameAlignment& fa = report.frames[static_cast<size_t>(k)];
        const int nb = neighbour[static_cast<size_t>(k)];
        const PairResult& pr = pairs[static_cast<size_t>(k)];
        const Shift base = report.frames[static_cast<size_t>(nb)].shift;
        fa.aligned_to = nb;
        fa.percentile = pr.percentile;
        fa.bit_error = pr.bit_error;
        fa.trusted = pr.trusted;
        fa.note = pr.note;
        fa.shift = pr.trusted ? Shift{base.dx + pr.shift.dx, base.dy + pr.shift.dy} : base;
    };
    report.frames[static_cast<size_t>(report.reference)].percentile = 0.5;
    for (int i = ref_pos + 1; i < n; ++i) {
        place(order[static_cast<size_t>(i)]);
    }
    for (int i = ref_pos - 1; i >= 0; --i) {
        place(order[static_cast<size_t>(i)]);
    }
    AlignResult out;
    for (const FrameAlignment& f : report.frames) {
        out.shifts.push_back(f.shift);
    }
    out.report = std::move(report);
    return out;
}

}  // namespace hdr::merge
