// SPDX-License-Identifier: MIT
// DiffuseProfile (hdr/render/bssrdf.h) and the BSSRDF mode of render(): the profile against
// Chandrasekhar's exact half-space solution, its normalisation, its sampling (χ²), its text
// form, and a render under uniform light against the model's own prediction.

#include "hdr/render/bssrdf.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/rng.h"
#include "hdr/render/renderer.h"

namespace {

using hdr::render::DiffuseProfile;
using hdr::render::Medium;
using hdr::render::ProfileParams;
constexpr double kPi = std::numbers::pi;

// Chandrasekhar's H-function of isotropic scattering with albedo a (Chandrasekhar 1960,
// "Radiative Transfer", eq. V.34: 1/H(μ) = √(1 − a) + (a/2) ∫_0^1 μ' H(μ') / (μ + μ') dμ'),
// solved by fixed-point iteration on Gauss–Legendre nodes of [0, 1]. For a half-space behind
// no boundary its plane albedo is A(μ) = 1 − √(1 − a) H(μ) (eq. V.79 with the first moment
// from eq. V.33), and under uniform illumination the reflected radiance is A(μ) (reciprocity),
// the total (spherical) albedo 2 ∫ A μ dμ.
class HFunction {
public:
    explicit HFunction(double a) : a_(a) {
        // 48-point Gauss–Legendre on [−1, 1] by Newton on P_n, mapped to [0, 1].
        constexpr int n = 48;
        for (int i = 0; i < n; ++i) {
            double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
            double dp = 0.0;
            for (int it = 0; it < 100; ++it) {
                double p0 = 1.0, p1 = x;
                for (int k = 2; k <= n; ++k) {
                    const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n * (x * p1 - p0) / (x * x - 1.0);
                const double dx = p1 / dp;
                x -= dx;
                if (std::abs(dx) < 1e-15) {
                    break;
                }
            }
            mu_.push_back(0.5 * (x + 1.0));
            w_.push_back(1.0 / ((1.0 - x * x) * dp * dp));  // 2/((1−x²)P'²) × 1/2
        }
        h_.assign(n, 1.0);
        for (int it = 0; it < 2000; ++it) {
            std::vector<double> next(n);
            for (int i = 0; i < n; ++i) {
                next[i] = at_nodes(mu_[i]);
            }
            h_ = next;
        }
    }

    double operator()(double mu) const { return at_nodes(mu); }

    // ∫_0^1 H(μ) μ^k dμ.
    double moment(int k) const {
        double s = 0.0;
        for (size_t i = 0; i < mu_.size(); ++i) {
            s += w_[i] * h_[i] * std::pow(mu_[i], k);
        }
        return s;
    }

    double plane_albedo(double mu) const { return 1.0 - std::sqrt(1.0 - a_) * (*this)(mu); }

    double spherical_albedo() const { return 1.0 - 2.0 * std::sqrt(1.0 - a_) * moment(1); }

private:
    double at_nodes(double mu) const {
        double s = 0.0;
        for (size_t j = 0; j < mu_.size(); ++j) {
            s += w_[j] * mu_[j] * h_[j] / (mu + mu_[j]);
        }
        return 1.0 / (std::sqrt(1.0 - a_) + 0.5 * a_ * s);
    }

    double a_;
    std::vector<double> mu_, w_, h_;
};

// ∫ f(r) 2πr dr over [r0, r1] by the midpoint rule in log r (f piecewise constant on the
// profile's own geometric annuli, so 20000 log steps resolve every annulus).
template <typename F>
double radial_integral(F f, double r0, double r1, int steps = 20000) {
    const double l0 = std::log(r0), l1 = std::log(r1);
    double s = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double a = std::exp(l0 + (l1 - l0) * i / steps);
        const double b = std::exp(l0 + (l1 - l0) * (i + 1) / steps);
        const double r = 0.5 * (a + b);
        s += f(r) * kPi * (b * b - a * a);
    }
    return s;
}

// A two-wavelength HG medium (σ_t 10 and 20 mm⁻¹), to test the interpolation between grid
// wavelengths as well.
Medium two_wavelength_medium() {
    return std::move(Medium::create_hg({500.0f, 600.0f}, {9.9f, 19.0f}, {0.1f, 1.0f}, {0.8f, 0.5f}))
        .value();
}

TEST(DiffuseProfile, IndexMatchedIsotropicHalfSpaceIsChandrasekhars) {
    for (double a : {0.9, 0.99}) {
        const HFunction h(a);
        // Self-check of the H solver: ∫ H dμ = (2/a)(1 − √(1 − a)) (Chandrasekhar eq. V.32).
        ASSERT_NEAR(h.moment(0), 2.0 / a * (1.0 - std::sqrt(1.0 - a)), 1e-6);
        const Medium m = Medium::grey(static_cast<float>(a), static_cast<float>(1.0 - a), 0.0f);
        ProfileParams pp;
        pp.paths = 40000;
        auto p = DiffuseProfile::compute(m, 1.0f, pp);
        ASSERT_TRUE(p.ok()) << p.error().message;
        const double exact = h.spherical_albedo();
        // Per-walk weights lie in [0, 1]: SE <= sqrt(ρ(1 − ρ)/n) (≈ 0.0025 here).
        const double se = std::sqrt(exact * (1.0 - exact) / pp.paths);
        EXPECT_NEAR(p->total_reflectance(550.0f), exact, 4.0 * se) << "albedo " << a;
        std::printf("albedo %.2f: half-space walks rho_d %.5f, Chandrasekhar %.5f (se %.5f)\n",
                    a,
                    p->total_reflectance(550.0f),
                    exact,
                    se);
        // W(μ) = A(μ) / (π A_s) (matched boundary: T = 1), bin averages over μ².
        for (int b = 0; b < 16; b += 3) {
            double sum = 0.0;
            for (int i = 0; i < 64; ++i) {
                sum += h.plane_albedo(std::sqrt((b + (i + 0.5) / 64.0) / 16.0)) / 64.0;
            }
            const double expect = sum / (kPi * exact);
            const double mu = std::sqrt((b + 0.5) / 16.0);
            EXPECT_NEAR(p->exit_weight(static_cast<float>(mu), 550.0f), expect, 0.04 * expect)
                << "albedo " << a << ", mu " << mu;
        }
    }
}

TEST(DiffuseProfile, IntegratesToTheWalksTotalReflectance) {
    const Medium m = two_wavelength_medium();
    ProfileParams pp;
    pp.paths = 4096;
    hdr::render::ProfileReport report;
    auto p = DiffuseProfile::compute(m, 1.345f, pp, &report);
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_GT(report.events, 0u);
    EXPECT_EQ(report.abandoned_weight, 0.0);
    for (float lambda : {500.0f, 530.0f, 600.0f}) {
        const double rho = p->total_reflectance(lambda);
        EXPECT_GT(rho, 0.1);
        EXPECT_LT(rho, 0.9);
        const double r1 = p->max_radius(lambda);
        const double integral = radial_integral(
            [&](double r) { return p->profile(static_cast<float>(r), lambda); }, 1e-7, r1 * 1.01);
        EXPECT_NEAR(integral, rho, 2e-3 * rho) << lambda << " nm";
        EXPECT_NEAR(
            radial_integral(
                [&](double r) { return p->pdf(static_cast<float>(r), lambda); }, 1e-7, r1 * 1.01),
            1.0,
            2e-3)
            << lambda << " nm";
        // ∫ W μ dω = 1 (W = T V, normalised with the exact Fresnel transmission).
        double wsum = 0.0;
        for (int i = 0; i < 4000; ++i) {
            const double mu = (i + 0.5) / 4000;
            wsum += 2.0 * kPi * p->exit_weight(static_cast<float>(mu), lambda) * mu / 4000;
        }
        EXPECT_NEAR(wsum, 1.0, 2e-3) << lambda << " nm";
        EXPECT_NEAR(p->mean_free_path(lambda),
                    lambda == 500.0f ? 0.1 : (lambda == 600.0f ? 0.05 : 1.0 / 13.0),
                    1e-5);
    }
    // A denser medium keeps its light closer: the 600 nm grid wavelength (σ_t 20 mm⁻¹, more
    // absorbing, less forward) against the 500 nm one (σ_t 10 mm⁻¹).
    EXPECT_LT(p->mean_exit_radius(600.0f), p->mean_exit_radius(500.0f));
    // The profile falls with r (made so, see bssrdf.cpp).
    float last = p->profile(1e-6f, 500.0f);
    for (float r = 1e-4f; r < p->max_radius(500.0f); r *= 1.3f) {
        const float v = p->profile(r, 500.0f);
        EXPECT_LE(v, last * (1.0f + 1e-5f)) << r;
        last = v;
    }
}

// χ² test of sample_radius against pdf (as pbrt-v4's bsdfs_test and Mitsuba's chi2): 200k
// radii between two grid wavelengths, 24 log-spaced bins (merged until each expects >= 20).
TEST(DiffuseProfile, SampledRadiiFollowThePdf) {
    const Medium m = two_wavelength_medium();
    ProfileParams pp;
    pp.paths = 2048;
    auto p = DiffuseProfile::compute(m, 1.345f, pp);
    ASSERT_TRUE(p.ok()) << p.error().message;
    const float lambda = 540.0f;
    const double r1 = p->max_radius(lambda) * 1.001;
    const double r0 = 1e-3 * r1;
    constexpr int kBins = 24;
    constexpr int kSamples = 200000;
    std::vector<double> edges(kBins + 1);
    edges[0] = 0.0;
    for (int i = 1; i <= kBins; ++i) {
        edges[i] = r0 * std::pow(r1 / r0, (i - 1.0) / (kBins - 1));
    }
    std::vector<double> observed(kBins, 0.0), expected(kBins, 0.0);
    hdr::Rng rng(7, 3);
    for (int s = 0; s < kSamples; ++s) {
        const float u1 = rng.uniform_float(), u2 = rng.uniform_float();
        const double r = p->sample_radius(lambda, u1, u2, rng.uniform_float());
        ASSERT_GE(r, 0.0);
        ASSERT_LT(r, r1);
        const int b =
            static_cast<int>(std::upper_bound(edges.begin(), edges.end(), r) - edges.begin()) - 1;
        observed[std::clamp(b, 0, kBins - 1)] += 1.0;
    }
    auto pdf = [&](double r) { return p->pdf(static_cast<float>(r), lambda); };
    for (int b = 0; b < kBins; ++b) {
        expected[b] = kSamples * radial_integral(pdf, std::max(edges[b], 1e-9), edges[b + 1], 4000);
    }
    double chi2 = 0.0, eo = 0.0, ee = 0.0;
    int dof = -1;
    for (int b = 0; b < kBins; ++b) {
        eo += observed[b];
        ee += expected[b];
        if (ee >= 20.0 || b == kBins - 1) {
            chi2 += (eo - ee) * (eo - ee) / ee;
            ++dof;
            eo = ee = 0.0;
        }
    }
    ASSERT_GE(dof, 8);
    // Wilson–Hilferty: the χ² quantile at p = 1e-4 (z = 3.719).
    const double k = dof;
    const double crit = k * std::pow(1.0 - 2.0 / (9 * k) + 3.719 * std::sqrt(2.0 / (9 * k)), 3);
    EXPECT_LT(chi2, crit) << "dof " << dof;
}

TEST(DiffuseProfile, TextRoundTripAndErrors) {
    const Medium m = two_wavelength_medium();
    ProfileParams pp;
    pp.paths = 256;
    auto p = DiffuseProfile::compute(m, 1.345f, pp);
    ASSERT_TRUE(p.ok());
    const uint64_t key = DiffuseProfile::fingerprint(m, 1.345f, pp);
    EXPECT_EQ(p->key(), key);
    auto back = DiffuseProfile::from_text(p->to_text(), "t.txt", key);
    ASSERT_TRUE(back.ok()) << back.error().message;
    for (float lambda : {500.0f, 550.0f, 600.0f}) {
        for (float r : {1e-4f, 0.01f, 0.1f, 0.5f}) {
            EXPECT_EQ(back->profile(r, lambda), p->profile(r, lambda));
            EXPECT_EQ(back->pdf(r, lambda), p->pdf(r, lambda));
        }
        EXPECT_EQ(back->exit_weight(0.3f, lambda), p->exit_weight(0.3f, lambda));
        EXPECT_EQ(back->total_reflectance(lambda), p->total_reflectance(lambda));
        EXPECT_EQ(back->mean_exit_radius(lambda), p->mean_exit_radius(lambda));
    }
    EXPECT_EQ(back->probe_radius(), p->probe_radius());
    // Another medium's key, another ior or seed: refused, naming the file.
    ProfileParams other = pp;
    other.seed = 2;
    EXPECT_NE(DiffuseProfile::fingerprint(m, 1.345f, other), key);
    EXPECT_NE(DiffuseProfile::fingerprint(m, 1.33f, pp), key);
    auto wrong = DiffuseProfile::from_text(p->to_text(), "t.txt", key + 1);
    ASSERT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.error().code, hdr::ErrorCode::kInvalidData);
    EXPECT_NE(wrong.error().message.find("t.txt"), std::string::npos);
    std::string cut = p->to_text();
    cut.resize(cut.size() / 2);
    EXPECT_FALSE(DiffuseProfile::from_text(cut, "t.txt").ok());
    EXPECT_FALSE(DiffuseProfile::from_text("P3\n1 1\n", "t.txt").ok());
    // An exit weight beyond float's range (profile_fuzz: it answered exit_weight = inf).
    std::string huge = p->to_text();
    const size_t mu = huge.find("\nmu ");
    ASSERT_NE(mu, std::string::npos);
    huge.replace(mu + 4, huge.find(' ', mu + 4) - (mu + 4), "1.7e139");  // the first weight
    auto bad = DiffuseProfile::from_text(huge, "t.txt");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("bad exit weight"), std::string::npos)
        << bad.error().message;
    // Values that a float cannot hold (profile_fuzz: pdf was inf for a σ_t of 2e18 and NaN for
    // a ρ_d of 4e-180 when the pdf was the float R_d times a float 1/ρ_d).
    std::string dense = p->to_text();
    const size_t st = dense.find(" sigma_t ");
    ASSERT_NE(st, std::string::npos);
    dense.replace(st + 9, dense.find(' ', st + 9) - (st + 9), "1e30");
    auto huge_st = DiffuseProfile::from_text(dense, "t.txt");
    ASSERT_FALSE(huge_st.ok());
    EXPECT_NE(huge_st.error().message.find("beyond a float"), std::string::npos)
        << huge_st.error().message;
    std::string tiny = p->to_text();
    const size_t mass = tiny.find("\nmass ");
    ASSERT_NE(mass, std::string::npos);
    tiny.replace(mass + 6, tiny.find('\n', mass + 1) - (mass + 6), "4e-180");
    auto small = DiffuseProfile::from_text(tiny, "t.txt");
    ASSERT_TRUE(small.ok()) << small.error().message;  // ρ_d ≈ 0, but the pdf is well defined
    const float l0 = small->lambda_nm()[0];
    EXPECT_EQ(small->total_reflectance(l0), 0.0f);
    EXPECT_TRUE(std::isfinite(small->pdf(0.0f, l0)));
    EXPECT_GT(small->pdf(0.0f, l0), 0.0f);
}

TEST(DiffuseProfile, RejectsBadInput) {
    const Medium m = two_wavelength_medium();
    ProfileParams pp;
    pp.paths = 8;
    EXPECT_EQ(DiffuseProfile::compute(m, 1.3f, pp).error().code, hdr::ErrorCode::kInvalidArgument);
    pp.paths = 64;
    EXPECT_FALSE(DiffuseProfile::compute(m, 0.0f, pp).ok());
    // Albedo 1 behind a matched boundary: the walks' mean length is infinite.
    EXPECT_FALSE(DiffuseProfile::compute(Medium::grey(1.0f, 0.0f, 0.0f), 1.0f, pp).ok());
    EXPECT_FALSE(DiffuseProfile::compute(Medium::grey(0.0f, 0.0f, 0.0f), 1.3f, pp).ok());
}

// The BSSRDF mode under a uniform sky of radiance 1 (no table), looking at the middle of a
// wide flat face: every entry point the profile reaches lies on the face, so the radiance is
// the model's own F(μ) + π W(μ) ρ_d (less the ≤ 0.1 % beyond the probe radius). This checks
// the probe sampling and its three-axis, two-hit pdf, and the exit and entry weights.
TEST(DiffuseProfile, RenderUnderUniformLightIsTheModels) {
    const float ior = 1.345f;
    auto medium = std::make_shared<const Medium>(Medium::grey(19.8f, 0.2f, 0.7f));  // σ_t 20 mm⁻¹
    ProfileParams pp;
    pp.paths = 4096;
    auto prof = DiffuseProfile::compute(*medium, ior, pp);
    ASSERT_TRUE(prof.ok());
    hdr::Image sky(64, 32, 3, 1.0f);
    hdr::render::Scene scene;
    scene.environment = std::make_shared<hdr::render::LightProbe>(
        std::move(hdr::render::LightProbe::create(sky, hdr::render::ProbeMapping::kLatLong, "u"))
            .value());
    scene.body.medium = medium;
    scene.body.ior = ior;
    scene.body.shape.kind = hdr::render::ShapeKind::kBox;
    scene.body.shape.half_extent = Eigen::Vector3f(50.0f, 20.0f, 50.0f);
    // View the top face's centre at μ_o² = 0.53 (the middle of a W bin).
    const float mu = std::sqrt(0.53f);
    const Eigen::Vector3f dir(std::sqrt(1.0f - mu * mu), -mu, 0.0f);
    scene.camera.target = Eigen::Vector3f(0.0f, 20.0f, 0.0f);
    scene.camera.eye = scene.camera.target - 100.0f * dir;
    scene.camera.vfov_deg = 0.01f;
    hdr::render::RenderParams rp;
    rp.width = rp.height = 2;
    rp.spp = 50000;
    rp.variance = true;
    rp.bssrdf = std::make_shared<const DiffuseProfile>(std::move(*prof));
    float ct;
    const float f = [&] {
        const float s2 = (1.0f - mu * mu) / (ior * ior);
        ct = std::sqrt(1.0f - s2);
        const float rs = (mu - ior * ct) / (mu + ior * ct);
        const float rpp = (ior * mu - ct) / (ior * mu + ct);
        return 0.5f * (rs * rs + rpp * rpp);
    }();
    const double expect =
        f + kPi * rp.bssrdf->exit_weight(mu, 550.0f) * rp.bssrdf->total_reflectance(550.0f);
    EXPECT_GT(expect, 0.3);
    // The default (8 entry points per camera exit point, split) and the unsplit estimator.
    for (int probes : {8, 1}) {
        rp.bssrdf_probes = probes;
        auto r = hdr::render::render(scene, rp);
        ASSERT_TRUE(r.ok()) << r.error().message;
        // Green (the grey medium renders (k, k, k) in expectation), the 4 pixels' mean.
        double mean = 0.0, var = 0.0;
        for (int y = 0; y < 2; ++y) {
            for (int x = 0; x < 2; ++x) {
                mean += r->image.at(x, y, 1) / 4.0;
                var += r->variance.at(x, y, 1) / 16.0;
            }
        }
        const double se = std::sqrt(var);
        EXPECT_NEAR(mean, expect, 4.0 * se + 0.002 * expect)
            << probes << " entry points, se " << se;
        std::printf("uniform-light render, %d entry points: %.5f vs model %.5f (se %.5f)\n",
                    probes,
                    mean,
                    expect,
                    se);
    }
    rp.bssrdf_probes = 0;
    auto bad = hdr::render::render(scene, rp);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, hdr::ErrorCode::kInvalidArgument);
    EXPECT_NE(bad.error().message.find("entry points"), std::string::npos) << bad.error().message;
}

TEST(DiffuseProfile, RenderRefusesAProfileOfAnotherBody) {
    auto medium = std::make_shared<const Medium>(Medium::grey(19.8f, 0.2f, 0.7f));
    ProfileParams pp;
    pp.paths = 64;
    auto prof = DiffuseProfile::compute(*medium, 1.2f, pp);
    ASSERT_TRUE(prof.ok());
    auto env = std::make_shared<hdr::render::LightProbe>(hdr::render::builtin_sky());
    auto scene =
        hdr::render::make_builtin_scene(hdr::render::SceneKind::kSphere, medium, 1.345f, env, 1.0f);
    hdr::render::RenderParams rp;
    rp.width = rp.height = 4;
    rp.spp = 1;
    rp.bssrdf = std::make_shared<const DiffuseProfile>(std::move(*prof));
    auto r = hdr::render::render(scene, rp);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, hdr::ErrorCode::kInvalidArgument);
}

}  // namespace

namespace {

// The BSSRDF mode keeps render()'s determinism: the stratified numbers of a sample depend only
// on the seed, the pixel and the sample index, so the image is the same whatever the threads.
TEST(DiffuseProfile, BssrdfRenderIsDeterministicWhateverTheThreadCount) {
    auto medium = std::make_shared<const Medium>(Medium::grey(19.8f, 0.2f, 0.7f));
    ProfileParams pp;
    pp.paths = 256;
    pp.threads = 1;
    auto one = DiffuseProfile::compute(*medium, 1.345f, pp);
    pp.threads = 2;
    auto two = DiffuseProfile::compute(*medium, 1.345f, pp);
    ASSERT_TRUE(one.ok() && two.ok());
    EXPECT_EQ(one->to_text(), two->to_text());
    auto env = std::make_shared<hdr::render::LightProbe>(hdr::render::builtin_sky());
    auto scene = hdr::render::make_builtin_scene(
        hdr::render::SceneKind::kMilkGlass, medium, 1.345f, env, 1.0f);
    hdr::render::RenderParams rp;
    rp.width = rp.height = 16;
    rp.spp = 4;
    rp.tile_size = 4;
    rp.bssrdf = std::make_shared<const DiffuseProfile>(std::move(*one));
    rp.threads = 1;
    auto a = hdr::render::render(scene, rp);
    rp.threads = 2;
    auto b = hdr::render::render(scene, rp);
    ASSERT_TRUE(a.ok() && b.ok());
    double sum = 0.0;
    for (size_t i = 0; i < a->image.data().size(); ++i) {
        ASSERT_EQ(a->image.data()[i], b->image.data()[i]) << i;
        sum += a->image.data()[i];
    }
    EXPECT_GT(sum, 0.0);
}

}  // namespace
