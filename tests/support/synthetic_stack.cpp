// SPDX-License-Identifier: MIT
#include "support/synthetic_stack.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hdr/core/error.h"
#include "hdr/core/rng.h"

namespace hdr::test {
namespace {

// One standard normal deviate (Box-Muller); Rng is used rather than <random> so that the
// stacks are bit-identical on every platform.
double normal(Rng& rng) {
    double u1 = rng.uniform_double();
    double u2 = rng.uniform_double();
    u1 = std::max(u1, 1e-300);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double sanitize(float v) {
    return std::isfinite(v) && v > 0.0f ? static_cast<double>(v) : 0.0;
}

}  // namespace

double ChannelResponseModel::apply(double x) const {
    x = std::clamp(x, 0.0, 1.0);
    const double u = std::pow(x, 1.0 / gamma);
    if (contrast == 1.0) {
        return u;
    }
    const double a = std::pow(u, contrast);
    const double b = std::pow(1.0 - u, contrast);
    return a / (a + b);
}

double ChannelResponseModel::invert(double y) const {
    y = std::clamp(y, 0.0, 1.0);
    double u = y;
    if (contrast != 1.0 && y > 0.0 && y < 1.0) {
        // s(u) = u^a / (u^a + (1-u)^a)  =>  u / (1-u) = (y / (1-y))^(1/a).
        const double r = std::pow(y / (1.0 - y), 1.0 / contrast);
        u = r / (1.0 + r);
    }
    return std::pow(u, gamma);
}

response::ResponseCurve true_response(const SyntheticStackParams& params) {
    const int levels = 1 << params.bits;
    const double zmax = levels - 1;
    response::ResponseCurve curve;
    curve.levels = levels;
    for (size_t c = 0; c < 3; ++c) {
        auto& g = curve.g[c];
        g.resize(static_cast<size_t>(levels));
        for (int z = 0; z < levels; ++z) {
            const double zz = z == 0 ? 0.25 : static_cast<double>(z);
            g[static_cast<size_t>(z)] = std::log(params.response[c].invert(zz / zmax));
        }
    }
    return curve;
}

SyntheticStack make_synthetic_stack(const Image& radiance, const SyntheticStackParams& params) {
    HDR_CHECK(radiance.channels() == 3 && !radiance.empty()) << radiance.to_string();
    HDR_CHECK(params.frames >= 1 && params.stops > 0.0 && params.base_time > 0.0);
    HDR_CHECK(std::is_sorted(params.stop_offsets.begin(), params.stop_offsets.end()));
    HDR_CHECK(params.bits == 8 || params.bits == 16) << "bits " << params.bits;
    HDR_CHECK(params.mid_exposure > 0.0 && params.full_well >= 0.0 && params.read_noise >= 0.0);
    for (const auto& r : params.response) {
        HDR_CHECK(r.gamma > 0.0 && r.contrast >= 1.0);
    }

    SyntheticStack stack;
    stack.truth = true_response(params);

    // Scale so that the median luminance lands on mid_exposure in the middle frame.
    std::vector<double> lum;
    lum.reserve(radiance.pixel_count());
    for (int y = 0; y < radiance.height(); ++y) {
        for (int x = 0; x < radiance.width(); ++x) {
            const float* p = radiance.pixel(x, y);
            lum.push_back(0.2126 * sanitize(p[0]) + 0.7152 * sanitize(p[1]) +
                          0.0722 * sanitize(p[2]));
        }
    }
    auto mid = lum.begin() + static_cast<std::ptrdiff_t>(lum.size() / 2);
    std::nth_element(lum.begin(), mid, lum.end());
    const double median = *mid > 0.0 ? *mid : 1.0;
    stack.scale = params.mid_exposure / (median * params.base_time);

    const int levels = 1 << params.bits;
    const double zmax = levels - 1;
    const double centre = 0.5 * (params.frames - 1);
    const int frames =
        params.stop_offsets.empty() ? params.frames : static_cast<int>(params.stop_offsets.size());
    for (int j = 0; j < frames; ++j) {
        const double offset = params.stop_offsets.empty()
                                  ? params.stops * (j - centre)
                                  : params.stop_offsets[static_cast<size_t>(j)];
        const double dt = params.base_time * std::exp2(offset);
        stack.exposure_values.push_back(dt);
        Rng rng(params.seed, static_cast<uint64_t>(j));
        CodeImage frame;
        frame.width = radiance.width();
        frame.height = radiance.height();
        frame.channels = 3;
        frame.bits = params.bits;
        frame.data.resize(frame.pixel_count() * 3);
        size_t k = 0;
        for (int y = 0; y < radiance.height(); ++y) {
            const float* row = radiance.row(y);
            for (int x = 0; x < radiance.width() * 3; ++x, ++k) {
                const double X = stack.scale * sanitize(row[x]) * dt;
                double e = X * params.full_well;
                double var = params.read_noise * params.read_noise;
                if (params.full_well > 0.0) {
                    var += e;
                }
                double xn = X;
                if (params.full_well > 0.0) {
                    e += std::sqrt(var) * normal(rng);
                    xn = e / params.full_well;
                } else if (params.read_noise > 0.0) {
                    // No photon noise: read noise relative to an implied 4000 e- well.
                    xn = X + params.read_noise / 4000.0 * normal(rng);
                }
                xn = std::clamp(xn, 0.0, 1.0);
                const double z =
                    std::round(params.response[static_cast<size_t>(x % 3)].apply(xn) * zmax);
                frame.data[k] = static_cast<uint16_t>(std::clamp(z, 0.0, zmax));
            }
        }
        stack.frames.push_back(std::move(frame));
    }
    return stack;
}

Image make_procedural_radiance(int width, int height, double decades, uint64_t seed) {
    HDR_CHECK(width > 0 && height > 0 && decades > 0.0);
    Rng rng(seed, 0);

    struct Blob {
        double cx, cy, radius, log_gain;
        std::array<double, 3> tint;
    };

    std::vector<Blob> blobs;
    for (int i = 0; i < 12; ++i) {
        Blob b;
        b.cx = rng.uniform_double() * width;
        b.cy = rng.uniform_double() * height;
        b.radius = (0.03 + 0.12 * rng.uniform_double()) * std::min(width, height);
        b.log_gain = (rng.uniform_double() * 2.0 - 0.8) * 0.5 * decades * std::log(10.0);
        for (auto& t : b.tint) {
            t = 0.6 + 0.8 * rng.uniform_double();
        }
        blobs.push_back(b);
    }

    struct Patch {
        int x0, y0, x1, y1;
        std::array<double, 3> value;
    };

    std::vector<Patch> patches;
    for (int i = 0; i < 8; ++i) {
        Patch p;
        p.x0 = static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(width)));
        p.y0 = static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(height)));
        p.x1 = std::min(
            width,
            p.x0 + 1 + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(width / 6 + 1))));
        p.y1 = std::min(
            height,
            p.y0 + 1 + static_cast<int>(rng.uniform_u32(static_cast<uint32_t>(height / 6 + 1))));
        const double l = std::pow(10.0, (rng.uniform_double() - 0.5) * decades);
        for (auto& v : p.value) {
            v = l * (0.5 + rng.uniform_double());
        }
        patches.push_back(p);
    }

    Image im(width, height, 3);
    const double ln10 = std::log(10.0);
    for (int y = 0; y < height; ++y) {
        const double v = height > 1 ? static_cast<double>(y) / (height - 1) : 0.5;
        // Vertical tint: reds at the top, blues at the bottom (colour varies independently).
        const std::array<double, 3> tint = {1.3 - 0.6 * v, 1.0, 0.7 + 0.6 * v};
        for (int x = 0; x < width; ++x) {
            const double u = width > 1 ? static_cast<double>(x) / (width - 1) : 0.5;
            const double ramp = (u - 0.5) * decades * ln10;
            // Gentle texture so that neighbouring pixels differ (like real scenes).
            const double texture = 0.15 * std::sin(0.21 * x) * std::sin(0.17 * y);
            std::array<double, 3> ln = {ramp + texture, ramp + texture, ramp + texture};
            for (const Blob& b : blobs) {
                const double dx = (x - b.cx) / b.radius;
                const double dy = (y - b.cy) / b.radius;
                const double w = std::exp(-0.5 * (dx * dx + dy * dy));
                for (size_t c = 0; c < 3; ++c) {
                    ln[c] += w * (b.log_gain + std::log(b.tint[c]));
                }
            }
            for (size_t c = 0; c < 3; ++c) {
                im.at(x, y, static_cast<int>(c)) = static_cast<float>(std::exp(ln[c]) * tint[c]);
            }
            for (const Patch& p : patches) {
                if (x >= p.x0 && x < p.x1 && y >= p.y0 && y < p.y1) {
                    for (size_t c = 0; c < 3; ++c) {
                        im.at(x, y, static_cast<int>(c)) = static_cast<float>(p.value[c]);
                    }
                }
            }
        }
    }
    return im;
}

std::vector<uint8_t> exposed_samples(const Image& radiance, const SyntheticStack& stack) {
    const auto [t_min, t_max] =
        std::minmax_element(stack.exposure_values.begin(), stack.exposure_values.end());
    std::vector<uint8_t> mask(radiance.data().size());
    for (size_t i = 0; i < mask.size(); ++i) {
        const double x = stack.scale * radiance.data()[i];
        mask[i] = x > 0 && x * *t_max >= 0.01 && x * *t_min < 1.0;
    }
    return mask;
}

}  // namespace hdr::test
