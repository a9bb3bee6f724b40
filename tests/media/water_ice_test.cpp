// SPDX-License-Identifier: MIT
// Natural water and ice: absorption spectra of the hosts, chlorophyll bands of algae,
// scattering from the inclusions, bad inputs, and the JSON form.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "hdr/media/ice.h"
#include "hdr/media/materials.h"
#include "hdr/media/natural_water.h"

namespace hdr::media {
namespace {

MediumOptions serial() {
    MediumOptions o;
    o.threads = 1;
    return o;
}

size_t index_of(const OpticalProperties& m, double wl) {
    for (size_t i = 0; i < m.wavelengths_nm.size(); ++i) {
        if (std::abs(m.wavelengths_nm[i] - wl) < 1e-6) {
            return i;
        }
    }
    ADD_FAILURE() << "no wavelength " << wl;
    return 0;
}

TEST(Water, PureWaterAbsorbsFarMoreAt700ThanAt450) {
    WaterParams p;  // 35 ppt, 20 C, no particles
    auto m = compute_water(p, serial());
    ASSERT_TRUE(m.ok()) << m.error();
    const double a450 = m->sigma_a_per_mm[index_of(*m, 450.0)];
    const double a700 = m->sigma_a_per_mm[index_of(*m, 700.0)];
    // Pope & Fry 1997: a(450) = 0.0092 /m, a(700) = 0.624 /m.
    EXPECT_NEAR(a700 * 1e3, 0.624, 0.01);
    EXPECT_GT(a700, 20.0 * a450);
    EXPECT_EQ(m->sigma_s_per_mm[0], 0.0);
    EXPECT_GT(m->rgb_sigma_a[0], 3.0 * m->rgb_sigma_a[2]);  // clear water is blue
    // Bulk index: Quan & Fry seawater at 35 ppt is ~0.0064 above fresh water.
    WaterParams fresh;
    fresh.salinity_ppt = 0.0;
    auto f = compute_water(fresh, serial());
    EXPECT_NEAR(m->bulk_index[7].real() - f->bulk_index[7].real(), 0.0064, 0.0005);
}

TEST(Water, AlgaeAbsorptionShowsChlorophyllBands) {
    WaterParams p;
    p.algae_volume_fraction = 2e-6;
    MediumOptions o = serial();
    o.first_nm = 400.0;
    o.last_nm = 725.0;
    o.step_nm = 5.0;
    auto m = compute_water(p, o);
    ASSERT_TRUE(m.ok()) << m.error();
    const auto a = m->species_sigma_a("algae");
    auto at = [&](double wl) { return a[index_of(*m, wl)]; };
    // Soret band near 440 nm and red band near 675 nm: local maxima standing above the
    // green-orange trough.
    size_t blue_peak = index_of(*m, 400.0);
    size_t red_peak = index_of(*m, 640.0);
    for (size_t i = 0; i < a.size(); ++i) {
        const double wl = m->wavelengths_nm[i];
        if (wl <= 500.0 && a[i] > a[blue_peak]) {
            blue_peak = i;
        }
        if (wl >= 640.0 && a[i] > a[red_peak]) {
            red_peak = i;
        }
    }
    EXPECT_NEAR(m->wavelengths_nm[blue_peak], 440.0, 10.0);
    EXPECT_NEAR(m->wavelengths_nm[red_peak], 675.0, 10.0);
    EXPECT_GT(at(440.0), 3.0 * at(575.0));
    EXPECT_GT(at(675.0), 2.0 * at(600.0));
    EXPECT_GT(at(675.0), 2.0 * at(720.0));
    // Algae also scatter, forward-peaked (cells of several um).
    EXPECT_GT(m->sigma_s_per_mm[0], 0.0);
    EXPECT_GT(m->g[0], 0.8);
}

TEST(Water, MineralsScatterAndAddNoAbsorptionByDefault) {
    WaterParams clear;
    WaterParams turbid;
    turbid.mineral_volume_fraction = 1e-5;
    auto c = compute_water(clear, serial());
    auto t = compute_water(turbid, serial());
    ASSERT_TRUE(c.ok() && t.ok());
    for (size_t i = 0; i < c->wavelengths_nm.size(); ++i) {
        EXPECT_GT(t->sigma_s_per_mm[i], 0.001);
        // Non-absorbing minerals in a weakly absorbing host: sigma_a stays at the host's
        // (slightly below: the particles displace absorbing water).
        EXPECT_NEAR(t->sigma_a_per_mm[i], c->sigma_a_per_mm[i], 1e-5 + 1e-5 * c->sigma_a_per_mm[i]);
    }
    // Scattering grows linearly with the volume fraction.
    turbid.mineral_volume_fraction = 2e-5;
    auto t2 = compute_water(turbid, serial());
    EXPECT_NEAR(t2->sigma_s_per_mm[5] / t->sigma_s_per_mm[5], 2.0, 1e-9);
}

TEST(Water, BadInputs) {
    struct Case {
        WaterParams p;
        const char* needle;
    };

    WaterParams base;
    Case cases[] = {{base, "salinity 41"},
                    {base, "temperature -5"},
                    {base, "mineral volume fraction 1"},
                    {base, "algae volume fraction -0.1"},
                    {base, "must be < 1"},
                    {base, "0 < r_min < r_max"}};
    cases[0].p.salinity_ppt = 41.0;
    cases[1].p.temperature_c = -5.0;
    cases[2].p.mineral_volume_fraction = 1.0;
    cases[3].p.algae_volume_fraction = -0.1;
    cases[4].p.mineral_volume_fraction = 0.6;
    cases[4].p.algae_volume_fraction = 0.5;
    cases[5].p.algae_sizes.r_min_um = 10.0;
    cases[5].p.algae_sizes.r_max_um = 1.0;
    for (const Case& c : cases) {
        auto r = compute_water(c.p, serial());
        ASSERT_FALSE(r.ok()) << c.needle;
        EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
        EXPECT_NE(r.error().message.find(c.needle), std::string::npos) << r.error().message;
    }
}

TEST(Ice, PureIceAbsorbsFarMoreAt700ThanAt450) {
    IceParams p;
    p.salinity_ppt = 0.0;
    p.density_g_cm3 = pure_ice_density(p.temperature_c);  // no bubbles, no brine: pure ice
    auto m = compute_ice(p, serial());
    ASSERT_TRUE(m.ok()) << m.error();
    EXPECT_TRUE(m->species[0].empty());
    const double a450 = m->sigma_a_per_mm[index_of(*m, 450.0)];
    const double a700 = m->sigma_a_per_mm[index_of(*m, 700.0)];
    // Warren & Brandt 2008: 4 pi n'/lambda = 0.00258 /m at 450 nm, 0.521 /m at 700 nm.
    EXPECT_NEAR(a700 * 1e3, 0.5206, 0.002);
    EXPECT_GT(a700, 100.0 * a450);
}

TEST(Ice, BubblesAndBrineScatterWhite) {
    IceParams p;  // -5 C, 4 ppt, 0.9 g/cm^3
    auto m = compute_ice(p, serial());
    ASSERT_TRUE(m.ok()) << m.error();
    ASSERT_EQ(m->species[0].size(), 2u);
    EXPECT_EQ(m->species[0][0].name, "bubbles");
    EXPECT_EQ(m->species[0][1].name, "brine");
    auto comp = *ice_composition(p);
    EXPECT_NEAR(m->species[0][0].volume_fraction, comp.air_volume_fraction, 1e-9);
    EXPECT_NEAR(m->species[0][1].volume_fraction, comp.brine_volume_fraction, 1e-9);
    // Inclusions much larger than the wavelength: extinction efficiency ~2 makes the
    // scattering nearly grey; sigma_s ~ (3/2) v Q <r^2>/<r^3>.
    EXPECT_NEAR(m->rgb_sigma_s[0] / m->rgb_sigma_s[2], 1.0, 0.02);
    // The B projection of the red-rising ice absorption is floored at 0, never negative.
    for (double c : m->rgb_sigma_a) {
        EXPECT_GE(c, 0.0);
    }
    EXPECT_TRUE(m->rgb_floored);
    EXPECT_GT(m->g[0], 0.8);
    // Absorption still rises into the red (the ice host).
    EXPECT_GT(m->sigma_a_per_mm[index_of(*m, 700.0)],
              20.0 * m->sigma_a_per_mm[index_of(*m, 450.0)]);
    // Warmer ice has more brine and scatters more.
    IceParams warm = p;
    warm.temperature_c = -2.0;
    auto w = compute_ice(warm, serial());
    ASSERT_TRUE(w.ok());
    EXPECT_GT(w->species[0][1].sigma_s, m->species[0][1].sigma_s);
}

TEST(Ice, BadInputs) {
    IceParams p;
    p.temperature_c = -40.0;
    auto r = compute_ice(p, serial());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(r.error().message.find("[-30, -0.5] C"), std::string::npos) << r.error().message;
    p = IceParams{};
    p.density_g_cm3 = 0.95;
    r = compute_ice(p, serial());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("at most"), std::string::npos) << r.error().message;
}

TEST(Json, HasExactlyTheDocumentedKeys) {
    WaterParams p;
    p.mineral_volume_fraction = 1e-6;
    auto m = compute_water(p, serial());
    ASSERT_TRUE(m.ok());
    const std::string j = to_json(*m);
    for (const char* key : {"\"medium\": \"water\"",
                            "\"wavelengths_nm\": [375, 400,",
                            "\"sigma_s_per_mm\": [",
                            "\"sigma_a_per_mm\": [",
                            "\"sigma_t_per_mm\": [",
                            "\"g\": [",
                            "\"rgb\": {\"sigma_s_per_mm\": [",
                            "], \"sigma_a_per_mm\": [",
                            "], \"g\": ["}) {
        EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
    }
    EXPECT_EQ(j.find("null"), std::string::npos);
    EXPECT_EQ(j.front(), '{');
    // Balanced brackets.
    int depth = 0;
    for (char ch : j) {
        depth += (ch == '[' || ch == '{') - (ch == ']' || ch == '}');
        EXPECT_GE(depth, 0);
    }
    EXPECT_EQ(depth, 0);
}

}  // namespace
}  // namespace hdr::media

namespace hdr::media {
namespace {

void expect_converged(const OpticalProperties& a, const OpticalProperties& b, const char* what) {
    ASSERT_EQ(b.wavelengths_nm.size(), 2 * a.wavelengths_nm.size() - 1) << what;
    for (size_t i = 0; i < a.wavelengths_nm.size(); ++i) {
        EXPECT_NEAR(b.sigma_s_per_mm[2 * i] / a.sigma_s_per_mm[i], 1.0, 0.005)
            << what << " " << a.wavelengths_nm[i];
    }
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(b.rgb_sigma_s[k] / a.rgb_sigma_s[k], 1.0, 0.005) << what << " " << k;
    }
}

TEST(Convergence, WaterAndIceUnderStepHalving) {
    MediumOptions base;
    base.threads = 1;
    MediumOptions fine = base;
    fine.size_step_scale = 0.5;
    fine.step_nm = 12.5;
    WaterParams w;
    w.mineral_volume_fraction = 1e-6;
    w.algae_volume_fraction = 1e-6;
    auto wa = compute_water(w, base);
    auto wb = compute_water(w, fine);
    ASSERT_TRUE(wa.ok() && wb.ok());
    expect_converged(*wa, *wb, "water");
    IceParams i;
    auto ia = compute_ice(i, base);
    auto ib = compute_ice(i, fine);
    ASSERT_TRUE(ia.ok() && ib.ok());
    expect_converged(*ia, *ib, "ice");
}

}  // namespace
}  // namespace hdr::media
