// SPDX-License-Identifier: MIT
#pragma once

// Private helpers shared by the tone-mapping operators: input checks, fault scanning and
// sanitising, the output buffer, table-driven transfer functions, gamut fitting and TBB arena
// handling.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/core/image.h"
#include "hdr/tonemap/display.h"

#include "core/parallel_impl.h"

namespace hdr::tonemap::detail {

/// Adds pixel `p` (its first `cc` colour channels) to `f`, in the first category that applies
/// (InputFaults): a NaN or -inf channel, else a +inf channel, else a negative one.
inline void count_pixel_faults(const float* p, int cc, InputFaults* f) {
    bool replaced = false;
    bool clamped = false;
    bool negative = false;
    for (int c = 0; c < cc; ++c) {
        const float v = p[c];
        replaced |= std::isnan(v) || v == -std::numeric_limits<float>::infinity();
        clamped |= v == std::numeric_limits<float>::infinity();
        negative |= v < 0.0f;  // false for NaN
    }
    f->nonfinite_pixels += replaced;
    f->clamped_pixels += clamped && !replaced;
    f->negative_pixels += negative && !replaced && !clamped;
}

/// Counts negative / non-finite pixels (parallel). Only the first min(channels, 3) channels
/// count; a 4th (alpha) channel is ignored because it is dropped.
InputFaults scan_faults(const Image& image);

/// The largest finite colour value of `image` (0 when there is none): what +inf becomes.
float max_finite_colour(const Image& image);

/// A copy of `image` with +inf colour channels set to `inf_value` and NaN, -inf and negative
/// ones to 0.
Image sanitized_copy(const Image& image, float inf_value);

/// The same in place.
void sanitize_in_place(Image* image, float inf_value);

/// What every operator takes: kUnsupported unless `image` is non-empty with 1, 3 or 4 channels.
inline Result<void> check_operator_input(const Image& image) {
    const int nc = image.channels();
    if (image.empty() || !(nc == 1 || nc == 3 || nc == 4)) {
        return make_error(ErrorCode::kUnsupported,
                          "",
                          "tone mapping needs a non-empty image with 1, 3 or 4 channels, got " +
                              image.to_string());
    }
    return {};
}

/// The picture an operator reads, with its bad pixels (`faults`, from scan_faults) fixed as
/// InputFaults says: +inf clamped to the largest finite colour value (recorded in
/// `faults->clamped_to`), NaN, -inf and negative values replaced by 0. `input` itself when it
/// is clean or when the caller gave it up (`owned` == &input, then sanitised in place), else a
/// sanitised copy kept in `*clean`.
inline const Image& sanitised_input(const Image& input,
                                    Image* owned,
                                    InputFaults* faults,
                                    Image* clean) {
    if (faults->total() == 0) {
        return input;
    }
    // One more pass, only for pictures that have +inf (a half EXR written past 65504).
    const float inf_value = faults->clamped_pixels > 0 ? max_finite_colour(input) : 0.0f;
    faults->clamped_to = inf_value;
    if (owned != nullptr) {
        sanitize_in_place(owned, inf_value);
        return input;
    }
    *clean = sanitized_copy(input, inf_value);
    return *clean;
}

/// The display image an operator writes: the buffer of the input the caller gave up (`owned`
/// non-null) when it has the output's channel count, which saves a full-size allocation (each
/// output pixel depends only on the same input pixel once the operator's statistics are
/// computed), else a fresh image of the input's size.
class OutputImage {
public:
    OutputImage(const Image& input, Image* owned, int channels)
        : owned_(owned != nullptr && owned->channels() == channels ? owned : nullptr) {
        if (owned_ == nullptr) {
            image_ = Image(input.width(), input.height(), channels);
        }
    }

    /// The interleaved pixels to write.
    float* data() { return owned_ != nullptr ? owned_->data().data() : image_.data().data(); }

    /// The finished image (without the input's metadata when it reuses the input's buffer).
    Image take() {
        if (owned_ != nullptr) {
            image_ = std::move(*owned_);
            image_.metadata() = Metadata{};
        }
        return std::move(image_);
    }

private:
    Image* owned_;
    Image image_;
};

/// Runs `fn` in a TBB arena of `threads` workers (0 = the calling arena): core's helper.
using hdr::detail::run_in_arena;

/// A function of a positive float tabulated at 1024 nodes per octave on the float bit
/// pattern (the top 10 mantissa bits), interpolated linearly in between; a node spacing of
/// 2^-10 of an octave keeps the interpolation error of smooth curves far below 16-bit
/// quantisation. Written by hand because no library offers a log-spaced table with O(1)
/// lookup, and std::log/std::pow per pixel cost 5-10x more on 10-megapixel images.
class OctaveTable {
public:
    OctaveTable() = default;

    /// Tabulates f on [2^lo_exp, 2^hi_exp].
    template <typename F>
    void build(int lo_exp, int hi_exp, F f) {
        lo_ = std::ldexp(1.0f, lo_exp);
        hi_ = std::ldexp(1.0f, hi_exp);
        base_ = std::bit_cast<uint32_t>(lo_);
        size_t n = static_cast<size_t>(hi_exp - lo_exp) * kPerOctave + 1;
        table_.resize(n + 1);
        for (size_t k = 0; k < n; ++k) {
            float x = std::bit_cast<float>(base_ + static_cast<uint32_t>(k << kShift));
            table_[k] = static_cast<float>(f(static_cast<double>(x)));
        }
        table_[n] = table_[n - 1];
        lo_value_ = table_.front();
        hi_value_ = table_[n - 1];
    }

    float lo() const { return lo_; }

    float hi() const { return hi_; }

    /// f(x) for x in [lo, hi]; clamps to the end values outside (callers handle the tails).
    float operator()(float x) const {
        if (!(x > lo_)) {
            return lo_value_;
        }
        if (x >= hi_) {
            return hi_value_;
        }
        return in_range(x);
    }

    /// f(x) without the range checks. Precondition: lo <= x <= hi.
    float in_range(float x) const {
        uint32_t d = std::bit_cast<uint32_t>(x) - base_;
        uint32_t k = d >> kShift;
        float t = static_cast<float>(d & kMask) * (1.0f / static_cast<float>(1u << kShift));
        return table_[k] + t * (table_[k + 1] - table_[k]);
    }

private:
    static constexpr int kShift = 13;  // 23 mantissa bits - 10
    static constexpr uint32_t kMask = (1u << kShift) - 1;
    static constexpr size_t kPerOctave = 1024;
    float lo_ = 1.0f;
    float hi_ = 1.0f;
    float lo_value_ = 0.0f;
    float hi_value_ = 0.0f;
    uint32_t base_ = 0;
    std::vector<float> table_;
};

/// Table-driven encoding of linear display values.
class Encoder {
public:
    explicit Encoder(const DisplayParams& display);

    float operator()(float v) const {
        if (linear_) {
            return std::clamp(v, 0.0f, 1.0f);
        }
        if (v >= 1.0f) {
            return 1.0f;
        }
        if (!(v > table_.lo())) {
            return v > 0.0f ? tail(v) : 0.0f;
        }
        return table_(v);
    }

    /// out[3 x + c] = (*this)(plane_c[x]) for the planes r, g, b, x < n. Values must be in
    /// [0, 1] (the operators' gamut fitting guarantees it): one range test per value instead
    /// of four, for the per-pixel passes.
    void encode_rgb(const float* r, const float* g, const float* b, float* out, int n) const {
        const float* planes[3] = {r, g, b};
        if (linear_) {
            for (int c = 0; c < 3; ++c) {
                for (int x = 0; x < n; ++x) {
                    out[3 * x + c] = std::clamp(planes[c][x], 0.0f, 1.0f);
                }
            }
            return;
        }
        const float lo = table_.lo();
        for (int x = 0; x < n; ++x) {
            for (int c = 0; c < 3; ++c) {
                const float v = planes[c][x];
                out[3 * x + c] =
                    v >= lo ? table_.in_range(std::min(v, 1.0f)) : (v > 0.0f ? tail(v) : 0.0f);
            }
        }
    }

private:
    float tail(float v) const;
    DisplayParams display_;
    bool linear_ = false;
    OctaveTable table_;
};

/// Rec.709 luminance.
inline float luma(const float* rgb) {
    return 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2];
}

/// Fits a display colour into [0, 1]^3 keeping its luminance y: desaturates towards (y, y, y)
/// just enough that the largest channel is 1 (white if y >= 1). Negative channels cannot occur
/// (inputs are sanitised and scale factors are >= 0). Returns true if the colour was changed.
inline bool fit_gamut(float* rgb, float y) {
    float mx = std::max({rgb[0], rgb[1], rgb[2]});
    if (mx <= 1.0f) {
        return false;
    }
    if (y >= 1.0f) {
        rgb[0] = rgb[1] = rgb[2] = 1.0f;
        return true;
    }
    // c' = y + t (c - y) with t chosen so that max c' = 1.
    float t = (1.0f - y) / (mx - y);
    for (int c = 0; c < 3; ++c) {
        rgb[c] = std::clamp(y + t * (rgb[c] - y), 0.0f, 1.0f);
    }
    return true;
}

/// Natural-log histogram of positive values (bins of equal width over [lo, hi]).
LogHistogram log_histogram(const std::vector<float>& values, int bins);

/// Up to `max_samples` luminances of `image` on a regular subsampling grid (Y > 0 only).
std::vector<float> subsample_luminance(const Image& image, size_t max_samples);

}  // namespace hdr::tonemap::detail
