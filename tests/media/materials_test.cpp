// SPDX-License-Identifier: MIT
// Measured-data lookups and empirical formulas.

#include "hdr/media/materials.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/media/ice.h"

namespace hdr::media {
namespace {

constexpr double kPi = std::numbers::pi;

double absorption_per_m(Complex n, double wl_nm) {
    return 4.0 * kPi * n.imag() / (wl_nm * 1e-9);
}

TEST(Materials, WaterTableMatchesReferenceAbsorption) {
    // references/media-models.md: pure-water absorption 4 pi n'/lambda: 0.0114 /m (375 nm),
    // 0.0565 /m (550), 0.340 /m (650), 2.41 /m (775).
    const double wl[] = {375, 550, 650, 775};
    const double a_ref[] = {0.0114, 0.0565, 0.340, 2.41};
    for (int i = 0; i < 4; ++i) {
        auto n = water_index(wl[i]);
        ASSERT_TRUE(n.ok()) << n.error();
        EXPECT_NEAR(absorption_per_m(*n, wl[i]), a_ref[i], 0.005 * a_ref[i]) << wl[i];
    }
    auto n550 = water_index(550.0);
    EXPECT_DOUBLE_EQ(n550->real(), 1.333);
    // Linear interpolation between table rows.
    auto n562 = water_index(562.5);
    EXPECT_NEAR(n562->imag(), 0.5 * (2.473e-9 + 3.532e-9), 1e-15);
}

TEST(Materials, OutOfRangeWavelengthsAreErrors) {
    for (double wl : {374.0, 776.0, std::nan("")}) {
        auto n = water_index(wl);
        ASSERT_FALSE(n.ok());
        EXPECT_EQ(n.error().code, ErrorCode::kInvalidArgument);
        EXPECT_NE(n.error().message.find("water"), std::string::npos) << n.error().message;
    }
    EXPECT_FALSE(milk_fat_index(800.0).ok());
    EXPECT_FALSE(ice_index(349.0).ok());
    EXPECT_TRUE(ice_index(350.0).ok());
    EXPECT_FALSE(riboflavin_molar_absorption(370.0).ok());
    EXPECT_FALSE(phytoplankton_specific_absorption(780.0).ok());
}

TEST(Materials, QuanFryGivesTheSodiumLineIndexOfWater) {
    // Pure water at 20 C and 589.3 nm: n = 1.3330 (the handbook value); Quan & Fry reproduce
    // it to a few 1e-5. Seawater (35 ppt) is about 0.0064 higher.
    EXPECT_NEAR(seawater_real_index(589.3, 0.0, 20.0), 1.3330, 1e-4);
    const double ds =
        seawater_real_index(589.3, 35.0, 20.0) - seawater_real_index(589.3, 0.0, 20.0);
    EXPECT_NEAR(ds, 0.0064, 0.0004);
    // Normal dispersion: the index falls with wavelength.
    EXPECT_GT(seawater_real_index(400.0, 35.0, 10.0), seawater_real_index(700.0, 35.0, 10.0));
}

TEST(Materials, IceAbsorbsFarMoreInTheRed) {
    // Warren & Brandt 2008: n'(450 nm) = 9.239e-11, n'(700 nm) = 2.900e-8.
    auto b = ice_index(450.0);
    auto r = ice_index(700.0);
    ASSERT_TRUE(b.ok() && r.ok());
    EXPECT_DOUBLE_EQ(b->imag(), 9.239e-11);
    EXPECT_DOUBLE_EQ(r->imag(), 2.900e-8);
    EXPECT_NEAR(absorption_per_m(*r, 700.0), 0.5206, 0.001);
    EXPECT_GT(absorption_per_m(*r, 700.0), 100.0 * absorption_per_m(*b, 450.0));
    EXPECT_NEAR(r->real(), 1.3069, 1e-9);
}

TEST(Materials, PhytoplanktonSpectrumHasChlorophyllBands) {
    // Bricaud et al. 1998 Table 2: A_ph(440) = 0.037824, A_ph(674) = 0.018238 m^2/mg.
    EXPECT_NEAR(*phytoplankton_specific_absorption(440.0), 0.037824, 1e-9);
    EXPECT_NEAR(*phytoplankton_specific_absorption(674.0), 0.018238, 1e-9);
    // Local maxima: Soret band (~440 nm) and red band (~675 nm).
    auto a = [](double wl) { return *phytoplankton_specific_absorption(wl); };
    EXPECT_GT(a(440.0), a(410.0));
    EXPECT_GT(a(440.0), a(500.0));
    EXPECT_GT(a(674.0), a(640.0));
    EXPECT_GT(a(674.0), a(700.0));
    EXPECT_GT(a(674.0), 2.0 * a(600.0));  // the red band stands out of the orange trough
    // Held outside the table.
    EXPECT_DOUBLE_EQ(a(375.0), a(400.0));
    EXPECT_DOUBLE_EQ(a(775.0), a(700.0));
    // Cell material index: n' = a* c_i lambda / (4 pi).
    EXPECT_NEAR(*algae_imaginary_index(440.0, 3.0), 0.037824 * 3e6 * 440e-9 / (4 * kPi), 1e-12);
}

TEST(Materials, RiboflavinScaling) {
    // 3.3e6/0.25654 M^-1 m^-1 per absorbance unit; absorbance 0.083 at 450 nm.
    EXPECT_NEAR(*riboflavin_molar_absorption(450.0), 0.08300 * 3.3e6 / 0.25654, 1e-6);
}

TEST(Materials, BrineAndIceDensities) {
    EXPECT_NEAR(pure_ice_density(-5.0), 0.917 + 5 * 1.403e-4, 1e-12);
    // Brine salinity at -5 C is about 86 ppt (Assur's phase relations).
    EXPECT_NEAR(brine_salinity(-5.0), 85.6, 0.1);
    EXPECT_NEAR(brine_density(100.0), 1.08, 1e-12);
}

}  // namespace
}  // namespace hdr::media
