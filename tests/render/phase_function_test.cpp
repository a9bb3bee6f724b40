// SPDX-License-Identifier: MIT
#include "hdr/render/phase_function.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/rng.h"

namespace hdr::render {
namespace {

// Pearson χ² statistic of `n` samples of μ in `bins` equal bins of [−1, 1] against the
// expected probabilities from integrating `pdf_mu` (density in μ) with Simpson's rule.
template <typename Sample, typename Pdf>
double chi2(Sample sample, Pdf pdf_mu, int n, int bins, int* dof) {
    std::vector<double> observed(bins, 0.0);
    Rng rng(7, 11);
    for (int i = 0; i < n; ++i) {
        float mu = sample(rng.uniform_float());
        int b = std::clamp(static_cast<int>((mu + 1.0f) / 2.0f * bins), 0, bins - 1);
        observed[b] += 1.0;
    }
    double stat = 0.0;
    *dof = 0;
    for (int b = 0; b < bins; ++b) {
        double lo = -1.0 + 2.0 * b / bins;
        double hi = lo + 2.0 / bins;
        double p = 0.0;
        constexpr int kSub = 64;
        for (int k = 0; k < kSub; ++k) {
            double a = lo + (hi - lo) * k / kSub;
            double c = a + (hi - lo) / kSub;
            p += (c - a) / 6.0 * (pdf_mu(a) + 4.0 * pdf_mu(0.5 * (a + c)) + pdf_mu(c));
        }
        double expected = p * n;
        if (expected < 5.0) {
            continue;  // pooled away, as usual for χ²
        }
        stat += (observed[b] - expected) * (observed[b] - expected) / expected;
        ++*dof;
    }
    --*dof;
    return stat;
}

// Upper critical value of χ² with `dof` degrees of freedom at significance 1e-4 (Wilson–
// Hilferty approximation, z = 3.719).
double chi2_critical(int dof) {
    double k = dof;
    double t = 1.0 - 2.0 / (9.0 * k) + 3.719 * std::sqrt(2.0 / (9.0 * k));
    return k * t * t * t;
}

TEST(HenyeyGreenstein, NormalisedWithMeanCosineG) {
    for (float g : {-0.5f, 0.0f, 0.3f, 0.75f, 0.95f}) {
        HenyeyGreenstein hg{g};
        double norm = 0.0, mean = 0.0;
        constexpr int kN = 200000;
        for (int i = 0; i < kN; ++i) {
            double mu = -1.0 + 2.0 * (i + 0.5) / kN;
            double p = hg.eval(static_cast<float>(mu));
            norm += 2.0 * std::numbers::pi * p * 2.0 / kN;
            mean += 2.0 * std::numbers::pi * p * mu * 2.0 / kN;
        }
        EXPECT_NEAR(norm, 1.0, 2e-3) << "g = " << g;
        EXPECT_NEAR(mean, g, 2e-3) << "g = " << g;
    }
}

TEST(HenyeyGreenstein, SamplingMatchesPdfChi2) {
    for (float g : {-0.3f, 0.0f, 0.75f, 0.95f}) {
        HenyeyGreenstein hg{g};
        int dof = 0;
        double s = chi2(
            [&](float u) { return hg.sample(u); },
            [&](double mu) { return 2.0 * std::numbers::pi * hg.eval(static_cast<float>(mu)); },
            400000,
            100,
            &dof);
        EXPECT_LT(s, chi2_critical(dof)) << "g = " << g << ", dof " << dof;
    }
}

TEST(TabulatedPhase, ReproducesTabulatedHgAndSamplesIt) {
    HenyeyGreenstein hg{0.8f};
    std::vector<double> mu, p;
    for (int i = 0; i <= 2000; ++i) {
        // Denser towards μ = 1 where the peak is.
        double x = static_cast<double>(i) / 2000;
        mu.push_back(1.0 - 2.0 * (1.0 - x) * (1.0 - x));
        p.push_back(hg.eval(static_cast<float>(mu.back())) * 3.0);  // any scale
    }
    mu.front() = -1.0;
    auto t = TabulatedPhase::from_cosines(mu, p);
    ASSERT_TRUE(t.ok()) << t.error();
    for (float m : {-0.9f, 0.0f, 0.5f, 0.9f, 0.99f}) {
        EXPECT_NEAR(t->eval(m) / hg.eval(m), 1.0, 2e-3) << "mu " << m;
    }
    EXPECT_NEAR(t->mean_cosine(), 0.8, 2e-3);
    int dof = 0;
    double s =
        chi2([&](float u) { return t->sample(u); },
             [&](double m) { return 2.0 * std::numbers::pi * t->eval(static_cast<float>(m)); },
             400000,
             100,
             &dof);
    EXPECT_LT(s, chi2_critical(dof)) << "dof " << dof;
}

TEST(TabulatedPhase, PiecewiseLinearSamplingIsExact) {
    // A coarse, strongly sloped table: exact inversion of the piecewise-quadratic CDF.
    std::vector<double> mu = {-1.0, -0.2, 0.3, 1.0};
    std::vector<double> p = {0.1, 2.0, 0.0, 5.0};
    auto t = TabulatedPhase::from_cosines(mu, p);
    ASSERT_TRUE(t.ok());
    int dof = 0;
    double s =
        chi2([&](float u) { return t->sample(u); },
             [&](double m) { return 2.0 * std::numbers::pi * t->eval(static_cast<float>(m)); },
             400000,
             80,
             &dof);
    EXPECT_LT(s, chi2_critical(dof)) << "dof " << dof;
}

TEST(TabulatedPhase, FromAnglesEqualsFromCosines) {
    std::vector<double> theta, p;
    for (int i = 0; i <= 180; ++i) {
        theta.push_back(i * std::numbers::pi / 180);
        p.push_back(1.0 + std::cos(theta.back()));
    }
    auto t = TabulatedPhase::from_angles(theta, p);
    ASSERT_TRUE(t.ok()) << t.error();
    // p ∝ 1 + μ normalised: (1 + μ) / 4π, mean cosine 1/3.
    EXPECT_NEAR(t->eval(0.5f), 1.5 / (4 * std::numbers::pi), 1e-3);
    EXPECT_NEAR(t->mean_cosine(), 1.0 / 3.0, 1e-3);
}

TEST(TabulatedPhase, RejectsBadTables) {
    std::vector<double> mu = {-1.0, 0.0, 1.0};
    EXPECT_EQ(TabulatedPhase::from_cosines(mu, std::vector<double>{1, -1, 1}).error().code,
              ErrorCode::kInvalidArgument);
    EXPECT_FALSE(TabulatedPhase::from_cosines(mu, std::vector<double>{0, 0, 0}).ok());
    EXPECT_FALSE(TabulatedPhase::from_cosines(std::vector<double>{-1, 0.5, 0.2, 1},
                                              std::vector<double>{1, 1, 1, 1})
                     .ok());
    EXPECT_FALSE(
        TabulatedPhase::from_cosines(std::vector<double>{-0.5, 1}, std::vector<double>{1, 1}).ok());
    EXPECT_FALSE(TabulatedPhase::from_cosines(mu, std::vector<double>{1, 1}).ok());
}

TEST(TabulatedPhase, FromMiePhaseTableAgreesWithIt) {
    // A mie::PhaseTable on its default θ grid (dense near 0), here filled with HG g = 0.9.
    auto theta = mie::PhaseTable::make_theta_grid(mie::PhaseTableOptions{});
    std::vector<double> p;
    HenyeyGreenstein hg{0.9f};
    for (double t : theta) {
        p.push_back(hg.eval(static_cast<float>(std::cos(t))));
    }
    auto table = mie::PhaseTable::from_samples(theta, p);
    ASSERT_TRUE(table.ok()) << table.error();
    auto t = TabulatedPhase::from_mie(*table);
    ASSERT_TRUE(t.ok()) << t.error();
    EXPECT_NEAR(t->mean_cosine(), table->g(), 1e-6);
    for (double mu : {-0.7, 0.2, 0.95, 0.999}) {
        EXPECT_NEAR(t->eval(static_cast<float>(mu)) / table->eval(mu), 1.0, 1e-4) << mu;
    }
    int dof = 0;
    double s = chi2([&](float u) { return t->sample(u); },
                    [&](double m) { return 2.0 * std::numbers::pi * table->eval(m); },
                    400000,
                    100,
                    &dof);
    EXPECT_LT(s, chi2_critical(dof)) << "dof " << dof;
}

// PhaseTableSet: several tables on one μ grid (the Mie grid), evaluated with one lookup and
// sampled with alias tables; eval must equal each table's own, sampling must follow it.
TEST(PhaseTableSet, EvalMatchesTablesAndSamplingMatchesEval) {
    auto theta = mie::PhaseTable::make_theta_grid(mie::PhaseTableOptions{});
    std::vector<TabulatedPhase> tabs;
    std::vector<mie::PhaseTable> mies;
    for (float g : {0.9f, 0.3f, -0.4f}) {
        std::vector<double> p;
        HenyeyGreenstein hg{g};
        for (double t : theta) {
            p.push_back(hg.eval(static_cast<float>(std::cos(t))));
        }
        mies.push_back(*mie::PhaseTable::from_samples(theta, p));
        tabs.push_back(*TabulatedPhase::from_mie(mies.back()));
    }
    auto set = PhaseTableSet::create(tabs);
    ASSERT_TRUE(set.ok()) << set.error();
    EXPECT_EQ(set->tables(), 3u);
    Rng grid(3, 4);
    for (int i = 0; i < 2000; ++i) {
        float mu = i < 1000 ? 2.0f * grid.uniform_float() - 1.0f
                            : 1.0f - 1e-3f * grid.uniform_float();  // the forward peak
        auto loc = set->locate(mu);
        for (int k = 0; k < 3; ++k) {
            ASSERT_NEAR(set->eval(k, loc) / tabs[k].eval(mu), 1.0, 1e-5) << mu << " " << k;
        }
    }
    for (int k = 0; k < 3; ++k) {
        Rng extra(9, static_cast<uint64_t>(k));
        auto draw = [&](float u) {
            float u2 = extra.uniform_float();
            return set->sample(k, u, u2, extra.uniform_float());
        };
        int dof = 0;
        double s = chi2(
            draw,
            [&](double m) { return 2.0 * std::numbers::pi * set->eval(k, set->locate(m)); },
            400000,
            100,
            &dof);
        EXPECT_LT(s, chi2_critical(dof)) << "table " << k << ", dof " << dof;
        // The forward peak, finer than the χ² bins: P(θ <= θ_j) is the Mie table's CDF.
        const int j = 250;  // θ_j = π (250/2047)² ≈ 0.047 rad
        const float mu_j = static_cast<float>(std::cos(theta[j]));
        const int n = 200000;
        int in_peak = 0;
        Rng r(21, static_cast<uint64_t>(k));
        for (int i = 0; i < n; ++i) {
            float u1 = r.uniform_float();
            float u2 = r.uniform_float();
            in_peak += set->sample(k, u1, u2, r.uniform_float()) >= mu_j ? 1 : 0;
        }
        // The location sample() reports is the sample's own (no second lookup needed).
        for (int i = 0; i < 1000; ++i) {
            PhaseTableSet::Location loc;
            float u1 = r.uniform_float();
            float u2 = r.uniform_float();
            float mu = set->sample(k, u1, u2, r.uniform_float(), &loc);
            ASSERT_NEAR(set->eval(k, loc) / set->eval(k, set->locate(mu)), 1.0, 1e-3) << mu;
        }
        const double expected = mies[k].cdf()[j];
        EXPECT_NEAR(static_cast<double>(in_peak) / n,
                    expected,
                    4.0 * std::sqrt(expected * (1 - expected) / n) + 1e-6)
            << "table " << k;
    }
}

TEST(PhaseTableSet, RejectsTablesOnDifferentGrids) {
    auto a =
        TabulatedPhase::from_cosines(std::vector<double>{-1, 0, 1}, std::vector<double>{1, 2, 3});
    auto b =
        TabulatedPhase::from_cosines(std::vector<double>{-1, 0.5, 1}, std::vector<double>{1, 2, 3});
    std::vector<TabulatedPhase> both = {*a, *b};
    EXPECT_EQ(PhaseTableSet::create(both).error().code, ErrorCode::kInvalidArgument);
    EXPECT_FALSE(PhaseTableSet::create({}).ok());
}

TEST(Directions, ConeAroundAxisHasRequestedCosine) {
    Eigen::Vector3f d = Eigen::Vector3f(0.3f, -0.5f, 0.8f).normalized();
    for (float mu : {-0.9f, 0.0f, 0.7f}) {
        for (float u : {0.1f, 0.6f}) {
            Eigen::Vector3f w = direction_from_cosine(d, mu, u);
            EXPECT_NEAR(w.norm(), 1.0f, 1e-5f);
            EXPECT_NEAR(w.dot(d), mu, 1e-5f);
        }
    }
}

}  // namespace
}  // namespace hdr::render
