// SPDX-License-Identifier: MIT
#include "hdr/render/sampled_spectrum.h"

#include <gtest/gtest.h>

namespace hdr::render {
namespace {

TEST(SampledSpectrum, CieFitPeaks) {
    // CIE 015:2004 Table T.4: ȳ(555) = 1.000, x̄(600) = 1.0622, z̄(445) = 1.7826.
    EXPECT_NEAR(cie_xyz(555.0f)[1], 1.0, 1e-3);
    EXPECT_NEAR(cie_xyz(600.0f)[0], 1.0622, 1e-3);
    EXPECT_NEAR(cie_xyz(445.0f)[2], 1.7826, 1e-3);
}

TEST(SampledSpectrum, RgbLiftRoundTripsExactly) {
    // ∫ basis_j(λ) rgb_matching_i(λ) dλ = δ_ij, integrated finely.
    double m[3][3] = {};
    constexpr int kN = 40000;
    for (int k = 0; k < kN; ++k) {
        float l = kLambdaMin + (kLambdaMax - kLambdaMin) * (k + 0.5f) / kN;
        auto b = rgb_basis(l);
        auto w = rgb_matching(l);
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                m[i][j] += w[i] * b[j] * (kLambdaMax - kLambdaMin) / kN;
            }
        }
    }
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(m[i][j], i == j ? 1.0 : 0.0, 2e-4) << i << "," << j;
        }
    }
}

TEST(SampledSpectrum, HeroWavelengthsAreRotated) {
    SampledSpectrum l = sample_wavelengths(0.9f);
    EXPECT_FLOAT_EQ(l[0], 380.0f + 360.0f);
    EXPECT_FLOAT_EQ(l[1], 380.0f + 60.0f);
    for (int i = 0; i < kPathWavelengths; ++i) {
        EXPECT_GE(l[i], kLambdaMin);
        EXPECT_LT(l[i], kLambdaMax);
    }
}

TEST(SampledSpectrum, WhiteAveragesToWhite) {
    // The Monte Carlo RGB estimate of the lifted (1, 1, 1) averages to (1, 1, 1).
    double acc[3] = {};
    constexpr int kN = 20000;
    for (int k = 0; k < kN; ++k) {
        SampledSpectrum l = sample_wavelengths((k + 0.5f) / kN);
        auto rgb = spectrum_to_rgb(rgb_to_spectrum({1.0f, 1.0f, 1.0f}, l), l);
        for (int c = 0; c < 3; ++c) {
            acc[c] += rgb[c] / kN;
        }
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(acc[c], 1.0, 1e-3);
    }
}

}  // namespace
}  // namespace hdr::render
