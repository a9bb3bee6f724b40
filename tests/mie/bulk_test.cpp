// SPDX-License-Identifier: MIT
// Size distributions and bulk optical properties: normalisation, additivity, host
// absorption, quadrature convergence, thread-count independence, bad inputs.

#include "hdr/mie/bulk.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace hdr::mie {
namespace {

constexpr double kWater = 1.333;

ParticleType make_type(const std::string& name, Complex n, SizeDistribution size, Concentration c) {
    ParticleType t;
    t.name = name;
    t.n_particle = ComplexSpectrum::constant(n);
    t.size = std::move(size);
    t.concentration = c;
    return t;
}

double sphere_volume(double r) {
    return 4.0 * M_PI / 3.0 * r * r * r;
}

// Monodisperse spheres: σ = C N with N = v / ((4π/3) r³); units µm⁻¹ → mm⁻¹ (×1000).
TEST(MieBulk, MonodisperseIsCrossSectionTimesNumberDensity) {
    const double r = 0.8, lambda = 0.55, v = 0.01;
    auto size = SizeDistribution::monodisperse(r);
    ASSERT_TRUE(size.ok());
    const ParticleType t = make_type("fat", {1.46, 1e-5}, *size, Concentration::volume_fraction(v));
    auto b = compute_bulk(ComplexSpectrum::constant({kWater, 0.0}), {&t, 1}, lambda);
    ASSERT_TRUE(b.ok()) << b.error().message;
    PhysicalSphere s;
    s.n_medium = {kWater, 0.0};
    s.n_particle = {1.46, 1e-5};
    s.radius_um = r;
    s.wavelength_um = lambda;
    auto one = compute_sphere(s);
    ASSERT_TRUE(one.ok());
    const double n = v / sphere_volume(r);  // per µm³
    EXPECT_NEAR(b->sigma_s, one->c_sca * n * 1000.0, 1e-12 * b->sigma_s);
    EXPECT_NEAR(b->sigma_t, one->c_ext * n * 1000.0, 1e-12 * b->sigma_t);
    EXPECT_NEAR(b->sigma_a, b->sigma_t - b->sigma_s, 1e-12);
    EXPECT_DOUBLE_EQ(b->g, one->sphere.g);
    EXPECT_EQ(b->rel_error_estimate, 0.0);
    ASSERT_EQ(b->species.size(), 1u);
    EXPECT_NEAR(b->species[0].volume_fraction, v, 1e-15);
}

// Host alone: σ_a = 4π Im(n_med)/λ, σ_s = 0; bulk index carries it back.
TEST(MieBulk, HostAbsorption) {
    const double kappa = 1.474e-7, lambda = 0.75;
    auto b = compute_bulk(ComplexSpectrum::constant({1.33, kappa}), {}, lambda);
    ASSERT_TRUE(b.ok());
    EXPECT_NEAR(b->host_absorption, 4.0 * M_PI * kappa / lambda * 1000.0, 1e-18);
    EXPECT_EQ(b->sigma_s, 0.0);
    EXPECT_NEAR(b->sigma_a, b->host_absorption, 1e-18);
    EXPECT_NEAR(b->bulk_index.imag(), kappa, 1e-20);
}

// Several particle types add: σ's sum, g is the σ_s-weighted mean.
TEST(MieBulk, ParticleTypesAdd) {
    auto fat = SizeDistribution::log_normal_vs(0.3, 0.18);
    auto casein = SizeDistribution::log_normal_vs(0.043, 0.01);
    ASSERT_TRUE(fat.ok() && casein.ok());
    const std::vector<ParticleType> both = {
        make_type("fat", {1.462, 4.7e-6}, *fat, Concentration::volume_fraction(0.03)),
        make_type("casein", {1.503, 0.0}, *casein, Concentration::volume_fraction(0.024))};
    const ComplexSpectrum host = ComplexSpectrum::constant({kWater, 5.77e-8});
    auto ab = compute_bulk(host, both, 0.55);
    auto a = compute_bulk(host, {&both[0], 1}, 0.55);
    auto b = compute_bulk(host, {&both[1], 1}, 0.55);
    ASSERT_TRUE(ab.ok() && a.ok() && b.ok());
    EXPECT_NEAR(ab->sigma_s, a->sigma_s + b->sigma_s, 1e-12 * ab->sigma_s);
    EXPECT_NEAR(ab->sigma_t, a->sigma_t + b->sigma_t - ab->host_absorption, 1e-12 * ab->sigma_t);
    EXPECT_NEAR(ab->g, (a->sigma_s * a->g + b->sigma_s * b->g) / (a->sigma_s + b->sigma_s), 1e-12);
    EXPECT_GT(a->g, b->g);  // the larger fat globules scatter more forward
}

// Quadrature convergence under step refinement (log-normal milk fat at 450 nm against a
// 16× finer step): the default step is far below 1e-6, and at a deliberately coarse step the
// nested-rule estimate bounds the actual error.
TEST(MieBulk, RadiusQuadratureConverges) {
    auto fat = SizeDistribution::log_normal_vs(0.475, 0.285);
    ASSERT_TRUE(fat.ok());
    const ParticleType t =
        make_type("fat", {1.462, 4.7e-6}, *fat, Concentration::volume_fraction(0.039399));
    const ComplexSpectrum host = ComplexSpectrum::constant({kWater, 0.0});
    BulkOptions def, ref, coarse;
    ref.quadrature.max_dx = def.quadrature.max_dx / 16.0;
    coarse.quadrature.max_dx = 1.6;
    coarse.quadrature.min_nodes = 3;
    auto d = compute_bulk(host, {&t, 1}, 0.45, def);
    auto r = compute_bulk(host, {&t, 1}, 0.45, ref);
    auto c = compute_bulk(host, {&t, 1}, 0.45, coarse);
    ASSERT_TRUE(d.ok() && r.ok() && c.ok());
    auto err = [&](const BulkProperties& b) {
        return std::abs(b.sigma_s - r->sigma_s) / r->sigma_s;
    };
    std::cout << "default step: rel err σ_s " << err(*d) << ", g " << std::abs(d->g - r->g)
              << ", estimate " << d->rel_error_estimate << ", nodes " << d->species[0].n_nodes
              << "; coarse: " << err(*c) << " est " << c->rel_error_estimate << "\n";
    EXPECT_LT(err(*d), 1e-8);
    EXPECT_LT(std::abs(d->g - r->g), 1e-8);
    EXPECT_LT(d->rel_error_estimate, 1e-6);
    EXPECT_GT(err(*c), 1e-7);                   // the coarse step is visibly wrong...
    EXPECT_LE(err(*c), c->rel_error_estimate);  // ...and the estimate says so
    // Milk-like magnitude: tens of mm⁻¹ for 3.5 % fat (cf. Narasimhan et al. 2006 regular
    // milk σ_s ≈ 18–22 mm⁻¹ including casein).
    EXPECT_GT(d->sigma_s, 5.0);
    EXPECT_LT(d->sigma_s, 200.0);
}

// Results do not depend on the thread count (per-node slots, serial sums).
TEST(MieBulk, ThreadCountIndependent) {
    auto size = SizeDistribution::power_law(3.0, 0.05, 2.0);
    ASSERT_TRUE(size.ok());
    const ParticleType t =
        make_type("dust", {1.55, 0.01}, *size, Concentration::number_density(0.1));
    const ComplexSpectrum host = ComplexSpectrum::constant({1.0, 0.0});
    BulkOptions one, two;
    one.threads = 1;
    two.threads = 2;
    one.phase_table = two.phase_table = true;
    one.phase.n_angles = two.phase.n_angles = 256;
    auto a = compute_bulk(host, {&t, 1}, 0.5, one);
    auto b = compute_bulk(host, {&t, 1}, 0.5, two);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->sigma_s, b->sigma_s);
    EXPECT_EQ(a->sigma_t, b->sigma_t);
    EXPECT_EQ(a->g, b->g);
    ASSERT_TRUE(a->phase && b->phase);
    for (size_t j = 0; j < a->phase->size(); ++j) {
        ASSERT_EQ(a->phase->values()[j], b->phase->values()[j]);
    }
    EXPECT_NEAR(a->species[0].number_density, 0.1, 1e-12);
}

// The bulk phase table is normalised and its mean cosine matches the bulk g (computed
// from the per-radius g with the finer cross-section quadrature).
TEST(MieBulk, PhaseTableMatchesBulkG) {
    auto fat = SizeDistribution::log_normal_vs(0.3, 0.18);
    ASSERT_TRUE(fat.ok());
    const ParticleType t =
        make_type("fat", {1.462, 0.0}, *fat, Concentration::volume_fraction(0.03));
    BulkOptions o;
    o.phase_table = true;
    auto b = compute_bulk(ComplexSpectrum::constant({kWater, 0.0}), {&t, 1}, 0.6, o);
    ASSERT_TRUE(b.ok());
    ASSERT_TRUE(b->phase.has_value());
    EXPECT_NEAR(b->phase->normalisation(), 1.0, 2e-3);
    EXPECT_NEAR(b->phase->g(), b->g, 2e-3);
}

// Log-normal by (r_vs, c_s): mean r_vs and standard deviation c_s (Frisvad §5), checked by
// integrating the pdf.
TEST(MieSizeDistribution, LogNormalVsHasMeanAndStd) {
    auto d = SizeDistribution::log_normal_vs(0.475, 0.285);
    ASSERT_TRUE(d.ok());
    const int n = 200000;
    const double a = d->r_min(), h = (d->r_max() - a) / n;
    double m0 = 0, m1 = 0, m2 = 0;
    for (int i = 0; i <= n; ++i) {
        const double r = a + h * i;
        const double w = (i == 0 || i == n) ? 0.5 : 1.0;
        const double p = d->pdf(r) * w * h;
        m0 += p;
        m1 += p * r;
        m2 += p * r * r;
    }
    EXPECT_NEAR(m0, 1.0, 1e-6);
    EXPECT_NEAR(m1, 0.475, 1e-5);
    EXPECT_NEAR(std::sqrt(m2 - m1 * m1), 0.285, 1e-4);
}

// Discrete bins with volume weights (Frisvad's milk model): Σ N_i (4π/3) r_i³ = φ and
// N_i ∝ w_i / r_i³.
TEST(MieSizeDistribution, DiscreteVolumeWeights) {
    std::vector<double> r, w;
    for (int i = 0; i < 200; ++i) {
        r.push_back(0.005 + 0.05 * (i + 0.5));
        w.push_back(std::exp(-std::pow(std::log(r.back()) + 0.9, 2) / 0.5) / r.back());
    }
    auto d = SizeDistribution::discrete(r, w, BinWeight::kVolume);
    ASSERT_TRUE(d.ok());
    auto nodes = d->discretize(Concentration::volume_fraction(0.039399), 15.0);
    ASSERT_TRUE(nodes.ok());
    double v = 0.0;
    for (const auto& n : *nodes) {
        v += n.number_density * sphere_volume(n.radius_um);
    }
    EXPECT_NEAR(v, 0.039399, 1e-15);
    const auto& ns = *nodes;
    EXPECT_NEAR(ns[10].number_density / ns[20].number_density,
                (w[10] / std::pow(r[10], 3)) / (w[20] / std::pow(r[20], 3)),
                1e-12);
}

// Continuous distributions: node spacing obeys max_dx; both rules carry the concentration.
TEST(MieSizeDistribution, TrapezoidNodes) {
    auto d = SizeDistribution::tabulated({0.1, 0.5, 1.0}, {0.0, 2.0, 0.0});
    ASSERT_TRUE(d.ok());
    QuadratureOptions q;
    q.max_dx = 0.05;
    const double k = 20.0;
    auto nodes = d->discretize(Concentration::number_density(3.0), k, q);
    ASSERT_TRUE(nodes.ok());
    double fine = 0, coarse = 0;
    for (size_t i = 0; i < nodes->size(); ++i) {
        fine += (*nodes)[i].number_density;
        coarse += (*nodes)[i].coarse_number_density;
        if (i > 0) {
            EXPECT_LE(((*nodes)[i].radius_um - (*nodes)[i - 1].radius_um) * k, 0.05 + 1e-12);
        }
    }
    EXPECT_NEAR(fine, 3.0, 1e-12);
    EXPECT_NEAR(coarse, 3.0, 1e-12);
    EXPECT_EQ(nodes->size() % 2, 1u);
    EXPECT_NEAR(d->pdf(0.5), 2.0 / 0.9, 1e-12);  // normalised triangle
}

TEST(MieBulk, SpectrumOnDefaultGrid) {
    auto size = SizeDistribution::monodisperse(0.2);
    ASSERT_TRUE(size.ok());
    auto fat_n = ComplexSpectrum::table({0.375, 0.775}, {{1.480, 4e-6}, {1.456, 5.2e-6}});
    ASSERT_TRUE(fat_n.ok());
    ParticleType t = make_type("fat", {1.0, 0.0}, *size, Concentration::volume_fraction(0.01));
    t.n_particle = *fat_n;
    int calls = 0;
    auto spec = compute_bulk_spectrum(ComplexSpectrum::constant({kWater, 0.0}),
                                      {&t, 1},
                                      WavelengthGrid{},
                                      BulkOptions{},
                                      [&](double) { ++calls; });
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    ASSERT_EQ(spec->size(), 17u);
    EXPECT_EQ(calls, 17);
    EXPECT_NEAR(spec->front().wavelength_um, 0.375, 1e-12);
    EXPECT_NEAR(spec->back().wavelength_um, 0.775, 1e-12);
    // Small particles scatter blue more than red.
    EXPECT_GT(spec->front().sigma_s, spec->back().sigma_s);
    // Out of the table's range: an error naming the type.
    auto out = compute_bulk(ComplexSpectrum::constant({kWater, 0.0}), {&t, 1}, 0.9);
    ASSERT_FALSE(out.ok());
    EXPECT_NE(out.error().message.find("fat"), std::string::npos);
    EXPECT_NE(out.error().message.find("outside"), std::string::npos);
}

TEST(MieBulk, BadInputs) {
    const double nan = std::nan("");
    EXPECT_FALSE(SizeDistribution::monodisperse(0.0).ok());
    EXPECT_FALSE(SizeDistribution::monodisperse(-1.0).ok());
    EXPECT_FALSE(SizeDistribution::monodisperse(nan).ok());
    EXPECT_FALSE(SizeDistribution::log_normal_vs(0.0, 0.1).ok());
    EXPECT_FALSE(SizeDistribution::log_normal(0.0, -1.0).ok());
    EXPECT_FALSE(SizeDistribution::power_law(3.0, 1.0, 0.5).ok());
    EXPECT_FALSE(SizeDistribution::tabulated({0.2, 0.1}, {1.0, 1.0}).ok());
    EXPECT_FALSE(SizeDistribution::discrete({0.1}, {0.0}, BinWeight::kNumber).ok());
    EXPECT_FALSE(ComplexSpectrum::table({0.5, 0.4}, {{1, 0}, {1, 0}}).ok());
    EXPECT_FALSE(Concentration::volume_fraction(1.5).validate().ok());
    EXPECT_FALSE(Concentration::number_density(-1.0).validate().ok());

    auto size = SizeDistribution::monodisperse(0.5);
    ASSERT_TRUE(size.ok());
    const ComplexSpectrum host = ComplexSpectrum::constant({kWater, 0.0});
    ParticleType t = make_type("p", {1.5, 0.0}, *size, Concentration::volume_fraction(0.01));
    for (double lambda : {0.0, -0.5, nan}) {
        auto b = compute_bulk(host, {&t, 1}, lambda);
        ASSERT_FALSE(b.ok());
        EXPECT_NE(b.error().message.find("wavelength"), std::string::npos);
    }
    t.n_particle = ComplexSpectrum::constant({nan, 0.0});
    auto bad_index = compute_bulk(host, {&t, 1}, 0.5);
    ASSERT_FALSE(bad_index.ok());
    EXPECT_NE(bad_index.error().message.find("'p'"), std::string::npos);
    t.n_particle = ComplexSpectrum::constant({1.5, 0.0});
    t.concentration = Concentration::volume_fraction(-0.1);
    EXPECT_FALSE(compute_bulk(host, {&t, 1}, 0.5).ok());
    // A log-normal so wide it would need too many nodes: an error, not a hang.
    auto wide = SizeDistribution::log_normal(std::log(10.0), 1.5);
    ASSERT_TRUE(wide.ok());
    t.size = *wide;
    t.concentration = Concentration::volume_fraction(0.01);
    auto huge = compute_bulk(host, {&t, 1}, 0.5);
    ASSERT_FALSE(huge.ok());
    EXPECT_NE(huge.error().message.find("nodes"), std::string::npos);
    BulkOptions o;
    o.threads = -1;
    EXPECT_FALSE(compute_bulk(host, {}, 0.5, o).ok());
    WavelengthGrid g;
    g.step_um = 0.0;
    EXPECT_FALSE(compute_bulk_spectrum(host, {}, g).ok());
}

}  // namespace
}  // namespace hdr::mie
