// SPDX-License-Identifier: MIT
// The milk model against measured milk (Narasimhan et al. 2006, Jensen et al. 2001; values
// from references/media-models.md), its physics (casein vs fat, homogenisation) and its
// numerical convergence.

#include "hdr/media/milk.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace hdr::media {
namespace {

using Rgb = std::array<double, 3>;

MediumOptions serial() {
    MediumOptions o;
    o.threads = 1;
    return o;
}

OpticalProperties milk(double fat,
                       double protein,
                       std::optional<double> mpa,
                       const MediumOptions& o = serial()) {
    MilkParams p;
    p.fat_weight_percent = fat;
    p.protein_weight_percent = protein;
    p.homogenization_mpa = mpa;
    auto m = compute_milk(p, o);
    EXPECT_TRUE(m.ok()) << m.error();
    return m.ok() ? *m : OpticalProperties{};
}

Rgb reduced_scattering(const OpticalProperties& m) {
    Rgb r;
    for (int k = 0; k < 3; ++k) {
        r[k] = m.rgb_sigma_s[k] * (1.0 - m.rgb_g[k]);
    }
    return r;
}

void expect_within_factor(const Rgb& model,
                          const Rgb& measured,
                          double factor,
                          const std::string& what) {
    for (int k = 0; k < 3; ++k) {
        const double ratio = model[k] / measured[k];
        EXPECT_LE(ratio, factor) << what << " channel " << k << ": model " << model[k]
                                 << " vs measured " << measured[k];
        EXPECT_GE(ratio, 1.0 / factor)
            << what << " channel " << k << ": model " << model[k] << " vs measured " << measured[k];
    }
}

// Contents: Narasimhan et al. and Jensen et al. measured US store milk and report no
// composition; we use the US product definitions (whole/"regular" milk 3.25 % fat, reduced
// fat 2 %, lowfat 1 %, skim 0.1 %; 21 CFR 131.110 and 101.62) and 3.3 % protein (8 g per
// 240 mL serving). Neither paper reports the homogenisation either. Narasimhan et al. also
// measured g, so for their milks the unknown pressure is calibrated on g: the pressure of
// kPressures whose model g is nearest (least squares over R, G, B) to the measured g; the
// test then checks sigma_s (1 - g) and sigma_a at that pressure. (No single pressure fits
// all three: lowfat needs <= ~2 MPa, regular >= ~10 MPa; the calibration picks 0, 20 and
// 50 MPa.) Jensen et al. give no g; their milks use a typical 20 MPa.
constexpr double kProtein = 3.3;
constexpr double kPressures[] = {0.0, 5.0, 10.0, 20.0, 35.0, 50.0};

struct MeasuredMilk {
    const char* name;
    double fat;
    Rgb reduced_scattering;  // mm^-1
    Rgb absorption;          // mm^-1
    Rgb g;                   // NaN: not measured
};

constexpr double kNoG = std::numeric_limits<double>::quiet_NaN();

// Narasimhan, Gupta, Donner, Ramamoorthi, Nayar & Jensen 2006, "Acquiring scattering
// properties of participating media by dilution", ACM TOG 25(3), Table 1 (natural
// concentration): sigma_s (1 - g), sigma_a and g per RGB channel.
const MeasuredMilk kNarasimhan[] = {
    {"Narasimhan lowfat",
     1.0,
     {0.89, 1.51, 2.53},
     {0.00287, 0.00575, 0.01150},
     {0.932, 0.902, 0.859}},
    {"Narasimhan reduced",
     2.0,
     {2.49, 3.17, 4.52},
     {0.00256, 0.00511, 0.01278},
     {0.819, 0.797, 0.746}},
    {"Narasimhan regular",
     3.25,
     {4.55, 5.83, 7.14},
     {0.00153, 0.00460, 0.01993},
     {0.750, 0.714, 0.681}},
};

// Jensen, Marschner, Levoy & Hanrahan 2001, "A practical model for subsurface light
// transport", SIGGRAPH, Figure 5 table: reduced scattering and absorption.
const MeasuredMilk kJensen[] = {
    {"Jensen skim", 0.1, {0.70, 1.22, 1.90}, {0.0014, 0.0025, 0.0142}, {kNoG, kNoG, kNoG}},
    {"Jensen whole", 3.25, {2.55, 3.21, 3.77}, {0.0011, 0.0024, 0.014}, {kNoG, kNoG, kNoG}},
};

// The calibrated pressure and the model at it.
std::pair<double, OpticalProperties> calibrate_on_g(const MeasuredMilk& mm) {
    double best_p = 0.0;
    double best_err = 1e30;
    OpticalProperties best;
    for (double p : kPressures) {
        OpticalProperties m = milk(mm.fat, kProtein, p);
        double err = 0.0;
        for (int k = 0; k < 3; ++k) {
            err += (m.rgb_g[k] - mm.g[k]) * (m.rgb_g[k] - mm.g[k]);
        }
        if (err < best_err) {
            best_err = err;
            best_p = p;
            best = std::move(m);
        }
    }
    return {best_p, best};
}

TEST(Milk, MatchesNarasimhanWithin1p5) {
    for (const MeasuredMilk& mm : kNarasimhan) {
        auto [p, m] = calibrate_on_g(mm);
        SCOPED_TRACE(std::string(mm.name) + " at " + std::to_string(p) + " MPa");
        expect_within_factor(reduced_scattering(m), mm.reduced_scattering, 1.5, mm.name);
        // Measured milk absorption is tiny and noisy: within a factor of 5.
        expect_within_factor(m.rgb_sigma_a, mm.absorption, 5.0, std::string(mm.name) + " abs");
    }
}

TEST(Milk, MatchesJensenWithin2) {
    for (const MeasuredMilk& mm : kJensen) {
        const OpticalProperties m = milk(mm.fat, kProtein, 20.0);
        expect_within_factor(reduced_scattering(m), mm.reduced_scattering, 2.0, mm.name);
        expect_within_factor(m.rgb_sigma_a, mm.absorption, 5.0, std::string(mm.name) + " abs");
    }
}

TEST(Milk, ReducedScatteringGrowsWithFat) {
    // At one pressure and along the products above, more fat scatters more in every channel.
    Rgb prev{0, 0, 0};
    for (double fat : {0.1, 1.0, 2.0, 3.25, 5.0}) {
        const Rgb r = reduced_scattering(milk(fat, kProtein, 20.0));
        for (int k = 0; k < 3; ++k) {
            EXPECT_GT(r[k], prev[k]) << "fat " << fat << " channel " << k;
        }
        prev = r;
    }
    prev = {0, 0, 0};
    for (const MeasuredMilk& mm : kNarasimhan) {
        const Rgb r = reduced_scattering(calibrate_on_g(mm).second);
        for (int k = 0; k < 3; ++k) {
            EXPECT_GT(r[k], prev[k]) << mm.name;
        }
        prev = r;
    }
}

TEST(Milk, SkimIsCaseinDominatedAndWholeIsFatDominated) {
    const OpticalProperties skim = milk(0.1, kProtein, 20.0);
    const auto casein = skim.species_sigma_s("casein");
    const auto fat = skim.species_sigma_s("fat");
    for (size_t i = 0; i < casein.size(); ++i) {
        // Casein scatters more across the visible (beyond ~700 nm the two become equal).
        if (skim.wavelengths_nm[i] <= 700.0) {
            EXPECT_GT(casein[i], fat[i]) << skim.wavelengths_nm[i];
        }
        // ... and dominates the reduced scattering everywhere.
        double reduced[2] = {0, 0};
        for (const auto& sp : skim.species[i]) {
            reduced[sp.name == "casein" ? 0 : 1] += sp.sigma_s * (1.0 - sp.g);
        }
        EXPECT_GT(reduced[0], 2.0 * reduced[1]) << skim.wavelengths_nm[i];
    }
    // Small g and strongly blue-leaning scattering (casein micelles are ~ 1/10 of lambda).
    for (double g : skim.rgb_g) {
        EXPECT_LT(g, 0.5);
    }
    EXPECT_GT(skim.rgb_sigma_s[2], 2.5 * skim.rgb_sigma_s[0]);

    // Whole milk with Frisvad's default globule sizes (r_vs = 0.475 um).
    const OpticalProperties whole = milk(3.5, kProtein, std::nullopt);
    const auto wf = whole.species_sigma_s("fat");
    const auto wc = whole.species_sigma_s("casein");
    for (size_t i = 0; i < wf.size(); ++i) {
        EXPECT_GT(wf[i], 5.0 * wc[i]);
    }
    for (double g : whole.rgb_g) {
        EXPECT_NEAR(g, 0.9, 0.05);
    }
    // Whole milk scatters almost white: far flatter than skim.
    EXPECT_LT(whole.rgb_sigma_s[2] / whole.rgb_sigma_s[0],
              0.75 * skim.rgb_sigma_s[2] / skim.rgb_sigma_s[0]);
}

TEST(Milk, HomogenizationShrinksGlobulesAndLowersG) {
    double prev_g = 1.0;
    double prev_fat_g = 1.0;
    double prev_r = 1e9;
    for (double mpa : {5.0, 10.0, 20.0, 35.0, 50.0}) {
        MilkParams p;
        p.fat_weight_percent = 3.5;
        p.protein_weight_percent = kProtein;
        p.homogenization_mpa = mpa;
        const double r_vs = milk_composition(p)->fat_r_vs_um;
        const OpticalProperties m = milk(3.5, kProtein, mpa);
        const double g = m.rgb_g[1];
        // The fat globules' own g at 550 nm (index 7 of the default grid).
        double fat_g = 0.0;
        for (const auto& s : m.species[7]) {
            if (s.name == "fat") {
                fat_g = s.g;
            }
        }
        EXPECT_LT(r_vs, prev_r) << mpa;
        EXPECT_LT(g, prev_g) << mpa;
        EXPECT_LT(fat_g, prev_fat_g) << mpa;
        prev_r = r_vs;
        prev_g = g;
        prev_fat_g = fat_g;
    }
}

TEST(Milk, HostAbsorptionIsRiboflavinPlusWater) {
    // references/media-models.md: host absorption 9.82 /m (375 nm), 11.45 (450), 1.375 (550),
    // 1.80 (650), 3.81 (775).
    const OpticalProperties m = milk(0.0, 0.0, std::nullopt);
    const std::pair<size_t, double> ref[] = {
        {0, 9.82}, {3, 11.45}, {7, 1.375}, {11, 1.80}, {16, 3.81}};
    for (auto [i, a] : ref) {
        EXPECT_NEAR(m.host_absorption_per_mm[i] * 1e3, a, 0.01 * a) << m.wavelengths_nm[i];
        // Without particles the medium is the host: no scattering, sigma_a = host.
        EXPECT_EQ(m.sigma_s_per_mm[i], 0.0);
        EXPECT_NEAR(m.sigma_a_per_mm[i], m.host_absorption_per_mm[i], 1e-15);
    }
}

TEST(Milk, ConvergesUnderStepHalving) {
    MilkParams p;
    p.fat_weight_percent = 3.5;
    p.protein_weight_percent = kProtein;
    p.homogenization_mpa = 20.0;
    MediumOptions base = serial();
    MediumOptions fine = serial();
    fine.size_step_scale = 0.5;  // halves the fat quadrature step and the casein bins
    fine.step_nm = 12.5;         // halves the wavelength step
    auto a = compute_milk(p, base);
    auto b = compute_milk(p, fine);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(b->wavelengths_nm.size(), 2 * a->wavelengths_nm.size() - 1);
    for (size_t i = 0; i < a->wavelengths_nm.size(); ++i) {
        EXPECT_EQ(b->wavelengths_nm[2 * i], a->wavelengths_nm[i]);
        EXPECT_NEAR(b->sigma_s_per_mm[2 * i] / a->sigma_s_per_mm[i], 1.0, 0.005);
        EXPECT_NEAR(b->g[2 * i], a->g[i], 0.005);
    }
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(b->rgb_sigma_s[k] / a->rgb_sigma_s[k], 1.0, 0.005) << k;
        EXPECT_NEAR(b->rgb_g[k], a->rgb_g[k], 0.005) << k;
    }
    // The same holds for skim milk, where the binned casein dominates.
    p.fat_weight_percent = 0.1;
    auto c = compute_milk(p, base);
    auto d = compute_milk(p, fine);
    ASSERT_TRUE(c.ok() && d.ok());
    for (size_t i = 0; i < c->wavelengths_nm.size(); ++i) {
        EXPECT_NEAR(d->sigma_s_per_mm[2 * i] / c->sigma_s_per_mm[i], 1.0, 0.005);
    }
}

TEST(Milk, PhaseTablesMatchTheBulkAsymmetry) {
    MilkParams p;  // defaults: 3.5 % fat, 3.4 % protein, Frisvad's default sizes
    MediumOptions o = serial();
    o.first_nm = 450.0;
    o.last_nm = 650.0;
    o.step_nm = 100.0;
    o.phase_tables = true;
    auto m = compute_milk(p, o);
    ASSERT_TRUE(m.ok()) << m.error();
    ASSERT_EQ(m->phase.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(m->phase[i].g(), m->g[i], 0.01) << m->wavelengths_nm[i];
        EXPECT_GT(m->phase[i].eval(1.0), m->phase[i].eval(-1.0) * 100.0);
    }
}

TEST(Milk, BadInputsAreErrorsNamingTheParameter) {
    MilkParams p;
    p.fat_weight_percent = -0.5;
    auto r = compute_milk(p);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(r.error().message.find("fat content -0.5"), std::string::npos) << r.error().message;

    MediumOptions o;
    o.first_nm = 300.0;
    auto w = compute_milk(MilkParams{}, o);
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.error().message.find("[375, 775] nm"), std::string::npos) << w.error().message;
    o = MediumOptions{};
    o.step_nm = 0.0;
    EXPECT_FALSE(compute_milk(MilkParams{}, o).ok());
}

TEST(Milk, NarrowGridHasNoRgb) {
    MediumOptions o = serial();
    o.first_nm = 500.0;
    o.last_nm = 550.0;
    auto m = compute_milk(MilkParams{}, o);
    ASSERT_TRUE(m.ok()) << m.error();
    EXPECT_TRUE(std::isnan(m->rgb_sigma_s[0]));
    EXPECT_NE(to_json(*m).find("null"), std::string::npos);
}

}  // namespace
}  // namespace hdr::media
