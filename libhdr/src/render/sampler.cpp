// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "sampler_impl.h"

namespace hdr::render::detail {

const std::array<double, kBssrdfStrata>& kronecker_steps() {
    static const std::array<double, kBssrdfStrata> steps = [] {
        constexpr int d = kBssrdfStrata;
        double phi = 1.5;
        for (int it = 0; it < 200; ++it) {  // Newton on x^(d+1) − x − 1
            phi -= (std::pow(phi, d + 1) - phi - 1.0) / ((d + 1) * std::pow(phi, d) - 1.0);
        }
        std::array<double, d> a{};
        double x = 1.0;
        for (int j = 0; j < d; ++j) {
            x /= phi;
            a[j] = x - std::floor(x);
        }
        return a;
    }();
    return steps;
}

BssrdfSequence::BssrdfSequence(uint64_t pixel_seed) {
    for (int d = 0; d < kBssrdfStrata; ++d) {
        offset_[d] =
            static_cast<double>(splitmix64(pixel_seed + 1 + static_cast<uint64_t>(d)) >> 11) *
            0x1p-53;
    }
}

// Which of the sequence's dimensions each of the vertex's numbers takes (draw order of
// path_tracer.cpp's bssrdf_probe: axis, neighbour table, annulus, radius in the annulus,
// azimuth, hit, light sample ×2, direction ×2). The pairs that form one 2D sample (annulus
// and azimuth: the probe's place on the disk; the light sample; the direction) take the
// pairs of R_10's steps whose 2D projections are the most even (Pearson χ² of the counts
// per cell, 128–8192 points, 0.35–0.39 of an independent sample's; the pairs 2–4, 6–7, 8–9
// of the plain order give 3.4, 0.38 and 2.3 of it, the first worse than random numbers).
constexpr std::array<int, kBssrdfStrata> kDimension = {0, 2, 3, 4, 6, 9, 5, 7, 1, 8};

void BssrdfSequence::fill(uint64_t index, int probes, float* out) const {
    const auto& alpha = kronecker_steps();
    for (int j = 0; j < probes; ++j) {
        const double point = static_cast<double>(index * static_cast<uint64_t>(probes) + j);
        for (int d = 0; d < kBssrdfStrata; ++d) {
            const int e = kDimension[d];
            const double u = offset_[e] + alpha[e] * point;
            out[j * kBssrdfStrata + d] =
                std::min(static_cast<float>(u - std::floor(u)), 0.99999994f);
        }
    }
}

}  // namespace hdr::render::detail
