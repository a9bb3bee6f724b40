// SPDX-License-Identifier: MIT
// The CIE 1931 tables and the spectrum-to-RGB reduction (hdr/core/cie.h).

#include "hdr/core/cie.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace hdr {
namespace {

TEST(Cie, CieTable) {
    auto t = cie1931_table();
    ASSERT_EQ(t.size(), 95u);
    EXPECT_EQ(t.front().wavelength_nm, 360.0);
    EXPECT_EQ(t.back().wavelength_nm, 830.0);
    // y-bar peaks at 555 nm with value 1 (by definition of the photopic curve).
    EXPECT_DOUBLE_EQ(cie1931_at(555.0).y_bar, 1.0);
    // Integral of y-bar: 106.857 nm for the CIE 1931 observer (5 nm sum * 5 nm).
    double sum_y = 0.0;
    for (const auto& s : t) {
        sum_y += s.y_bar;
    }
    EXPECT_NEAR(sum_y * 5.0, 106.857, 0.05);
    EXPECT_EQ(cie1931_at(300.0).x_bar, 0.0);
    EXPECT_NEAR(cie1931_at(552.5).y_bar, 0.5 * (0.99495 + 1.0), 1e-12);
}

TEST(Cie, D65WhiteMapsToEqualRgb) {
    // CIE D65 white point XYZ (0.95047, 1, 1.08883) is RGB (1, 1, 1) in Rec.709.
    auto rgb = xyz_to_linear_rec709({0.95047, 1.0, 1.08883});
    for (double c : rgb) {
        EXPECT_NEAR(c, 1.0, 2e-3);
    }
}

TEST(Cie, RgbAverageKeepsConstantsAndOrdersSlopes) {
    std::vector<double> wl, flat, blue, red;
    for (double l = 375; l <= 775; l += 25) {
        wl.push_back(l);
        flat.push_back(2.5);
        blue.push_back(std::pow(550.0 / l, 4.0));  // Rayleigh-like
        red.push_back(l / 550.0);
    }
    auto f = spectrum_to_rgb_average(wl, flat);
    for (double c : f) {
        EXPECT_NEAR(c, 2.5, 1e-12);
    }
    auto b = spectrum_to_rgb_average(wl, blue);
    EXPECT_GT(b[2], b[1]);
    EXPECT_GT(b[1], b[0]);
    auto r = spectrum_to_rgb_average(wl, red);
    EXPECT_GT(r[0], r[1]);
    EXPECT_GT(r[1], r[2]);
    // Linear in the spectrum.
    std::vector<double> sum(wl.size());
    for (size_t i = 0; i < wl.size(); ++i) {
        sum[i] = blue[i] + 2.0 * red[i];
    }
    auto s = spectrum_to_rgb_average(wl, sum);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(s[k], b[k] + 2.0 * r[k], 1e-12);
    }
}

TEST(Cie, RgbWeightsArePositiveOn450To650) {
    // compute_medium relies on this: a grid covering 450-650 nm has positive weight sums.
    auto r =
        spectrum_to_rgb_average(std::vector<double>{450.0, 650.0}, std::vector<double>{1.0, 1.0});
    for (double c : r) {
        EXPECT_NEAR(c, 1.0, 1e-12);
    }
}

TEST(Cie, NegativeLobesCanMakeAChannelNegative) {
    // The exact Rec.709 projection: a spectrum rising steeply into the red (like ice
    // absorption) gets a slightly negative B from b-bar's negative lobe near 520-650 nm.
    // hdr::media floors such coefficients at 0 (OpticalProperties::rgb_floored).
    std::vector<double> wl, v;
    for (double l = 375; l <= 775; l += 25) {
        wl.push_back(l);
        v.push_back(std::exp((l - 775.0) / 40.0));
    }
    auto rgb = spectrum_to_rgb_average(wl, v);
    EXPECT_GT(rgb[0], 0.0);
    EXPECT_LT(rgb[2], 0.0);
}

}  // namespace
}  // namespace hdr
