// SPDX-License-Identifier: MIT
// δ-M truncation of a forward-peaked tabulated phase function (TabulatedPhase::truncated,
// Medium::delta_m, SlabParams::delta_m): the removed mass, the moments, the kept reduced
// scattering, the events saved, and the slab error against the exact estimator.

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/render/renderer.h"

namespace hdr::render {
namespace {

constexpr double kPi = std::numbers::pi;

// HG(g) plus a forward lobe exp(−(θ/w)²) of weight `peak`: a Mie-like table on a grid dense
// at θ → 0.
TabulatedPhase peaked(double g, double peak, double w) {
    std::vector<double> theta, p;
    const int n = 1500;
    for (int j = 0; j < n; ++j) {
        const double t = kPi * std::pow(double(j) / (n - 1), 2.0);
        theta.push_back(t);
        const double mu = std::cos(t);
        const double hg = (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * mu, 1.5));
        p.push_back((1 - peak) * hg + peak / (kPi * w * w) * std::exp(-(t / w) * (t / w)));
    }
    return std::move(TabulatedPhase::from_angles(theta, p)).value();
}

double mass(const TabulatedPhase& t) {
    double m = 0;
    auto mu = t.nodes();
    auto v = t.values();
    for (size_t i = 0; i + 1 < mu.size(); ++i) {
        m += 0.5 * (v[i] + v[i + 1]) * (mu[i + 1] - mu[i]);
    }
    return 2 * kPi * m;
}

TEST(DeltaM, TruncationRemovesTheTopOfThePeak) {
    const TabulatedPhase t = peaked(0.6, 0.5, 0.02);
    const double g = t.mean_cosine();
    for (double f : {0.1, 0.3, 0.45}) {
        auto tr = t.truncated(f);
        ASSERT_TRUE(tr.ok()) << tr.error();
        EXPECT_NEAR(mass(*tr), 1.0, 1e-9);
        // (1 − f) p* = min(p, c): below p everywhere, equal to it away from the peak.
        const double c = *std::max_element(tr->values().begin(), tr->values().end()) * (1 - f);
        for (size_t i = 0; i < t.size(); ++i) {
            const double clipped = std::min(t.values()[i], c);
            ASSERT_NEAR((1 - f) * tr->values()[i], clipped, 1e-6 * c + 1e-12) << f << " " << i;
        }
        // Wiscombe's g* = (g − f)/(1 − f), up to the removed part's mean cosine (within the
        // lobe's θ < 0.06 rad: ⟨μ⟩ > 0.998).
        const double gs = tr->mean_cosine();
        EXPECT_NEAR(gs, (g - f) / (1 - f), f * 0.002 / (1 - f) + 1e-9) << f;
        EXPECT_LT(gs, g);
    }
    EXPECT_NEAR(t.truncated(0.0)->mean_cosine(), g, 1e-12);
    EXPECT_FALSE(t.truncated(-0.1).ok());
    EXPECT_FALSE(t.truncated(0.995).ok());
}

TEST(DeltaM, MediumKeepsReducedScatteringAndAbsorption) {
    std::vector<TabulatedPhase> tables = {peaked(0.6, 0.5, 0.02), peaked(0.7, 0.4, 0.03)};
    auto m = Medium::create_tabulated({450, 650}, {80, 40}, {0.01, 0.002}, tables);
    ASSERT_TRUE(m.ok());
    auto d = m->delta_m(0.4);
    ASSERT_TRUE(d.ok()) << d.error();
    ASSERT_TRUE(d->tabulated());
    ASSERT_NE(d->phase_set(), nullptr);  // the same nodes: the fast lookup still applies
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_NEAR(d->sigma_s()[i] * (1 - d->g()[i]), m->sigma_s()[i] * (1 - m->g()[i]), 1e-4);
        EXPECT_EQ(d->sigma_a()[i], m->sigma_a()[i]);
        EXPECT_NEAR(d->sigma_s()[i] / m->sigma_s()[i], 0.6, 0.01);  // ≈ (1 − f)
    }
    auto hg = Medium::grey(1.0f, 0.1f, 0.8f).delta_m(0.3);
    ASSERT_FALSE(hg.ok());
    EXPECT_NE(hg.error().message.find("tabulated"), std::string::npos);
}

// A dense, bright slab with a peaked phase function (g ≈ 0.8, 45 % of the scattering within
// θ ≲ 0.05 rad) behind n = 1.345: δ-M with f up to the peak's weight matches the exact
// estimator's R and T within 1 % + 3 standard errors, with ≈ 1/(1 − f) fewer events per path.
// The slab and furnace tests of the exact mode (renderer_test.cpp) are untouched by this.
TEST(DeltaM, SlabMatchesTheExactEstimatorWithFewerEvents) {
    auto phase = std::make_shared<const TabulatedPhase>(peaked(0.6, 0.45, 0.025));
    SlabParams p;
    p.albedo = 0.999;
    p.tau = 10.0;
    p.n_rel = 1.345;
    p.spp = 20000;
    p.seed = 3;
    p.phase = phase;
    auto exact = estimate_slab(p);
    ASSERT_TRUE(exact.ok()) << exact.error();
    p.delta_m = 0.4;
    p.seed = 4;
    auto approx = estimate_slab(p);
    ASSERT_TRUE(approx.ok()) << approx.error();
    auto close = [](double a, double sa, double b, double sb, const char* what) {
        EXPECT_LE(std::abs(a - b), 0.01 * b + 3 * std::hypot(sa, sb))
            << what << ": delta-M " << a << " ± " << sa << " vs exact " << b << " ± " << sb;
    };
    close(approx->reflectance,
          approx->reflectance_se,
          exact->reflectance,
          exact->reflectance_se,
          "R");
    close(approx->transmittance,
          approx->transmittance_se,
          exact->transmittance,
          exact->transmittance_se,
          "T");
    const double saved = exact->report.mean_depth() / approx->report.mean_depth();
    EXPECT_GT(saved, 1.4);
    EXPECT_LT(saved, 1.9);
    SlabParams bad;
    bad.delta_m = 0.3;  // without a tabulated phase
    EXPECT_FALSE(estimate_slab(bad).ok());
}

}  // namespace
}  // namespace hdr::render
