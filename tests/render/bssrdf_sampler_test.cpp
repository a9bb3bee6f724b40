// SPDX-License-Identifier: MIT
// The BSSRDF mode's per-pixel sequence (libhdr/src/render/sampler_impl.h): its steps, the
// even cover of each dimension and of the probe's (radius, azimuth) pair by a pixel's entry
// points (which independent uniform numbers fail), and the offsets of two seeds independent.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/rng.h"

#include "render/sampler_impl.h"

namespace {

using hdr::render::detail::BssrdfSequence;
using hdr::render::detail::kBssrdfStrata;
using hdr::render::detail::kronecker_steps;
using hdr::render::detail::splitmix64;

constexpr int kProbes = 8;     // RenderParams::bssrdf_probes' default
constexpr int kSamples = 128;  // a pixel's camera samples: 1024 entry points

std::vector<float> pixel_points(uint64_t pixel_seed, uint64_t first_sample = 0) {
    const BssrdfSequence seq(pixel_seed);
    std::vector<float> pts(static_cast<size_t>(kSamples) * kProbes * kBssrdfStrata);
    for (int s = 0; s < kSamples; ++s) {
        seq.fill(first_sample + s,
                 kProbes,
                 pts.data() + static_cast<size_t>(s) * kProbes * kBssrdfStrata);
    }
    return pts;
}

TEST(BssrdfSequence, StepsAreTheInversePowersOfTheGeneralisedGoldenRatio) {
    const auto& a = kronecker_steps();
    // α_1 = 1/φ with φ^(d+1) = φ + 1; then α_j = α_1^j (all below 1, so mod 1 is a no-op).
    const double phi = 1.0 / a[0];
    EXPECT_NEAR(std::pow(phi, kBssrdfStrata + 1), phi + 1.0, 1e-12);
    EXPECT_GT(phi, 1.0);
    EXPECT_LT(phi, 1.1);  // d = 10: φ ≈ 1.0631
    for (int j = 1; j < kBssrdfStrata; ++j) {
        EXPECT_NEAR(a[j], std::pow(a[0], j + 1), 1e-12) << j;
    }
}

// Counts per bin of one dimension over a pixel's 1024 entry points (32 bins): the largest
// Pearson χ² = Σ (count − 32)² / 32 over the dimensions (31 degrees of freedom).
double worst_1d_chi2(const std::vector<float>& pts) {
    constexpr int kBins = 32;
    const size_t n = pts.size() / kBssrdfStrata;
    double worst = 0;
    for (int d = 0; d < kBssrdfStrata; ++d) {
        std::vector<int> count(kBins, 0);
        for (size_t i = 0; i < n; ++i) {
            const float u = pts[i * kBssrdfStrata + d];
            EXPECT_GE(u, 0.0f);
            EXPECT_LT(u, 1.0f);
            ++count[std::min(kBins - 1, static_cast<int>(u * kBins))];
        }
        const double expected = static_cast<double>(n) / kBins;
        double chi2 = 0;
        for (int c : count) {
            chi2 += (c - expected) * (c - expected) / expected;
        }
        worst = std::max(worst, chi2);
    }
    return worst;
}

// Pearson's χ² of the counts of the pairs (u_i, u_j) in a 16 × 16 grid.
double chi2_2d(const std::vector<float>& pts, int i, int j) {
    constexpr int kCells = 16;
    const size_t n = pts.size() / kBssrdfStrata;
    std::vector<int> count(kCells * kCells, 0);
    for (size_t k = 0; k < n; ++k) {
        const int a = std::min(kCells - 1, static_cast<int>(pts[k * kBssrdfStrata + i] * kCells));
        const int b = std::min(kCells - 1, static_cast<int>(pts[k * kBssrdfStrata + j] * kCells));
        ++count[a * kCells + b];
    }
    const double expected = static_cast<double>(n) / (kCells * kCells);
    double chi2 = 0;
    for (int c : count) {
        chi2 += (c - expected) * (c - expected) / expected;
    }
    return chi2;
}

// The χ² (expected 4 per cell, 255 degrees of freedom), worst of the vertex's three 2D samples: the
// probe's place on the disk (annulus 2, azimuth 4), the light sample (6, 7) and the direction (8,
// 9).
double worst_2d_chi2(const std::vector<float>& pts) {
    double worst = 0;
    for (auto [i, j] : {std::pair{2, 4}, std::pair{6, 7}, std::pair{8, 9}}) {
        worst = std::max(worst, chi2_2d(pts, i, j));
    }
    return worst;
}

TEST(BssrdfSequence, APixelsEntryPointsCoverEachDimensionAndTheProbeDiskEvenly) {
    // Independent uniform numbers give χ² ≈ 31 ± 8 per dimension and 255 ± 23 for the grid.
    // The sequence, over pixels and a later start (a partial render's first_sample), is far
    // more even (measured: worst 6.3 and 59; the plain dimension order gave 746 for the disk,
    // see sampler.cpp):
    double worst1 = 0, worst2 = 0;
    for (uint64_t pixel = 0; pixel < 16; ++pixel) {
        for (uint64_t first : {uint64_t{0}, uint64_t{1000}}) {
            const auto pts = pixel_points(splitmix64(pixel + 77), first);
            worst1 = std::max(worst1, worst_1d_chi2(pts));
            worst2 = std::max(worst2, worst_2d_chi2(pts));
        }
    }
    EXPECT_LT(worst1, 20.0);
    EXPECT_LT(worst2, 120.0);
    // The generator's numbers (what the sequence replaces) fail the same bounds.
    double r1 = 1e9, r2 = 1e9;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        hdr::Rng rng(seed, 0);
        std::vector<float> random(static_cast<size_t>(kSamples) * kProbes * kBssrdfStrata);
        for (float& u : random) {
            u = rng.uniform_float();
        }
        r1 = std::min(r1, worst_1d_chi2(random));
        r2 = std::min(r2, chi2_2d(random, 2, 4));
    }
    EXPECT_GT(r1, 20.0);
    EXPECT_GT(r2, 120.0);
}

TEST(BssrdfSequence, OffsetsAreUniformAndIndependentBetweenSeeds) {
    // The offsets of pixel p under seeds 1 and 2 (renderer.cpp's pixel_seed hash): each
    // uniform (mean 1/2, variance 1/12) and uncorrelated with the other seed's and with the
    // other dimensions (4096 pixels: standard error of a correlation 1/64).
    constexpr int kPixels = 4096;
    std::vector<std::array<double, kBssrdfStrata>> o1, o2;
    for (uint64_t p = 0; p < kPixels; ++p) {
        o1.push_back(BssrdfSequence(splitmix64(1 ^ splitmix64(p))).offsets());
        o2.push_back(BssrdfSequence(splitmix64(2 ^ splitmix64(p))).offsets());
    }
    for (int d = 0; d < kBssrdfStrata; ++d) {
        double m = 0, v = 0, c12 = 0, cd = 0;
        for (int p = 0; p < kPixels; ++p) {
            const double a = o1[p][d] - 0.5, b = o2[p][d] - 0.5;
            const double e = o1[p][(d + 1) % kBssrdfStrata] - 0.5;
            m += a;
            v += a * a;
            c12 += a * b;
            cd += a * e;
        }
        m /= kPixels;
        v /= kPixels;
        EXPECT_NEAR(m, 0.0, 4.0 * std::sqrt(1.0 / 12 / kPixels)) << d;
        EXPECT_NEAR(v, 1.0 / 12, 0.01) << d;
        EXPECT_NEAR(c12 / kPixels * 12, 0.0, 4.0 / 64) << d;
        EXPECT_NEAR(cd / kPixels * 12, 0.0, 4.0 / 64) << d;
    }
}

TEST(BssrdfSequence, IsAddressedByTheSampleIndexAlone) {
    // Sample 37's numbers are the same whether the pixel's samples start at 0 or at 37 (a
    // partial render), and consecutive entry points of one sample are consecutive points.
    const BssrdfSequence seq(12345);
    std::vector<float> a(kProbes * kBssrdfStrata), b(kProbes * kBssrdfStrata);
    seq.fill(37, kProbes, a.data());
    const auto pts = pixel_points(12345, 0);
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i], pts[37 * kProbes * kBssrdfStrata + i]);
    }
    seq.fill(37 * kProbes + 3, 1, b.data());  // one probe per sample: point 299
    for (int d = 0; d < kBssrdfStrata; ++d) {
        EXPECT_EQ(b[d], a[3 * kBssrdfStrata + d]);
    }
}

}  // namespace
