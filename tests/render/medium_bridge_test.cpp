// SPDX-License-Identifier: MIT
// Medium::from_properties and OpticalProperties::real_index_near: a composed medium (hdr/media)
// becomes the renderer's medium with the same coefficients, Mie tables or HG by request.

#include <cmath>

#include <gtest/gtest.h>

#include "hdr/media/milk.h"
#include "hdr/render/medium.h"

namespace hdr::render {
namespace {

TEST(MediumFromProperties, CarriesCoefficientsAndThePhaseFunction) {
    for (bool tables : {false, true}) {
        media::MediumOptions mo;
        mo.phase_tables = tables;
        auto props = media::compute_milk(media::MilkParams{}, mo);
        ASSERT_TRUE(props.ok()) << props.error();
        auto m = Medium::from_properties(*props);
        ASSERT_TRUE(m.ok()) << m.error();
        ASSERT_EQ(m->size(), props->wavelengths_nm.size());
        EXPECT_EQ(m->tabulated(), tables);
        for (size_t i = 0; i < m->size(); ++i) {
            EXPECT_FLOAT_EQ(m->lambda_nm()[i], static_cast<float>(props->wavelengths_nm[i]));
            EXPECT_FLOAT_EQ(m->sigma_s()[i], static_cast<float>(props->sigma_s_per_mm[i]));
            EXPECT_FLOAT_EQ(m->sigma_a()[i], static_cast<float>(props->sigma_a_per_mm[i]));
            // The tables' mean cosine is the Mie asymmetry parameter the media model reports.
            EXPECT_NEAR(m->g()[i], props->g[i], tables ? 2e-3 : 1e-6) << "lambda " << i;
        }
        if (tables) {
            EXPECT_NE(m->phase_set(), nullptr);  // one shared μ grid: O(1) lookups
        }
    }
}

TEST(MediumFromProperties, InvalidPropertiesNameTheMedium) {
    media::OpticalProperties p;
    p.medium = "milk";
    p.wavelengths_nm = {500, 600};
    p.sigma_s_per_mm = {1.0, -1.0};
    p.sigma_a_per_mm = {0.0, 0.0};
    p.g = {0.5, 0.5};
    auto m = Medium::from_properties(p);
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().message.rfind("milk", 0), 0u) << m.error();
}

TEST(OpticalProperties, RealIndexNearPicksTheNearestGridWavelength) {
    media::OpticalProperties p;
    EXPECT_EQ(p.real_index_near(550), 1.0);
    p.wavelengths_nm = {450, 500, 560, 650};
    p.bulk_index = {{1.34, 0}, {1.338, 0}, {1.336, 1e-9}, {1.333, 0}};
    EXPECT_EQ(p.real_index_near(550), 1.336);
    EXPECT_EQ(p.real_index_near(300), 1.34);
    EXPECT_EQ(p.real_index_near(1000), 1.333);
}

}  // namespace
}  // namespace hdr::render
