// SPDX-License-Identifier: MIT
#include "hdr/merge/align.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <tbb/parallel_for.h>

#include "merge/merge_impl.h"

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
    std::vector<Histogram> cdfs;  // cdf_of(levels[i]), computed once per frame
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
    for (const cv::Mat& level : p.levels) {
        p.cdfs.push_back(cdf_of(level));
    }
    return p;
}

/// Threshold and exclusion bitmaps of one level (Ward 2003, section 2) in one byte per pixel:
/// bit 0 is the threshold bit (grey > threshold), bit 1 the exclusion bit (grey outside
/// threshold ± exclude, i.e. informative).
cv::Mat bitmaps(const cv::Mat& grey, int threshold, int exclude) {
    cv::Mat out(grey.size(), CV_8U);
    std::array<uint8_t, 256> code{};
    for (int v = 0; v < 256; ++v) {
        code[static_cast<size_t>(v)] = static_cast<uint8_t>(
            (v > threshold ? 1 : 0) | (v < threshold - exclude || v > threshold + exclude ? 2 : 0));
    }
    for (int y = 0; y < grey.rows; ++y) {
        const auto* g = grey.ptr<uint8_t>(y);
        auto* o = out.ptr<uint8_t>(y);
        for (int x = 0; x < grey.cols; ++x) {
            o[x] = code[g[x]];
        }
    }
    return out;
}

/// Differing and informative bits of `a` against `b` moved by (dx, dy) (b's pixel (x, y) lands
/// on a's (x + dx, y + dy); nothing moves in at the borders, which counts as excluded): Ward's
/// XOR of the threshold bitmaps ANDed with both exclusion bitmaps, counted without making the
/// shifted bitmaps (the same counts, in one pass over the overlap).
struct BitCounts {
    int64_t differing = 0;
    int64_t informative = 0;
};

BitCounts count_bits(const cv::Mat& a, const cv::Mat& b, int dx, int dy) {
    BitCounts c;
    const int w = a.cols - std::abs(dx);
    const int h = a.rows - std::abs(dy);
    if (w <= 0 || h <= 0) {
        return c;
    }
    const int ax = std::max(0, dx);
    const int bx = std::max(0, -dx);
    for (int y = std::max(0, dy); y < std::max(0, dy) + h; ++y) {
        const uint8_t* pa = a.ptr<uint8_t>(y) + ax;
        const uint8_t* pb = b.ptr<uint8_t>(y - dy) + bx;
        uint32_t diff = 0;
        uint32_t inf = 0;
        for (int x = 0; x < w; ++x) {
            const uint8_t both = static_cast<uint8_t>((pa[x] & pb[x]) >> 1);  // informative in both
            inf += both;
            diff += static_cast<uint8_t>((pa[x] ^ pb[x]) & both);
        }
        c.differing += diff;
        c.informative += inf;
    }
    return c;
}

struct PairResult {
    Shift shift;
    bool trusted = true;
    bool measurable = true;
    double percentile = 0.5;
    double bit_error = 0;
    double bit_error_unshifted = 0;
    std::string note;
};

/// The shift that lines `b` up with `a`.
PairResult align_pair(const Pyramid& a, const Pyramid& b, const AlignParams& params) {
    PairResult r;
    // A common percentile whose thresholds are furthest from the clipped ends in both frames.
    const Histogram& ca = a.cdfs[0];
    const Histogram& cb = b.cdfs[0];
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
        r.measurable = false;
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
        const auto l = static_cast<size_t>(lev);
        const cv::Mat ba =
            bitmaps(a.levels[l], percentile_of(a.cdfs[l], r.percentile), params.exclude_range);
        const cv::Mat bb =
            bitmaps(b.levels[l], percentile_of(b.cdfs[l], r.percentile), params.exclude_range);
        int64_t best_err = -1;
        int bx = sx;
        int by = sy;
        for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
                const BitCounts c = count_bits(ba, bb, sx + dx, sy + dy);
                // Ties keep the smaller shift, so flat frames stay put.
                if (best_err < 0 || c.differing < best_err ||
                    (c.differing == best_err &&
                     std::abs(sx + dx) + std::abs(sy + dy) < std::abs(bx) + std::abs(by))) {
                    best_err = c.differing;
                    bx = sx + dx;
                    by = sy + dy;
                    if (lev == 0) {
                        informative = static_cast<double>(c.informative);
                    }
                }
            }
        }
        sx = bx;
        sy = by;
        if (lev == 0) {
            r.bit_error = informative > 0 ? static_cast<double>(best_err) / informative : 1.0;
            // The same measure without any shift, to tell a real misalignment (which the shift
            // explains) from moving objects or noise (which it does not).
            const BitCounts c0 = count_bits(ba, bb, 0, 0);
            r.bit_error_unshifted = c0.informative > 0 ? static_cast<double>(c0.differing) /
                                                             static_cast<double>(c0.informative)
                                                       : 1.0;
        }
    }
    r.shift = {sx, sy};
    const int limit = (1 << nlev) - 1;
    const double frac = informative / static_cast<double>(a.levels[0].total());
    if (frac < params.min_informative_fraction) {
        r.trusted = false;
        r.measurable = false;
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
        const int med = percentile_of(pyr[k].cdfs[0], 0.5);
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
    if (ecc_max_size < 64 || ecc_max_size > 16384) {
        return make_error(
            ErrorCode::kInvalidArgument, "", "align ecc_max_size must be in 64..16384");
    }
    if (ecc_iterations < 1 || ecc_iterations > 1000) {
        return make_error(
            ErrorCode::kInvalidArgument, "", "align ecc_iterations must be in 1..1000");
    }
    if (!(min_correlation > 0.0 && min_correlation < 1.0)) {
        return make_error(
            ErrorCode::kInvalidArgument, "", "align min_correlation must be in (0, 1)");
    }
    if (!(min_gain >= 0.0 && min_gain < 1.0)) {
        return make_error(ErrorCode::kInvalidArgument, "", "align min_gain must be in [0, 1)");
    }
    if (!(max_bit_error_for_translation >= 0.0 && max_bit_error_for_translation < 1.0)) {
        return make_error(ErrorCode::kInvalidArgument,
                          "",
                          "align max_bit_error_for_translation must be in [0, 1)");
    }
    if (!(max_motion > 0.0 && max_motion <= 1.0)) {
        return make_error(ErrorCode::kInvalidArgument, "", "align max_motion must be in (0, 1]");
    }
    return {};
}

Result<AlignModel> parse_align_model(const std::string& name) {
    if (name == "translation") {
        return AlignModel::kTranslation;
    }
    if (name == "similarity") {
        return AlignModel::kSimilarity;
    }
    if (name == "homography") {
        return AlignModel::kHomography;
    }
    return make_error(
        ErrorCode::kInvalidArgument,
        "",
        "unknown alignment model '" + name + "' (valid: translation, similarity, homography)");
}

const char* to_string(AlignModel m) {
    switch (m) {
        case AlignModel::kTranslation:
            return "translation";
        case AlignModel::kSimilarity:
            return "similarity";
        case AlignModel::kHomography:
            return "homography";
    }
    return "?";
}

std::string AlignReport::to_string() const {
    std::ostringstream s;
    s << "reference frame " << reference;
    for (size_t k = 0; k < frames.size(); ++k) {
        const FrameAlignment& f = frames[k];
        s << "\n  frame " << k << ": shift " << f.shift;
        if (static_cast<int>(k) != reference) {
            s << " vs frame " << f.aligned_to << " (p" << std::lround(f.percentile * 100)
              << ", bit error " << f.bit_error << ", unshifted " << f.bit_error_unshifted << ")";
        }
        if (model != AlignModel::kTranslation && static_cast<int>(k) != reference) {
            s << ", " << merge::to_string(model) << " [";
            for (size_t i = 0; i < 9; ++i) {
                s << (i ? (i % 3 ? ", " : "; ") : "") << f.warp[i];
            }
            s << "], ECC correlation " << f.correlation;
        }
        if (f.dropped) {
            s << " DROPPED: " << f.note;
        } else if (!f.trusted) {
            s << " NOT TRUSTED: " << f.note;
        } else if (!f.note.empty()) {
            s << " (" << f.note << ")";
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
    const detail::ExposureOrder chain = detail::exposure_order(exposures, report.reference);
    const std::vector<int>& order = chain.order;
    const int ref_pos = chain.reference_position;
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
        fa.bit_error_unshifted = pr.bit_error_unshifted;
        fa.trusted = pr.trusted;
        fa.measurable = pr.measurable;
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

// --- Warps beyond translation (align_frames, warp_frames) ---

namespace hdr::merge {
namespace {

using Mat3 = cv::Matx33d;

Warp to_warp(const Mat3& m) {
    Warp w;
    for (int i = 0; i < 9; ++i) {
        w[static_cast<size_t>(i)] = m.val[i] / m.val[8];
    }
    return w;
}

Mat3 translation_warp(const Shift& s) {
    return Mat3(1, 0, -s.dx, 0, 1, -s.dy, 0, 0, 1);
}

/// The warp in the coordinates of an image scaled by `f` (p' = f p): S W S⁻¹.
Mat3 rescaled(const Mat3& w, double f) {
    const Mat3 s(f, 0, 0, 0, f, 0, 0, 0, 1);
    const Mat3 si(1 / f, 0, 0, 0, 1 / f, 0, 0, 0, 1);
    return s * w * si;
}

/// The exposure-invariant image of a frame (see align.h): its grey replaced by its rank, at
/// scale `f`, and the mask of pixels that are neither clipped nor black (255 = valid).
struct RankImage {
    cv::Mat rank;  ///< CV_32F in [0, 1]
    cv::Mat mask;  ///< CV_8U
};

RankImage rank_image(const CodeImage& f, double scale) {
    const int top = f.levels() - 1;
    cv::Mat grey(f.height, f.width, CV_16U);
    cv::Mat valid(f.height, f.width, CV_8U);
    std::vector<double> hist(static_cast<size_t>(f.levels()), 0.0);
    const int lo = std::max(1, top / 50);
    const int hi = top - std::max(1, top / 50);
    for (int y = 0; y < f.height; ++y) {
        const uint16_t* src = f.data.data() + static_cast<size_t>(y) * f.width * f.channels;
        auto* g = grey.ptr<uint16_t>(y);
        auto* v = valid.ptr<uint8_t>(y);
        for (int x = 0; x < f.width; ++x) {
            unsigned value;
            unsigned peak;
            if (f.channels == 3) {
                const unsigned r = src[3 * x];
                const unsigned gg = src[3 * x + 1];
                const unsigned b = src[3 * x + 2];
                value = (54 * r + 183 * gg + 19 * b) >> 8;
                peak = std::max({r, gg, b});
            } else {
                value = src[x];
                peak = value;
            }
            g[x] = static_cast<uint16_t>(value);
            v[x] =
                (peak < static_cast<unsigned>(hi) && value > static_cast<unsigned>(lo)) ? 255 : 0;
            hist[value] += 1.0;
        }
    }
    // Mid-ranks: rank(v) = fraction of pixels below v plus half of those at v. A tie group
    // (all the clipped pixels, all the black ones) then takes the mean rank its pixels have in
    // a frame that resolves them, so the edge of a clipped region lies where it lies there, and
    // smoothing does not move it (with upper ranks it moved by ~0.3 px).
    std::vector<float> cdf(hist.size());
    double acc = 0;
    const double n = static_cast<double>(f.pixel_count());
    for (size_t i = 0; i < hist.size(); ++i) {
        cdf[i] = static_cast<float>((acc + 0.5 * hist[i]) / n);
        acc += hist[i];
    }
    cv::Mat rank(f.height, f.width, CV_32F);
    for (int y = 0; y < f.height; ++y) {
        const auto* g = grey.ptr<uint16_t>(y);
        auto* r = rank.ptr<float>(y);
        for (int x = 0; x < f.width; ++x) {
            r[x] = cdf[g[x]];
        }
    }
    RankImage out;
    if (scale < 1.0) {
        const cv::Size size(std::max(8, static_cast<int>(std::lround(f.width * scale))),
                            std::max(8, static_cast<int>(std::lround(f.height * scale))));
        cv::resize(rank, out.rank, size, 0, 0, cv::INTER_AREA);
        cv::Mat vf;
        cv::resize(valid, vf, size, 0, 0, cv::INTER_AREA);
        cv::compare(vf, 254, out.mask, cv::CMP_GE);
    } else {
        out.rank = rank;
        out.mask = valid;
    }
    return out;
}

/// A pyramid of rank images, [0] the finest (the working scale).
struct RankPyramid {
    std::vector<RankImage> levels;
    std::vector<double> scale;  ///< each level's scale relative to the full frame
};

RankPyramid rank_pyramid(const CodeImage& f, int max_size) {
    RankPyramid p;
    const double s0 = std::min(1.0, static_cast<double>(max_size) / std::max(f.width, f.height));
    p.levels.push_back(rank_image(f, s0));
    p.scale.push_back(static_cast<double>(p.levels[0].rank.cols) / f.width);
    // Halve down to 200-400 px on the longer side: coarse levels absorb rotations that the
    // translation start leaves (1° is 17 px at the corners of a 1000 px frame). Smaller levels
    // have too few pixels for 4-8 parameters (ECC then zooms into a patch).
    while (std::max(p.levels.back().rank.cols, p.levels.back().rank.rows) >= 400) {
        const RankImage& prev = p.levels.back();
        RankImage next;
        cv::pyrDown(prev.rank, next.rank);
        cv::Mat mf;
        prev.mask.convertTo(mf, CV_32F, 1.0 / 255.0);
        cv::pyrDown(mf, mf);
        cv::compare(mf, 0.99, next.mask, cv::CMP_GE);
        p.scale.push_back(p.scale.back() * next.rank.cols / static_cast<double>(prev.rank.cols));
        p.levels.push_back(std::move(next));
    }
    return p;
}

/// The nearest similarity (rotation, uniform scale, translation) to an affine warp (2×3,
/// CV_64F): the conformal part of its 2×2 block, in the least-squares sense.
void project_to_similarity(cv::Mat& w) {
    const double a = w.at<double>(0, 0);
    const double b = w.at<double>(0, 1);
    const double c = w.at<double>(1, 0);
    const double d = w.at<double>(1, 1);
    const double p = 0.5 * (a + d);
    const double q = 0.5 * (c - b);
    w.at<double>(0, 0) = p;
    w.at<double>(0, 1) = -q;
    w.at<double>(1, 0) = q;
    w.at<double>(1, 1) = p;
}

struct PairWarp {
    Mat3 warp = Mat3::eye();  ///< template (anchor) coordinates -> frame coordinates
    double correlation = 0;
    bool ok = false;
    /// Not ok because too few pixels are informative in both frames (inherit, do not drop).
    bool unmeasurable = false;
    /// Fraction of the pixels informative (neither clipped nor black) in both frames.
    double informative = 0;
    std::string note;
};

/// ECC at one level from `wl` (that level's coordinates) with `motion`; returns the warp in
/// those coordinates and the correlation, or throws cv::Exception.
std::pair<Mat3, double> ecc_level(const cv::Mat& t,
                                  const cv::Mat& in,
                                  const Mat3& wl,
                                  int motion,
                                  const cv::TermCriteria& criteria,
                                  int blur) {
    const bool full = motion == cv::MOTION_HOMOGRAPHY;
    cv::Mat m(full ? 3 : 2, 3, CV_32F);
    for (int i = 0; i < m.rows; ++i) {
        for (int j = 0; j < 3; ++j) {
            m.at<float>(i, j) = static_cast<float>(wl(i, j) / wl(2, 2));
        }
    }
    const double rho = cv::findTransformECC(t, in, m, motion, criteria, cv::noArray(), blur);
    Mat3 back = wl * (1.0 / wl(2, 2));
    for (int i = 0; i < m.rows; ++i) {
        for (int j = 0; j < 3; ++j) {
            back(i, j) = m.at<float>(i, j);
        }
    }
    return {back, rho};
}

/// ECC of `frame` against `anchor`, coarse to fine, from `start` (full-size coordinates).
PairWarp ecc_pair(const RankPyramid& anchor,
                  const RankPyramid& frame,
                  const Mat3& start,
                  const AlignParams& params) {
    PairWarp r;
    const bool homography = params.model == AlignModel::kHomography;
    Mat3 w = start;
    // ECC stops when an iteration raises the correlation by less than 1e-4. At 1e-6 it ran to
    // the iteration limit on real frames (the Nikon D90 stack at half size took 38 s of CPU
    // against 7 s); the corner errors of the synthetic stacks moved by under 0.005 px.
    const cv::TermCriteria criteria(
        cv::TermCriteria::COUNT + cv::TermCriteria::EPS, params.ecc_iterations, 1e-4);
    for (int lev = static_cast<int>(anchor.levels.size()) - 1; lev >= 0; --lev) {
        const RankImage& t = anchor.levels[static_cast<size_t>(lev)];
        const RankImage& in = frame.levels[static_cast<size_t>(lev)];
        const double f = anchor.scale[static_cast<size_t>(lev)];
        const Mat3 wl = rescaled(w, f);
        // The coarse levels fit a rigid motion (3 parameters, stable where few pixels are
        // informative), the finest the asked model; a homography's perspective terms carry
        // over from the start warp unchanged until then.
        const bool finest = lev == 0;
        const int motion = !finest      ? cv::MOTION_EUCLIDEAN
                           : homography ? cv::MOTION_HOMOGRAPHY
                                        : cv::MOTION_AFFINE;
        // Enough pixels that are neither clipped nor black in both frames (the anchor's mask
        // taken to the frame through the current warp)? Otherwise the pair cannot be measured.
        // The masks only decide that: ECC itself runs unmasked, because mid-ranks keep the
        // edges of clipped and black regions where they are in both frames, and masking them
        // out removed the edges that fix rotation (corner errors 0.4-1 px instead of 0.1-0.2).
        cv::Mat anchor_mask;
        cv::warpPerspective(t.mask,
                            anchor_mask,
                            cv::Mat(wl),
                            in.mask.size(),
                            cv::INTER_NEAREST,
                            cv::BORDER_CONSTANT,
                            0);
        cv::Mat mask;
        cv::bitwise_and(in.mask, anchor_mask, mask);
        const int informative = cv::countNonZero(mask);
        r.informative = static_cast<double>(informative) / static_cast<double>(mask.total());
        if (informative < std::max<int>(400, static_cast<int>(0.02 * mask.total()))) {
            r.unmeasurable = true;
            r.note = "too few pixels that are neither clipped nor black in both frames";
            return r;
        }
        try {
            // Smoothing (ECC's Gaussian prefilter) at the coarse levels only: at the finest it
            // biased the warp by 0.1-0.4 px at the corners on the synthetic stacks.
            auto [wn, rho] = ecc_level(t.rank, in.rank, wl, motion, criteria, finest ? 1 : 5);
            if (finest && params.model == AlignModel::kSimilarity) {
                cv::Mat a(2, 3, CV_64F);
                for (int i = 0; i < 2; ++i) {
                    for (int j = 0; j < 3; ++j) {
                        a.at<double>(i, j) = wn(i, j);
                    }
                }
                project_to_similarity(a);
                for (int i = 0; i < 2; ++i) {
                    for (int j = 0; j < 3; ++j) {
                        wn(i, j) = a.at<double>(i, j);
                    }
                }
            }
            r.correlation = rho;
            if (finest && params.min_gain > 0.0) {
                // Occam: the full model must beat a (sub-pixel) translation by min_gain in
                // correlation, or the translation is kept (on tripod stacks the extra degrees
                // of freedom fit noise and tilt the frame by a pixel or two at the corners).
                auto [wt, rho_t] =
                    ecc_level(t.rank, in.rank, wl, cv::MOTION_TRANSLATION, criteria, 1);
                if (rho - rho_t < params.min_gain) {
                    wn = wt;
                    r.correlation = rho_t;
                    r.note = "no better than a translation";
                }
            }
            w = rescaled(wn, 1.0 / f);
        } catch (const cv::Exception& e) {
            r.note = std::string("ECC did not converge (") + e.err + ")";
            return r;
        }
    }
    r.warp = w * (1.0 / w(2, 2));
    r.ok = true;
    return r;
}

/// The largest corner displacement of `w` after removing the mean displacement, over the frame
/// diagonal: how far the warp is from a pure translation.
double non_translational_motion(const Mat3& w, int width, int height) {
    const std::array<cv::Vec3d, 4> corners = {cv::Vec3d(0, 0, 1),
                                              cv::Vec3d(width - 1, 0, 1),
                                              cv::Vec3d(0, height - 1, 1),
                                              cv::Vec3d(width - 1, height - 1, 1)};
    std::array<cv::Vec2d, 4> d;
    cv::Vec2d mean(0, 0);
    for (size_t i = 0; i < 4; ++i) {
        const cv::Vec3d q = w * corners[i];
        d[i] = cv::Vec2d(q[0] / q[2] - corners[i][0], q[1] / q[2] - corners[i][1]);
        mean += d[i] * 0.25;
    }
    double worst = 0;
    for (const cv::Vec2d& v : d) {
        worst = std::max(worst, cv::norm(v - mean));
    }
    return worst / std::hypot(width, height);
}

}  // namespace

Result<AlignResult> align_frames(std::span<const CodeImage> frames,
                                 std::span<const double> exposures,
                                 const AlignParams& params) {
    HDR_ASSIGN_OR_RETURN(AlignResult base, align_translation(frames, exposures, params));
    AlignReport& report = base.report;
    report.model = params.model;
    for (FrameAlignment& f : report.frames) {
        f.warp = to_warp(translation_warp(f.shift));
    }
    if (params.model == AlignModel::kTranslation) {
        // A measurable frame whose shift reached the search limit is misaligned beyond what
        // the bitmaps can search, or shows another scene: dropped, not merged blurred.
        for (FrameAlignment& f : report.frames) {
            if (!f.trusted && f.measurable) {
                f.dropped = true;
            }
        }
        return base;
    }
    const int n = static_cast<int>(frames.size());
    const int ref = report.reference;
    std::vector<RankPyramid> pyr(static_cast<size_t>(n));
    try {
        tbb::parallel_for(0, n, [&](int k) {
            pyr[static_cast<size_t>(k)] =
                rank_pyramid(frames[static_cast<size_t>(k)], params.ecc_max_size);
        });
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "alignment", e.what());
    }
    // Exposure order outwards from the reference, as align_translation chains.
    const detail::ExposureOrder chain = detail::exposure_order(exposures, ref);
    const std::vector<int>& order = chain.order;
    const int ref_pos = chain.reference_position;
    // ECC starts from the bitmaps' translations (place() overwrites the report's shifts).
    const std::vector<Shift> mtb = base.shifts;
    auto pair_for = [&](int k, int anchor) {
        const Shift& sk = mtb[static_cast<size_t>(k)];
        const Shift& sa = mtb[static_cast<size_t>(anchor)];
        const Shift d{sk.dx - sa.dx, sk.dy - sa.dy};
        return ecc_pair(pyr[static_cast<size_t>(anchor)],
                        pyr[static_cast<size_t>(k)],
                        translation_warp(d),
                        params);
    };
    // Every frame against its neighbour, in parallel; a frame whose neighbour is dropped is
    // redone below against the nearest kept frame.
    std::vector<PairWarp> pairs(static_cast<size_t>(n));
    try {
        tbb::parallel_for(0, n, [&](int k) {
            const FrameAlignment& f = report.frames[static_cast<size_t>(k)];
            if (k != ref && f.measurable) {
                pairs[static_cast<size_t>(k)] = pair_for(k, f.aligned_to);
            }
        });
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "alignment", e.what());
    }
    std::vector<Mat3> warps(static_cast<size_t>(n), Mat3::eye());
    auto place = [&](int k) {
        FrameAlignment& f = report.frames[static_cast<size_t>(k)];
        int anchor = f.aligned_to;
        while (anchor != ref && report.frames[static_cast<size_t>(anchor)].dropped) {
            anchor = report.frames[static_cast<size_t>(anchor)].aligned_to;
        }
        // A measurable frame whose translation hit the search limit still gets ECC, from its
        // anchor's position: it is kept only if ECC finds it.
        PairWarp pw = !f.measurable            ? PairWarp{}
                      : anchor == f.aligned_to ? pairs[static_cast<size_t>(k)]
                                               : pair_for(k, anchor);
        // ECC failing where the bitmaps agree almost everywhere after their shift (a frame
        // black but for a few windows, whose mid-ranks are mostly noise) says that ECC cannot
        // measure the pair, not that the frame shows something else: keep the translation.
        // Without the bitmaps' word (not trusted, or many differing bits) the frame is dropped.
        if (!pw.unmeasurable && f.measurable && f.trusted &&
            f.bit_error <= params.max_bit_error_for_translation &&
            (!pw.ok || pw.correlation < params.min_correlation)) {
            pw.unmeasurable = true;
            pw.note = pw.ok ? "ECC correlation " + std::to_string(pw.correlation) + " with " +
                                  std::to_string(pw.informative * 100.0) + "% informative pixels"
                            : pw.note;
        }
        if (!f.measurable || pw.unmeasurable) {
            // Too dark or clipped for ECC: the anchor's warp, moved by the bitmaps' translation
            // of the pair when the bitmaps could measure it (the dark St. Louis frames: ECC has
            // too few usable pixels, the bitmaps find their 7-8 px), else unmoved (as in
            // translation).
            Mat3 pair = Mat3::eye();
            if (f.trusted) {
                const Shift& sk = mtb[static_cast<size_t>(k)];
                const Shift& sa = mtb[static_cast<size_t>(anchor)];
                pair = translation_warp({sk.dx - sa.dx, sk.dy - sa.dy});
                f.note = pw.note + "; kept the bitmaps' translation";
            } else if (pw.unmeasurable) {
                f.measurable = false;
                f.note = pw.note;
            }
            warps[static_cast<size_t>(k)] = pair * warps[static_cast<size_t>(anchor)];
            f.aligned_to = anchor;
        } else {
            if (!f.trusted) {
                f.trusted = true;
                f.note.clear();
            }
            f.correlation = pw.correlation;
            const double motion =
                pw.ok ? non_translational_motion(pw.warp, frames[0].width, frames[0].height) : 0.0;
            if (!pw.ok) {
                f.dropped = true;
                f.note = pw.note;
            } else if (pw.correlation < params.min_correlation) {
                f.dropped = true;
                f.note = "ECC correlation " + std::to_string(pw.correlation) + " below " +
                         std::to_string(params.min_correlation);
            } else if (motion > params.max_motion) {
                f.dropped = true;
                f.note = "implausible warp: corners move " + std::to_string(motion * 100.0) +
                         "% of the diagonal beyond a translation";
            }
            // x_k = W_pair x_anchor and x_anchor = W_anchor x_ref.
            warps[static_cast<size_t>(k)] = pw.warp * warps[static_cast<size_t>(anchor)];
            f.aligned_to = anchor;
        }
        f.warp = to_warp(warps[static_cast<size_t>(k)]);
        f.shift = {static_cast<int>(std::lround(-f.warp[2])),
                   static_cast<int>(std::lround(-f.warp[5]))};
    };
    try {
        for (int i = ref_pos + 1; i < n; ++i) {
            place(order[static_cast<size_t>(i)]);
        }
        for (int i = ref_pos - 1; i >= 0; --i) {
            place(order[static_cast<size_t>(i)]);
        }
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "alignment", e.what());
    }
    AlignResult out;
    for (const FrameAlignment& f : report.frames) {
        out.shifts.push_back(f.shift);
    }
    out.report = std::move(report);
    return out;
}

Result<WarpedFrames> warp_frames(std::span<const CodeImage> frames, const AlignReport& report) {
    HDR_CHECK(report.frames.size() == frames.size())
        << report.frames.size() << " alignments for " << frames.size() << " frames";
    WarpedFrames out;
    for (size_t k = 0; k < frames.size(); ++k) {
        HDR_CHECK(frames[k].width == frames[0].width && frames[k].height == frames[0].height &&
                  frames[k].channels == frames[0].channels);
        if (!report.frames[k].dropped) {
            out.kept.push_back(static_cast<int>(k));
        }
    }
    const int w = frames[0].width;
    const int h = frames[0].height;
    out.frames.resize(out.kept.size());
    out.coverage.resize(out.kept.size());
    try {
        tbb::parallel_for(size_t{0}, out.kept.size(), [&](size_t i) {
            const size_t k = static_cast<size_t>(out.kept[i]);
            const CodeImage& f = frames[k];
            const Warp& wp = report.frames[k].warp;
            if (wp == kIdentityWarp) {
                out.frames[i] = f;
                out.coverage[i] = Image(w, h, 1, 1.0f);
                return;
            }
            const cv::Mat m(3, 3, CV_64F, const_cast<double*>(wp.data()));
            const cv::Mat src(h, w, CV_16UC(f.channels), const_cast<uint16_t*>(f.data.data()));
            CodeImage dst = f;
            cv::Mat dm(h, w, CV_16UC(f.channels), dst.data.data());
            cv::warpPerspective(src,
                                dm,
                                m,
                                src.size(),
                                cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                                cv::BORDER_REPLICATE);
            const cv::Mat ones(h, w, CV_32F, cv::Scalar(1.0f));
            cv::Mat cov;
            cv::warpPerspective(ones,
                                cov,
                                m,
                                ones.size(),
                                cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                                cv::BORDER_CONSTANT,
                                0);
            Image c(w, h, 1);
            for (int y = 0; y < h; ++y) {
                const auto* s = cov.ptr<float>(y);
                float* d = c.row(y);
                for (int x = 0; x < w; ++x) {
                    d[x] = s[x] >= 0.999f ? 1.0f : 0.0f;
                }
            }
            out.frames[i] = std::move(dst);
            out.coverage[i] = std::move(c);
        });
    } catch (const cv::Exception& e) {
        return make_error(ErrorCode::kInternal, "warping", e.what());
    }
    return out;
}

std::array<int, 4> common_coverage(std::span<const Image> coverage, int width, int height) {
    int x0 = 0;
    int y0 = 0;
    int x1 = width;
    int y1 = height;
    auto holes_in = [&](int ax, int ay, int bx, int by) {
        size_t holes = 0;
        for (const Image& c : coverage) {
            for (int y = ay; y < by; ++y) {
                for (int x = ax; x < bx; ++x) {
                    holes += c.at(x, y) < 1.0f;
                }
            }
        }
        return holes;
    };
    while (x1 - x0 > 1 && y1 - y0 > 1) {
        const std::array<size_t, 4> holes = {holes_in(x0, y0, x1, y0 + 1),   // top
                                             holes_in(x0, y1 - 1, x1, y1),   // bottom
                                             holes_in(x0, y0, x0 + 1, y1),   // left
                                             holes_in(x1 - 1, y0, x1, y1)};  // right
        const auto worst = std::max_element(holes.begin(), holes.end());
        if (*worst == 0) {
            break;
        }
        switch (worst - holes.begin()) {
            case 0:
                ++y0;
                break;
            case 1:
                --y1;
                break;
            case 2:
                ++x0;
                break;
            default:
                --x1;
                break;
        }
    }
    return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace hdr::merge
